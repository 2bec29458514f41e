# An hour-long shift in the paper's cell, for drift and memory: the task
# (about 70 s) is done early, and the cell then holds its last pose while the
# operator goes back and forth along the north side, BS1 to the north-west
# corner and back, for the rest of the hour. What it checks: the workers'
# estimators and the formation do not drift while nothing moves, the
# validation runs the whole hour, and memory does not grow with simulated
# time (the outputs are streamed to disk). Ideal perception (an hour of
# camera images is a benchmark of its own), the shield (the default).
base: paper.yaml
scenario: long_shift
duration: 3600.0
log_period: 0.1          # one row every 100 ms: 36,000 rows

safety:
  method: shield         # paper.yaml, the base, sets method: paper
  impedance: ~          # the paper's impedance gains, read only under method: paper

perception:
  mode: ideal

operator:
  gestures: ~
  repeat: 63             # 63 rounds of about 57 s
  script:
    - {pause: 20.0}
    - {walk_to: [-5.5, 4.5], speed: 1.2}
    - {pause: 20.0}
    - {walk_to: bs1, speed: 1.2}
