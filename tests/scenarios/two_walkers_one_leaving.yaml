# Two persons walk at random through the paper's cell, seen by the watchers
# (a sweep's find: 10 such walks, sampling seed 43). At 54.72 s ana leaves
# the cell at its south-east corner, her covariance wide at the floor's edge
# (Z_d 0.69 m), while ben walks 2.2 m from wo1's moving base, tracked to 2 cm
# (Z_d 0.1 m). Each person's pairs are judged with her own Z_d
# (docs/VALIDATION.md); with one Z_d for every pair (the largest), ana's
# uncertainty made ben's pair an SSM violation (margin -0.024 m).
base: ../../scenarios/two_operators.yaml
scenario: two_walkers_one_leaving
seed: 1834189910
duration: 170.0
operators:
  - name: ana
    vest: orange
    start: bs1
    stature: 1.75
    random_walk: {seed: 375885, start_pause: [0.0, 20.0], legs: 6, speed: [0.8, 2.0], pause: [0.0, 4.0],
                  area_min: [-5.0, -4.0], area_max: [5.0, 4.0], clearance: 0.5, min_leg: 1.0, exit: [7.5, -5.5]}
  - name: ben
    vest: yellow
    start: bs2
    stature: 1.85
    random_walk: {seed: 135654, start_pause: [0.0, 20.0], legs: 6, speed: [0.8, 2.0], pause: [0.0, 4.0],
                  area_min: [-5.0, -4.0], area_max: [5.0, 4.0], clearance: 0.5, min_leg: 1.0, exit: [-7.5, 5.5]}
