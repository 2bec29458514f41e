# The paper's cell (Lippi & Marino, MED 2018, Section V), laid out by safecell.
#
# Three workers (Comau Smart5 SiX on 2-DOF holonomic bases) carry a load in a
# fixed triangular formation: picked at PS1, deposited at DS, then a second
# pick at PS2 deposited at DS. Robot 1 (wo1) is the leader. An operator works
# at base station BS1 and later walks to BS2. Two watcher cameras look over
# the cell from opposite corners (used once the watchers are built).
#
# Layout (world frame: x east, y north, z up; metres; floor 16 x 12 m
# centred at the origin; the load's top face is at 0.85 m on a station and
# 1.10 m while carried; the operator's chest point is at 1.31 m):
#
#    y
#    5 |                   BS1 (0.5, 4.8)  <- the operator works here
#    2 |  PS1 (-3, 1.8)
#    0 |          `.                  DS (3, 0)
#   -1 |             `.  w1 (1.56, -0.83) /
#   -2 |  PS2 (-3, -1.8)  w2 (-1.56, -2.63)
#   -5 |                             BS2 (1.5, -4.8)     (6.5, -5) <- she leaves
#      +-------------------------------------------------------> x
#        -8      -4       0       4       8
#
# The robots stand around the load at 90, 210 and 330 degrees of the load
# frame; a station (0.7 x 0.7 m top) enters and leaves the formation only
# through the gaps at 30, 150 and 270 degrees, so every carry has a corner:
# PS1 -> w1 -> DS, DS -> w2 -> PS2, PS2 -> w2 -> DS.
# Nominal task (70 s): grasp load1 at PS1 (0-2 s), carry to DS (4-21 s),
# deposit (23 s), back to PS2 (26-43 s), grasp load2 (46 s), carry to DS
# (48-65 s), stack it on load1 (69.5 s).
#
# Why the phases appear in the paper's order:
# - Scaling (about 6-9 s): the first carry heads towards BS1's side while
#   the operator steps 1 m towards the oncoming load. Her approach drives f
#   down to f_min and the leader slows the task down along the path; she
#   steps back, and the leader catches up (bounded by scaling.max_rate and
#   max_accel).
# - Impedance (about 58-69 s): at 53 s she walks from BS1 to BS2, across
#   the last carry (w2 -> DS) right in front of the load. She sets off more
#   than 7 m away, so her acceleration does not trip the safety layer early;
#   the crossing does. The load cannot back away along the path (no reverse
#   motion), so the leader leaves the path on the impedance model and
#   returns to p_r(t_s) once she has gone by (beta1 releases beyond
#   d(t_s) + Delta_d: she walks on, away from the carries); a scaling phase
#   then catches up the delay. The same phases appear with the watchers and
#   with ideal perception.
# In the world (Bullet) the run reports no contact between the operator and
# any robot link or load.
scenario: paper
seed: 7
duration: 100.0        # s simulated
time_step: 0.001      # s, control and integration step (1 kHz)
log_period: 0.01      # s, one timeseries row every 10 ms

cell:
  floor_size: [16.0, 12.0]
  meshes: ../assets/meshes  # cell/ (station, load, floor, box) and human/ (body parts) as .glb, from tools/generate_meshes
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
  # The robots hold still until every agent's residual is below `tolerance`,
  # then the task's clock starts (control/start_gate.h; not in the paper,
  # whose start lets the priors' disagreement move the formation by cm).
  start_hold: {enabled: true, tolerance: 0.001, timeout: 10.0}

safety:
  method: paper           # the paper's law, (17)-(32), as published (every other scenario: the shield)
  f_min: 3.5
  weights: {g1: 0.1, g2: 0.5, g3: 0.5, k_a1: 2.0, k_a2: 0.5, a0: 1.0}
  scaling:
    k_d: 4.5
    k_p: 5.0
    max_rate: 1.25        # catch-up: s_r_dot <= 1.25 (at most 25 % faster than nominal)
    max_accel: 0.5        # catch-up: s_r_ddot <= 0.5 1/s
    max_path_accel: 4.0   # |s_r_ddot| <= 4 1/s in every case (what the robots can follow)
    return_tol: 0.001     # |Ds|, |Ds_dot| below which scaling ends
  impedance:
    M: [1.0, 1.0, 1.0]
    D: [6.5, 6.5, 6.5]
    K: [10.0, 10.0, 10.0]
    k_r1: 6.0
    k_r2: 12.0
    delta_d: 1.5          # m
    beta1_width: 0.5      # m, beta1 falls from 1 to 0 over this distance
    beta2_width: 0.2      # m/s, beta2 falls from 1 to 0 over this range of d_dot
    return_tol_p: 0.001   # m
    return_tol_v: 0.001   # m/s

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
  start: bs1
  gestures:                  # the right hand reaches for a point (a shelf at BS1)
    - {reach: [1.1, 5.4, 1.45], at: 20.0, duration: 3.0}
  stature: 1.75           # m: 50th-percentile adult (twin/human_body.h); chest point at 1.31 m
  ramp_time: 0.8          # s to reach walking speed
  script:
    - {pause: 6.0}                         # works at BS1
    - {walk_to: [-0.5, 4.8], speed: 0.8}   # steps towards the oncoming load (scaling)
    - {pause: 4.0}
    - {walk_to: bs1, speed: 0.8}
    - {pause: 39.0}
    - {walk_to: bs2, speed: 1.2}           # crosses the second carry's path (impedance)
    - {pause: 3.0}
    - {walk_to: [6.5, -5.0], speed: 1.0}   # leaves the area of the carries

perception:
  mode: watchers          # the leader uses the cameras' estimate; --perception ideal gives it the truth
  latency: 0.05           # s, processing + network, from capture to the leader
  lost_after: 0.5         # s without a detection: the operator is lost, the leader stops the task
  # Z_d's k (validation.ssm) from `safecell calibrate scenarios/random_walk.yaml --walks 100`: this
  # cell's watchers over 100 random walks (docs/PERCEPTION.md: the watchers' Z_d, calibrated).
  z_d: {calibration: calibration/paper_cell.json}
  # The measurement's covariance from the rays' geometry (perception/fusion.h) and
  # each blob's completeness against the vest's predicted footprint
  # (perception/view_footprint.h), fitted on random walks' views: the detector's
  # centroid noise 0.03 px; the centroid's bias across her body (image u)
  # 3.6 % of the vest's image radius, 54 % more per share of the footprint
  # lost (an arm or a station in front); up her body (v) 3.8 %, and half the
  # vest's image height that the blob lacks (a link or the carried load cuts
  # the vest from below or above; an arm takes area, not height)
  # (at least bias_floor_px; the tracker cannot average a bias out, so it is
  # added to the estimate's covariance as far as it stays: perception/bias_consider.h);
  # the chest-height prior 1 cm (her chest bobs by 0.5-0.7 cm std as she walks);
  # a blob with less than 20 % of the footprint is not used. `covariance: constant`:
  # 2 cm / 8 cm, every blob as it is.
  measurement: {covariance: geometric, detection_sigma_px: 0.03, height_std: 0.01, min_fill: 0.2,
                bias_fraction: 0.036, bias_per_loss: 0.54, bias_fraction_v: 0.038, bias_per_loss_v: 0.0, bias_per_height_loss_v: 1.0,
                bias_floor_px: 0.0}
  # The chest tracker (perception/chest_tracker.h): an IMM of a constant-velocity model (white
  # acceleration 0.02 m^2/s^3: quiet enough to win a standstill at 30 Hz) and a constant-acceleration
  # one (white jerk 30 m^2/s^5) for her set-offs and stops, 1 s in one model on average.
  tracker: {accel_psd: 0.02, jerk_psd: 30.0, mean_sojourn_s: 1.0}
  # Every watcher's sensor in EMVA 1288 terms (perception/sensor_params.h gives the model and the
  # source of these defaults: a 0.4 MP global-shutter CMOS camera of the Sony IMX287 class).
  sensor: {quantum_efficiency: 0.65, dark_noise_e: 10.0, saturation_e: 22000, bit_depth: 12, gain_db: 0.0,
           black_level_dn: 0.0, photons_white_per_ms: 5500, exposure_ms: 4.0, auto_exposure: true,
           ae_target: 0.4, ae_time_constant_s: 0.3, exposure_min_ms: 0.02, exposure_max_ms: 30.0,
           motion_blur: true, motion_blur_step_px: 0.5}   # blur over the exposure: sub-frames <= 1/2 px apart

world:                    # the Bullet collision world
  enabled: true
  margin: 0.001           # m, collision margin of every convex hull (Bullet's default 0.04 m would inflate them by 4 cm)
  period: 0.001           # s, contacts are detected every tick

watchers:                 # cameras high at two corners of the cell, 640 x 480 at 30 Hz
  # psf_sigma_px: the lens's blur (a Gaussian PSF, px): edge pixels mix the
  # vest with what lies beside it, and the sensor noise decides them.
  - {name: wa1, position: [-7.5, 5.5, 3.5], look_at: [0.0, 0.0, 0.8], resolution: [640, 480], fov_y_deg: 55,
     fps: 30, distortion: [-0.08, 0.02, 0.0, 0.0, 0.0], psf_sigma_px: 0.6}
  - {name: wa2, position: [7.5, -5.5, 3.5], look_at: [0.0, 0.0, 0.8], resolution: [640, 480], fov_y_deg: 55,
     fps: 30, distortion: [-0.08, 0.02, 0.0, 0.0, 0.0], psf_sigma_px: 0.6}
