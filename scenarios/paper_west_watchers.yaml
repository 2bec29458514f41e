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
  # paper.yaml's Z_d calibration is of the watchers where they were; here
  # Z_d's k is declared (validation.ssm.uncertainty_sigmas, 3).
  z_d: ~
