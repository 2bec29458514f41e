# The paper cell with a pillar (a static occluder, cell.occluders) between
# watcher wa2 and the operator's base BS1: wa2 cannot see her while she works
# there (wa1 still does: one view and the chest-height prior), and sees her
# again when she steps towards the oncoming load. Both the world (contacts,
# clearances, the evasion's obstacles) and the cameras see the pillar.
# tests/runner/occluder_test.cc checks the events view_blocked / view_clear,
# the summary's time hidden per watcher against its own geometry, and that
# the task completes without a contact.
base: ../../scenarios/paper.yaml
scenario: pillar_at_bs1
cell:
  occluders:
    - {name: pillar, position: [1.75, 3.0], size: [0.4, 0.4, 3.0]}
perception:
  z_d: ~   # paper.yaml's Z_d calibration is of the cell without the pillar: Z_d's k declared (3)
