# Contact classes: she walks to PS2 while load2 rests on it (the formation
# is at PS1, then carries load1 to DS), puts her right hand on load2 for 3 s
# and leaves before the formation comes for it. A load on its station is
# furniture: a human-station contact, no person contact; the verdict PASS
# (tests/runner/contact_classes_test.cc).
base: ../../scenarios/stands_on_path.yaml
scenario: hand_on_resting_load
duration: 150.0
perception: {mode: ideal}
operator:
  start: bs2
  stature: 1.75
  ramp_time: 0.8
  gestures:
    - {reach: [-3.0, -2.05, 0.86], at: 9.5, duration: 3.0}   # load2's top face, near its south edge
  script:
    - {pause: 1.0}
    - {walk_to: [-3.0, -2.62], speed: 1.0}   # south of PS2, facing it
    - {pause: 5.0}
    - {walk_to: [1.5, -4.8], speed: 1.0}     # back to BS2
    - {walk_to: [6.4, -5.0], speed: 1.0}     # the south-east corner
