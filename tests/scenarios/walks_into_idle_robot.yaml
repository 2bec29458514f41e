# Contact classes: she walks into wo1 while the formation waits at PS1 (a
# 40 s dwell: every robot at standstill), touches it for 3 s and leaves.
# A standing contact (ISO/TS 15066: not an SSM failure), no critical one;
# with nothing else wrong the verdict is PASS (tests/runner/contact_classes_test.cc).
base: ../../scenarios/stands_on_path.yaml
scenario: walks_into_idle_robot
duration: 140.0
perception: {mode: ideal}
task:
  loads:
    - {name: load1, at: ps1, height: 0.85}
    - {name: load2, at: ps2, height: 0.85}
  waypoints:
    - {at: ps1, height: 0.85, dwell: 40.0, grasp: load1}     # waits at PS1
    - {at: ps1, height: 1.10, move: 2.0}
    - {at: w1, height: 1.10, move: 12.0}
    - {at: ds, height: 1.10, move: 5.0}
    - {at: ds, height: 0.85, move: 2.0, dwell: 2.0, release: load1}
    - {at: ds, height: 1.10, move: 2.0}
    - {at: w2, height: 1.10, move: 12.0}
    - {at: ps2, height: 1.10, move: 5.0}
    - {at: ps2, height: 0.85, move: 2.0, dwell: 2.0, grasp: load2}
    - {at: ps2, height: 1.10, move: 2.0}
    - {at: w2, height: 1.10, move: 5.0}
    - {at: ds, height: 1.10, move: 12.0}
    - {at: ds, height: 0.90, move: 2.0, dwell: 1.0, release: load2}
operator:
  start: bs1
  stature: 1.75
  ramp_time: 0.8
  script:
    - {pause: 12.0}
    - {walk_to: [-1.9, 3.25], speed: 0.8}   # east of wo1's base
    - {walk_to: [-2.40, 3.25], speed: 0.3}  # into its side
    - {pause: 3.0}
    - {walk_to: [-1.0, 4.8], speed: 0.8}
    - {walk_to: [6.4, 5.0], speed: 1.0}     # the north-east corner, clear of the work
