# The paper cell with its two watchers moved to the west corners (both on
# the side away from the depositing station), as `safecell coverage`
# proposes: every point of her walks is seen by both, the rays meet at
# 50-110 degrees instead of the 30-35 degrees of two cameras facing each
# other across the cell. docs/PERCEPTION.md: "Where to put the watchers".
base: paper.yaml
scenario: paper_west_watchers
watchers:
  1: {position: [-7.5, -5.5, 3.5]}
perception:
  # Z_d's k for these watchers (paper.yaml's calibration is of wa2 where it
  # was): `safecell calibrate scenarios/random_walk.yaml --set
  # 'watchers[1].position=[-7.5, -5.5, 3.5]' --walks 100` (docs/PERCEPTION.md).
  z_d: {calibration: calibration/paper_west_cell.json}
