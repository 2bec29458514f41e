# Five workers on a ring carry one load (robots.formation generates them):
# the paper's cell and its operator, the shield (safety.method's default).
#
# The formation's bases stand 1.45 m from the load at 0, 72, 144, 216 and
# 288 degrees of the load frame (every first arm joint within 144 degrees of
# its zero); the gaps between them, at 36 + 72 k degrees, are where a station
# may pass under the load. So the carry leaves PS1 heading east (PS1 leaves
# through the gap at 180 degrees), turns at w5 and enters DS heading -36
# degrees (through the gap at 324 degrees). Nominal task: grasp load1 at PS1
# (0-2 s), lift, carry to w5 (4-14 s), to DS (14-20 s), deposit (24 s).
# (The first leg passes 1.5 m from BS1: nobody works there in this cell.)
# A ring graph: each worker talks to its two neighbours only.
base: paper.yaml
scenario: five_ring
duration: 60.0

cell:
  stations:
    5: {name: w5, kind: waypoint, position: [0.52, 1.8]}   # in place of the paper's w1

robots:
  workers: ~
  formation: {count: 5, radius: 1.45, graph: ring, start_deg: 0, grasp_radius: 0.45,
              arm_seed_deg: [0, 50, -110, 0, -60, 0]}   # the first joint is set per worker (towards the load)
graph: ~

safety:
  method: shield         # paper.yaml, the base, sets method: paper
  impedance: ~          # the paper's impedance gains, read only under method: paper

task:
  loads:
    - {name: load1, at: ps1, height: 0.85}
  waypoints:
    - {at: ps1, height: 0.85, dwell: 2.0, grasp: load1}
    - {at: ps1, height: 1.10, move: 2.0}
    - {at: w5, height: 1.10, move: 10.0}
    - {at: ds, height: 1.10, move: 6.0}
    - {at: ds, height: 0.85, move: 2.0, dwell: 2.0, release: load1}

# The operator works at BS2 this time; at 12 s she walks towards the carry's
# second leg, stands 2 m short of it for 5 s, and goes back.
operator:
  start: bs2
  gestures: ~
  script:
    - {pause: 12.0}
    - {walk_to: [1.5, -1.5], speed: 1.2}
    - {pause: 5.0}
    - {walk_to: bs2, speed: 1.2}
