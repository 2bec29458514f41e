# A person walks at random through the paper's cell while the formation
# works (the shield, safety.method: shield; the paper's task and layout).
#
# Her walk is drawn from operator.random_walk.seed: she waits 0-20 s at
# BS1, then walks 6 straight legs between points drawn over the working
# area (kept 0.5 m clear of the stations), each at 0.8-2.0 m/s, pausing
# 0-4 s after each, and leaves by the floor's south-east corner. A sweep
# draws hundreds of walks:
#   safecell sweep scenarios/random_walk.yaml --runs 500 --perception ideal \
#     --vary 'operator.random_walk.seed=1:1000000' --out out/walks
# She does not avoid the robots (the worst case): where she walks into one
# that stands still, the run reports a standing contact, which is not a
# failure of the shield (docs/CONTACTS.md).
base: paper.yaml
scenario: random_walk
duration: 160.0

safety:
  method: shield
  impedance: ~          # the paper's impedance gains, read only under method: paper

operator:
  gestures: ~
  script: ~
  random_walk:
    seed: 11
    start_pause: [0.0, 20.0]   # s at BS1 before the first leg
    legs: 6
    speed: [0.8, 2.0]          # m/s, ISO 13855's 1.6 m/s walking speed and faster
    pause: [0.0, 4.0]          # s after each leg
    area_min: [-5.0, -4.0]     # m: the carries' area and around it
    area_max: [5.0, 4.0]
    clearance: 0.5             # m from the stations' tops
    min_leg: 1.0               # m
    exit: [7.5, -5.5]          # she leaves by the south-east corner
