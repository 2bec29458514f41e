# Two persons walk at random through the paper's cell, seen by the watchers
# (a walk of two persons found by a sweep: `safecell sweep` of 6 such walks,
# sampling seed 42). At 22.38 s the shield committed its failsafe for ben;
# while the robots braked (0.1 s), his track was born again from one view: its
# covariance's trace grew from 9e-4 to 0.19 m^2 in 65 ms while his error
# stayed 2 cm. The verdict judges that committed stop by the Z_d it was
# committed with (docs/VALIDATION.md); judged by the grown Z_d (1.45 m), a
# wheel braking at 0.04 m/s 1.64 m from his hand was an SSM violation.
# (With the watchers of the fifteenth to seventeenth sessions; since the
# eighteenth's bias model his track is not reborn there: the rule is held
# by ValidationStageTest.ACommittedStopIsJudgedByTheZdItWasCommittedWith.)
base: ../../scenarios/two_operators.yaml
scenario: two_walkers_track_reborn
seed: 1859356876
duration: 170.0
operators:
  - name: ana
    vest: orange
    start: bs1
    stature: 1.75
    random_walk: {seed: 953714, start_pause: [0.0, 20.0], legs: 6, speed: [0.8, 2.0], pause: [0.0, 4.0],
                  area_min: [-5.0, -4.0], area_max: [5.0, 4.0], clearance: 0.5, min_leg: 1.0, exit: [7.5, -5.5]}
  - name: ben
    vest: yellow
    start: bs2
    stature: 1.85
    random_walk: {seed: 141168, start_pause: [0.0, 20.0], legs: 6, speed: [0.8, 2.0], pause: [0.0, 4.0],
                  area_min: [-5.0, -4.0], area_max: [5.0, 4.0], clearance: 0.5, min_leg: 1.0, exit: [-7.5, 5.5]}
