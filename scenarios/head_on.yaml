# A person walks head-on towards the moving formation at 1.6 m/s (the
# paper's cell; the shield, safety.method's default).
#
# The first carry leaves PS1 heading -30 degrees towards w1 at 4 s. She
# starts 2 m beyond w1 on the same line, sets off at 4 s towards the oncoming
# load at ISO 13855's walking speed, 1.6 m/s, and stops on the path at (0, 0),
# about 3 m in front of the load's centre; she stays 4 s and walks off to
# the cell's south-east corner (BS2 is within the rule's reach of the later
# carries: a person working there holds them). The shield brakes and stops
# the formation before she is within reach of it, holds it while she stands
# there, resumes once she has gone and finishes the task late.
scenario: head_on
seed: 7
duration: 150.0        # s simulated
time_step: 0.001      # s, control and integration step (1 kHz)
log_period: 0.01      # s, one timeseries row every 10 ms

cell:
  floor_size: [16.0, 12.0]
  meshes: ../assets/meshes  # cell/ (station, load, floor) and human/ (body parts), from tools/generate_meshes
  stations:
    - {name: ps1, kind: picking, position: [-3.0, 1.8]}
    - {name: ps2, kind: picking, position: [-3.0, -1.8]}
    - {name: ds, kind: depositing, position: [3.0, 0.0]}
    - {name: bs1, kind: operator_base, position: [0.5, 4.8]}
    - {name: bs2, kind: operator_base, position: [1.5, -4.8]}
    - {name: w1, kind: waypoint, position: [1.559, -0.830]}   # path corners (no solid)
    - {name: w2, kind: waypoint, position: [-1.559, -2.630]}

robots:
  urdf: ../assets/worker/smart5six_worker.urdf
  root_link: world
  arm_root_link: base_link
  tool_link: tool
  # Each base starts 1.45 m from the load centre, on the ray through its
  # grasp point; the grasp points sit 0.45 m from the load centre at 90,
  # 210 and 330 degrees; every tool frame is aligned with the load frame
  # (the grippers grasp from above).
  workers:
    - name: wo1
      base_start: [-3.0, 3.25]
      arm_seed_deg: [90, 50, -110, 0, -60, 0]
      grasp: {position: [0.0, 0.45, 0.0], ypr_deg: [0, 0, 0]}
    - name: wo2
      base_start: [-4.2557, 1.075]
      arm_seed_deg: [-150, 50, -110, 0, -60, 0]
      grasp: {position: [-0.3897, -0.225, 0.0], ypr_deg: [0, 0, 0]}
    - name: wo3
      base_start: [-1.7443, 1.075]
      arm_seed_deg: [-30, 50, -110, 0, -60, 0]
      grasp: {position: [0.3897, -0.225, 0.0], ypr_deg: [0, 0, 0]}

graph:
  leader: wo1
  edges: [[wo1, wo2], [wo2, wo3], [wo3, wo1]]

network:
  delay_ticks: 1          # messages arrive one tick after they are sent
  drop_probability: 0.0

control:                  # the paper's gains, (8), (10), (12)
  k1: 200.0
  k2: 10.0
  k_o: 20.0
  k_sigma: 10.0
  lambda_sigma: 10.0
  damping_threshold: 0.05 # sigma_min(J) below which the pseudo-inverse is damped
  damping_max: 0.05
  null_space_gain: 1.0    # arm posture task in the null space (not in the paper; 0 = off)
  initial_estimate_error: {position: 0.05, orientation: 0.05}  # std of each agent's prior on x

safety:
  f_min: 3.5
  weights: {g1: 0.1, g2: 0.5, g3: 0.5, k_a1: 2.0, k_a2: 0.5, a0: 1.0}
  scaling:
    k_d: 4.5
    k_p: 5.0
    max_path_accel: 4.0   # |s_r_ddot| <= 4 1/s in every case (what the robots can follow)
    # (the catch-up under the shield: safety.shield.catch_up_*, docs/SHIELD.md)
    return_tol: 0.001     # |Ds|, |Ds_dot| below which scaling ends

task:
  # Two loads (triangular plates, frame on the top face centre): one on each
  # picking station; both go to DS, the second stacked on the first.
  loads:
    - {name: load1, at: ps1, height: 0.85}
    - {name: load2, at: ps2, height: 0.85}
  # The stations pass between the robots' bases: the formation leaves and
  # enters a station only through the gaps of its triangle (at 30, 150 and
  # 270 degrees of the load frame), hence the corner waypoints w1, w2.
  waypoints:                # the load frame; grasp/release happen mid-dwell
    - {at: ps1, height: 0.85, dwell: 2.0, grasp: load1}      # grasp at PS1
    - {at: ps1, height: 1.10, move: 2.0}                     # lift
    - {at: w1, height: 1.10, move: 12.0}                     # leave PS1 heading -30 deg
    - {at: ds, height: 1.10, move: 5.0}                      # enter DS heading +30 deg
    - {at: ds, height: 0.85, move: 2.0, dwell: 2.0, release: load1}  # deposit
    - {at: ds, height: 1.10, move: 2.0}
    - {at: w2, height: 1.10, move: 12.0}                     # leave DS heading -150 deg
    - {at: ps2, height: 1.10, move: 5.0}                     # enter PS2 heading 150 deg
    - {at: ps2, height: 0.85, move: 2.0, dwell: 2.0, grasp: load2}   # grasp at PS2
    - {at: ps2, height: 1.10, move: 2.0}
    - {at: w2, height: 1.10, move: 5.0}                      # leave PS2 heading -30 deg
    - {at: ds, height: 1.10, move: 12.0}                     # enter DS heading +30 deg
    - {at: ds, height: 0.90, move: 2.0, dwell: 1.0, release: load2}  # stack on load1

operator:
  start: [3.5, -2.0]
  stature: 1.75           # m: 50th-percentile adult (twin/human_body.h); chest point at 1.31 m
  ramp_time: 0.8          # s to reach walking speed
  script:
    - {pause: 4.0}
    - {walk_to: [0.0, 0.0], speed: 1.6}    # head-on, along the carry's line
    - {pause: 4.0}
    - {walk_to: [6.5, -5.0], speed: 1.2}   # leaves the carries' area

perception:
  mode: watchers          # the leader uses the cameras' estimate; --perception ideal gives it the truth
  latency: 0.05           # s, processing + network, from capture to the leader
  lost_after: 0.5         # s without a detection: the operator is lost, the leader stops the task
  # Z_d's k (validation.ssm) from `safecell calibrate scenarios/random_walk.yaml --walks 100`: this
  # cell's watchers over 100 random walks (docs/PERCEPTION.md: the watchers' Z_d, calibrated).
  z_d: {calibration: calibration/paper_cell.json}

world:                    # the Bullet collision world
  enabled: true
  margin: 0.001           # m, collision margin of every convex hull (Bullet's default 0.04 m would inflate them by 4 cm)
  period: 0.001           # s, contacts are detected every tick

watchers:                 # cameras high at two corners of the cell, 640 x 480 at 30 Hz
  - {name: wa1, position: [-7.5, 5.5, 3.5], look_at: [0.0, 0.0, 0.8], resolution: [640, 480], fov_y_deg: 55,
     fps: 30, distortion: [-0.08, 0.02, 0.0, 0.0, 0.0]}
  - {name: wa2, position: [7.5, -5.5, 3.5], look_at: [0.0, 0.0, 0.8], resolution: [640, 480], fov_y_deg: 55,
     fps: 30, distortion: [-0.08, 0.02, 0.0, 0.0, 0.0]}
