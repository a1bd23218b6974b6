$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  VTD3 reproduction config. Every key has its type, range, description and default here and only
  here; config/*.yaml override what a study changes. Units are SI (m, s, kg, rad/s) unless a key
  says otherwise.
type: object
additionalProperties: false
definitions:
  xy:
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
  positive_pair:
    type: array
    items: {type: number, exclusiveMinimum: 0}
    minItems: 2
    maxItems: 2
  nonneg_pair:
    type: array
    items: {type: number, minimum: 0}
    minItems: 2
    maxItems: 2
  wall:
    type: object
    additionalProperties: false
    description: An occluding wall standing on the ground, its face normal to world y.
    properties:
      x: {type: number, description: Wall centre x (m).}
      y: {type: number, description: Wall centre y (m).}
      width: {type: number, exclusiveMinimum: 0, default: 8.0, description: "Extent along x (m); paper: 8 m."}
      height: {type: number, exclusiveMinimum: 0, default: 5.0, description: "Height (m); paper: 5 m."}
      thickness: {type: number, exclusiveMinimum: 0, default: 0.3, description: Extent along y (m); not given by the paper.}
    required: [x, y]
  trajectory:
    type: object
    description: "A car path: straight segments between waypoints, each driven in vehicle.segment_s seconds (src/vtd3/sim/trajectories.py)."
    additionalProperties: false
    properties:
      waypoints:
        type: array
        description: "Car path corners (x, y) in metres; the first is the start. One segment per pair. Each keeps the car, its half diagonal all around, on the ground, x in [0, 200], y in [0, 200] m (src/vtd3/ground.py: a 200 m x 200 m plane centred on (100, 100)); no leg may need a cruise speed above 95 % of sim.max_speed (src/vtd3/config/checks.py)."
        items: {$ref: "#/definitions/xy"}
        minItems: 2
      walls:
        type: array
        description: "Occluding walls placed along this trajectory: each footprint on the ground (see waypoints) and clear of the car's path by half the car's width; one a few metres on the drone's side of a leg hides the car as it drives by."
        items: {$ref: "#/definitions/wall"}
        default: []
    required: [waypoints]

properties:
  results:
    type: string
    pattern: "^[A-Za-z0-9_.-]+(/[A-Za-z0-9_.-]+)*$"
    default: results
    description: >
      The folder, relative to the repository root, where the run writes everything (its
      rollouts, tables, figures, report, logs and benchmarks); `paper/results` is the published
      run's, which `publish` alone writes. A second run in a folder of its own (`--config
      results=runs/b`) sits beside the first, and `publish` and `redraw` follow it.
  seeds:
    type: array
    description: One closed-loop evaluation (and, for td3, one training) per seed.
    items: {type: integer, minimum: 0}
    minItems: 1
    uniqueItems: true
    default: [0, 1, 2]
  controllers:
    type: array
    description: "Tracking controllers to evaluate: pd (the hand PD gains, `pd`), pd_tuned (the searched ones, rule tune_pd), pi (the velocity-form PI of `pi`), pi_tuned (that PI with the gains picked from PI's front against PD's, rule tune_pi: see `pi_front`), td3 (the study's recipe) and td3_paper (the paper's)."
    items: {type: string, enum: [pd, pd_tuned, pi, pi_tuned, td3, td3_paper]}
    minItems: 1
    uniqueItems: true
    default: [pd]
  evaluate:
    type: array
    description: Names of the trajectories (keys of `trajectories`) to evaluate on.
    items: {type: string}
    minItems: 1
    uniqueItems: true
    default: [triangular, square, sawtooth, square_wave]
  heldout:
    type: array
    description: "Trajectories (keys of `trajectories`) evaluated for generalisation only: neither the TD3 training nor the PD gain search sees them, and their tables stand beside the paper's four. None may also be in `evaluate`."
    items: {type: string}
    uniqueItems: true
    default: []
  device:
    type: string
    pattern: "^(auto|cpu|cuda|cuda:[0-9]+)$"
    default: auto
    description: >
      Where torch runs: the detector's training, validation and in-the-loop inference, the box
      noise fit and TD3. auto: the first CUDA GPU where torch sees one, else the CPU; cpu; cuda
      (GPU 0); cuda:N.
  perception:
    type: string
    enum: [oracle, yolo, yolo_raw]
    description: >
      How the box is found in each frame. oracle: the box of the car's visible pixels from the
      segmentation mask (ground truth). yolo: the trained YOLOv8 detector and BoT-SORT tracker
      (src/vtd3/perception/tracker.py), the paper's pipeline. yolo_raw: the same detector
      without the tracker, each frame's highest-confidence box at or above
      tracker.track_high_thresh and nothing carried between frames
      (src/vtd3/perception/raw.py), the ablation of BoT-SORT.
    default: oracle
  ablation:
    type: object
    additionalProperties: false
    default: {}
    description: "Ablations (ours, not in rule all; docs/study.md, Targets). `snakemake --cores 2 ablation_perception` flies every controller on the evaluation trajectories and seeds under each perception below and writes results/tables/ablation_perception.csv and .md, which the report shows once built."
    properties:
      perceptions:
        type: array
        items: {type: string, enum: [oracle, yolo, yolo_raw]}
        minItems: 1
        uniqueItems: true
        default: [oracle, yolo, yolo_raw]
        description: "Perceptions (values of `perception`) compared with the study's own `perception`, which is the reference of each paired change and whose runs are the study's rollouts, not flown again (it is added first if missing). The others' runs go under results/ablations/perception/{perception}/. At least one must differ from `perception`."

  trajectories:
    type: object
    description: Car trajectories by name (Fig. 11). Add one here to evaluate on it; no code change.
    additionalProperties: {$ref: "#/definitions/trajectory"}
    propertyNames: {pattern: "^[a-z][a-z0-9_]*$"}
    minProperties: 1

  sim:
    type: object
    description: "The closed loop's clocks and bounds: the physics rate, the control and log periods, the following distance and the largest speed command (src/vtd3/sim/flight.py, src/vtd3/loop/rollout.py)."
    additionalProperties: false
    default: {}
    properties:
      physics_hz: {type: integer, minimum: 50, maximum: 2000, default: 240, description: PyBullet physics rate (Hz).}
      control_period_s: {type: number, exclusiveMinimum: 0, maximum: 2, default: 0.3, description: "Tracking control period (s); paper Table 2: 0.3 s."}
      log_period_s: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.1, description: "Log sampling period (s); paper Section 4.3.2: 0.1 s."}
      desired_distance: {type: number, exclusiveMinimum: 0, default: 40.0, description: "Following distance (m) that defines S_des; paper: 40 m."}
      max_speed: {type: number, exclusiveMinimum: 0, maximum: 20, default: 6.0, description: "Max horizontal speed command (m/s); paper Table 2 Max_action: 6 m/s."}
      end_hold_s: {type: number, minimum: 0, default: 2.0, description: Seconds simulated after the car's last segment ends.}

  drone:
    type: object
    description: "The F450 quadrotor PyBullet flies: mass, inertia, rotors, drag and start (src/vtd3/sim/quadrotor.py)."
    additionalProperties: false
    default: {}
    properties:
      mass: {type: number, exclusiveMinimum: 0, default: 1.5, description: "F450 take-off mass (kg): DJI F450 frame 282 g + 4 motors, ESCs, 3S battery, FC and camera, about 1.5 kg."}
      arm_length: {type: number, exclusiveMinimum: 0, default: 0.225, description: "Centre to rotor (m): half the F450's 450 mm wheelbase."}
      inertia:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 3
        maxItems: 3
        default: [0.0110, 0.0110, 0.0208]
        description: "Body inertia diagonal Ixx, Iyy, Izz (kg m^2). Lumped-mass estimate: four 70 g motors with props at 0.225 m and the remaining 1.22 kg as a central 0.18 x 0.18 x 0.08 m box."
      rotor_thrust_coef: {type: number, exclusiveMinimum: 0, default: 8.54858e-6, description: "k_f in T = k_f w^2 (N s^2/rad^2); PX4 SITL Gazebo iris motorConstant (10-inch props like the F450's)."}
      rotor_moment_coef: {type: number, exclusiveMinimum: 0, default: 1.36777e-7, description: "k_m in Q = k_m w^2 (N m s^2/rad^2); iris momentConstant 0.016 times k_f."}
      rotor_max_speed: {type: number, exclusiveMinimum: 0, default: 928.0, description: "Max rotor speed (rad/s), chosen so that 4 k_f w_max^2 / (m g) = 2.0, the F450's usual thrust-to-weight."}
      motor_time_constant: {type: number, exclusiveMinimum: 0, maximum: 0.5, default: 0.04, description: First-order motor lag (s); 30-50 ms for 920 KV motors on 10-inch props.}
      drag_coef_xy: {type: number, minimum: 0, default: 0.25, description: "Linear aerodynamic drag in x and y (N per m/s): about 6 deg of tilt to cruise at 6 m/s."}
      drag_coef_z: {type: number, minimum: 0, default: 0.35, description: Linear aerodynamic drag in z (N per m/s).}
      start: {type: array, items: {type: number}, minItems: 3, maxItems: 3, default: [30.0, 60.0, 4.0], description: "Ideal start (m); paper: (30, 60, 4)."}
      start_jitter: {type: number, minimum: 0, maximum: 0.1, default: 0.01, description: "Max relative deviation of the start from its ideal value (seeded); paper: 1 %."}

  px4:
    type: object
    additionalProperties: false
    default: {}
    description: PX4 parameters under their PX4 names and PX4 defaults (v1.14), unless noted.
    properties:
      MPC_XY_VEL_P_ACC: {type: number, minimum: 0, default: 1.8, description: Horizontal velocity P gain (m/s^2 per m/s).}
      MPC_XY_VEL_I_ACC: {type: number, minimum: 0, default: 0.4, description: Horizontal velocity I gain.}
      MPC_XY_VEL_D_ACC: {type: number, minimum: 0, default: 0.2, description: Horizontal velocity D gain.}
      MPC_Z_P: {type: number, minimum: 0, default: 1.0, description: Altitude P gain (m/s per m).}
      MPC_Z_VEL_P_ACC: {type: number, minimum: 0, default: 4.0, description: Vertical velocity P gain.}
      MPC_Z_VEL_I_ACC: {type: number, minimum: 0, default: 2.0, description: Vertical velocity I gain.}
      MPC_Z_VEL_D_ACC: {type: number, minimum: 0, default: 0.0, description: Vertical velocity D gain.}
      MPC_Z_VEL_MAX_UP: {type: number, exclusiveMinimum: 0, default: 3.0, description: Max climb rate (m/s).}
      MPC_Z_VEL_MAX_DN: {type: number, exclusiveMinimum: 0, default: 1.5, description: Max descent rate (m/s).}
      MPC_XY_VEL_MAX: {type: number, exclusiveMinimum: 0, default: 12.0, description: Max horizontal velocity setpoint (m/s).}
      MPC_VELD_LP: {type: number, minimum: 0, default: 5.0, description: Low-pass cutoff of the velocity derivative for the D term (Hz).}
      MPC_TILTMAX_AIR: {type: number, exclusiveMinimum: 0, maximum: 89, default: 45.0, description: Max tilt of the thrust setpoint (deg).}
      MPC_THR_HOVER: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.5, description: "Hover thrust (normalised); PX4 default 0.5, which is exact for this F450 at thrust-to-weight 2."}
      MPC_THR_MIN: {type: number, minimum: 0, maximum: 1, default: 0.12, description: Min collective thrust (normalised).}
      MPC_THR_MAX: {type: number, exclusiveMinimum: 0, maximum: 1, default: 1.0, description: Max collective thrust (normalised).}
      MPC_THR_XY_MARG: {type: number, minimum: 0, maximum: 0.5, default: 0.3, description: Thrust margin kept for horizontal control.}
      MC_ROLL_P: {type: number, minimum: 0, default: 6.5, description: Roll angle P gain (rad/s per rad).}
      MC_PITCH_P: {type: number, minimum: 0, default: 6.5, description: Pitch angle P gain.}
      MC_YAW_P: {type: number, minimum: 0, default: 2.8, description: Yaw angle P gain.}
      MC_YAW_WEIGHT: {type: number, minimum: 0, maximum: 1, default: 0.4, description: Yaw weight in the attitude error.}
      MC_ROLLRATE_MAX: {type: number, exclusiveMinimum: 0, default: 220.0, description: Max roll rate (deg/s).}
      MC_PITCHRATE_MAX: {type: number, exclusiveMinimum: 0, default: 220.0, description: Max pitch rate (deg/s).}
      MC_YAWRATE_MAX: {type: number, exclusiveMinimum: 0, default: 200.0, description: Max yaw rate (deg/s).}
      MC_ROLLRATE_P: {type: number, minimum: 0, default: 0.15, description: Roll rate P gain (normalised torque per rad/s, see px4.py).}
      MC_ROLLRATE_I: {type: number, minimum: 0, default: 0.2, description: Roll rate I gain.}
      MC_ROLLRATE_D: {type: number, minimum: 0, default: 0.003, description: Roll rate D gain.}
      MC_RR_INT_LIM: {type: number, minimum: 0, default: 0.3, description: Roll rate integrator limit.}
      MC_PITCHRATE_P: {type: number, minimum: 0, default: 0.15, description: Pitch rate P gain.}
      MC_PITCHRATE_I: {type: number, minimum: 0, default: 0.2, description: Pitch rate I gain.}
      MC_PITCHRATE_D: {type: number, minimum: 0, default: 0.003, description: Pitch rate D gain.}
      MC_PR_INT_LIM: {type: number, minimum: 0, default: 0.3, description: Pitch rate integrator limit.}
      MC_YAWRATE_P: {type: number, minimum: 0, default: 0.2, description: Yaw rate P gain.}
      MC_YAWRATE_I: {type: number, minimum: 0, default: 0.1, description: Yaw rate I gain.}
      MC_YAWRATE_D: {type: number, minimum: 0, default: 0.0, description: Yaw rate D gain.}
      MC_YR_INT_LIM: {type: number, minimum: 0, default: 0.3, description: Yaw rate integrator limit.}
      MC_DTERM_CUTOFF: {type: number, minimum: 0, default: 30.0, description: Low-pass cutoff of the rate D term (Hz); 0 disables the filter.}
      pos_rate_hz: {type: number, exclusiveMinimum: 0, default: 48.0, description: "Rate of the position/velocity loop (Hz); PX4 runs it at the estimator rate, about 50 Hz. Must divide the physics rate."}
      altitude_sp: {type: number, exclusiveMinimum: 0, default: 4.0, description: "Altitude hold setpoint (m); paper: 4 m, never changed by the tracking controllers."}
      yaw_sp_deg: {type: number, minimum: -180, maximum: 180, default: 90.0, description: "Heading setpoint (deg from world +x, counter-clockwise): 90 faces +y, toward the car."}

  camera:
    type: object
    description: "The drone's camera (src/vtd3/sim/camera.py); the dataset's images have its size."
    additionalProperties: false
    default: {}
    properties:
      width: {type: integer, minimum: 64, maximum: 3840, default: 640, description: "Image width (px); paper: 1280."}
      height: {type: integer, minimum: 36, maximum: 2160, default: 360, description: "Image height (px); paper: 720."}
      hfov_deg: {type: number, exclusiveMinimum: 5, exclusiveMaximum: 170, default: 60.0, description: Horizontal field of view (deg); not given by the paper.}
      pitch_deg: {type: number, minimum: -60, maximum: 30, default: -5.0, description: "Camera pitch (deg, negative looks down): -5 puts a car 40 m ahead near the image centre from 4 m."}
      mount: {type: string, enum: [gimbal, body], default: gimbal, description: "gimbal: roll and pitch stabilised, heading fixed along +y; body: rigidly fixed to the airframe."}
      forward_offset: {type: number, minimum: 0, default: 0.3, description: Camera ahead of the body centre (m), clear of the propellers.}
      near: {type: number, exclusiveMinimum: 0, default: 0.1, description: Near clip plane (m).}
      far: {type: number, exclusiveMinimum: 0, default: 300.0, description: Far clip plane (m).}
      shadows: {type: boolean, default: false, description: "TinyRenderer's shadow pass, for the dataset and the closed loop alike (the detector sees the scene it was trained on). Off: the paper names no shadows, and this pybullet build draws none unasked (the same pixels with shadow=0 as without the argument); on, the pass costs about a quarter of a frame (docs/performance.md)."}

  vehicle:
    type: object
    description: "The car: its box, colour and the speed profile of every segment it drives (src/vtd3/sim/vehicle.py, src/vtd3/sim/trajectories.py)."
    additionalProperties: false
    default: {}
    properties:
      length: {type: number, exclusiveMinimum: 0, default: 4.5, description: Car length (m).}
      width: {type: number, exclusiveMinimum: 0, default: 1.8, description: Car width (m).}
      height: {type: number, exclusiveMinimum: 0, default: 1.5, description: Car height (m).}
      color:
        type: array
        items: {type: number, minimum: 0, maximum: 1}
        minItems: 3
        maxItems: 3
        default: [0.8, 0.1, 0.1]
        description: Body colour (RGB in 0..1).
      segment_s: {type: number, exclusiveMinimum: 0, default: 16.5, description: "Duration of each segment (s); paper: 16.5 s."}
      accel_s: {type: number, exclusiveMinimum: 0, default: 4.0, description: Duration of the uniform acceleration (and of the deceleration) phase of a segment (s); not given by the paper.}
      pause_s: {type: number, minimum: 0, default: 2.0, description: "Stop between segments, during which the car turns to the next heading (s); paper: 2 s."}

  pd:
    type: object
    description: "The PD baseline on the state (s1, s2), hand gains (src/vtd3/control/pd.py); also the base of td3.action residual and td3.warmup pd."
    additionalProperties: false
    default: {}
    properties:
      kp: {$ref: "#/definitions/nonneg_pair", default: [20.0, 20.0], description: "Proportional gains (m/s per unit of s1, s2): about 0.9 and 1.0 m/s per metre of error at 40 m."}
      kd: {$ref: "#/definitions/nonneg_pair", default: [2.0, 2.0], description: Derivative gains (m/s per unit of s per second).}
      lost_target: {type: string, enum: [hover, hold], default: hover, description: "When no target is seen: hover (zero velocity) or hold (keep the last command)."}
      beta:
        type: array
        items: {type: number, minimum: 0, exclusiveMaximum: 1}
        minItems: 2
        maxItems: 2
        default: [0.0, 0.0]
        description: "First-order low-pass on the command of each axis (x, y): a_t = beta a_t-1 + (1 - beta) PD(s_t), what a control engineer tries first against a noisy box; 0 (the default, and the paper's PD) passes PD's command through. Not in the paper."

  pi:
    type: object
    description: "A velocity-form PI on the state (s1, s2), controller pi (src/vtd3/control/pi.py): a_t = a_t-1 + ki s_t T + kp (s_t - s_t-1) per axis, T the control period, PD's signs, clipped to the max speed (the clipped command is the next step's a_t-1: no windup). The classical reference with memory: its integral removes the lag a PD keeps behind a car at constant speed. Controller pi flies kp and ki below; pi_tuned flies the gains picked from PI's front by the rule of `pi_front`, with lost_target below. Not in the paper."
    additionalProperties: false
    default: {}
    properties:
      kp: {$ref: "#/definitions/nonneg_pair", default: [20.0, 20.0], description: "Proportional gains (m/s per unit of s1, s2), on the state's change: the hand PD's kp. A starting point, not in the paper."}
      ki: {$ref: "#/definitions/nonneg_pair", default: [5.0, 5.0], description: "Integral gains (m/s per unit of s per second): about 0.2 and 0.25 m/s^2 per metre of error at 40 m, which with kp damps the loop about critically (ki = kp^2 / 4 in metres). A starting point, not in the paper."}
      lost_target: {type: string, enum: [hover, hold], default: hover, description: "When no target is seen: hover (zero velocity) or hold (keep the last command); the state's change restarts when the car is seen again."}

  pd_search:
    type: object
    additionalProperties: false
    default: {}
    description: "The search of the PD gains of controller pd_tuned (rule tune_pd; src/vtd3/analysis/pd_search.py): Optuna's TPE over (kp, kd) of each axis on seeded random tuning paths that no evaluated or held-out trajectory is, minimising Xdif + Ydif with JvX and JvY at most those of the hand gains (`pd`) on the same paths. Not in the paper, which gives no PD gains."
    properties:
      trials: {type: integer, minimum: 1, maximum: 10000, default: 40, description: "Gain sets tried, the hand gains first (so the search never returns worse than them on the tuning paths). Each costs `paths` rollouts."}
      paths: {type: integer, minimum: 1, maximum: 50, default: 2, description: "Random tuning paths; a gain set's score is the mean over them."}
      legs: {type: integer, minimum: 1, maximum: 20, default: 4, description: "Legs of each tuning path (the evaluation trajectories have 3 to 6)."}
      leg_length: {$ref: "#/definitions/positive_pair", default: [40.0, 60.0], description: "Length (m) of each leg, drawn uniformly; driven in vehicle.segment_s like the evaluation's 40-60 m legs (cruise 3.2-4.8 m/s)."}
      max_turn_deg: {type: number, minimum: 0, maximum: 180, default: 150.0, description: "Largest turn (deg) between two legs, drawn uniformly either way (the evaluation turns by 90 to 135)."}
      heading_deg: {type: array, items: {type: number, minimum: -180, maximum: 180}, minItems: 2, maxItems: 2, default: [0.0, 90.0], description: "Range (deg from world +x) of the first leg's heading, drawn uniformly: the evaluation's first legs head 0 to 59 deg, away from the drone 40 m behind."}
      kp_range: {$ref: "#/definitions/positive_pair", default: [4.0, 80.0], description: "Range of kp on each axis, sampled log-uniformly; it holds the hand kp (20)."}
      kd_range: {$ref: "#/definitions/nonneg_pair", default: [0.0, 10.0], description: "Range of kd on each axis, sampled uniformly; it holds the hand kd (2)."}
      perception:
        type: string
        enum: [projected, oracle]
        default: projected
        description: "The boxes of the tuning rollouts. projected: the car's shape projected into the camera, no frame rendered (the TD3 fast path's; a tuning path has no wall, so it is the mask box within a pixel): a step costs its physics alone. oracle: the rendered mask box. research/pd_rank_yolo.py checks that gains rank the same with YOLO in the loop."
      seed: {type: integer, minimum: 0, default: 0, description: "Seed of the tuning paths, the drone's start jitter on them and the sampler."}

  pd_front:
    type: object
    additionalProperties: false
    default: {}
    description: "PD's accuracy-smoothness front on each axis (src/vtd3/analysis/front.py; in rule all): a family of PDs, every combination of kp, kd and beta below, the same on both axes, each flown with the study's perception on every evaluation trajectory at the first seed (one job per member). Its points are results/pd_front/point{i}.json and results/tables/front.csv; each TD3 is compared with it at equal smoothness (results/tables/matched.csv) and drawn on it (Fig. 18). Not in the paper, which gives no PD gains."
    properties:
      kp:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 1
        uniqueItems: true
        default: [10.0, 20.0, 28.0, 40.0, 56.0, 80.0]
        description: "Proportional gains of the family (m/s per unit of s1, s2), the hand kp (20) among them; up to four times it, as the study's TD3 jitters up to twice as much as the hand PD in x."
      kd:
        type: array
        items: {type: number, minimum: 0}
        minItems: 1
        uniqueItems: true
        default: [2.0]
        description: "Derivative gains of the family (m/s per unit of s per second)."
      beta:
        type: array
        items: {type: number, minimum: 0, exclusiveMaximum: 1}
        minItems: 1
        uniqueItems: true
        default: [0.0, 0.6]
        description: "Low-pass factors of the family (pd.beta: a_t = beta a_t-1 + (1 - beta) PD(s_t)); 0 is PD's command unfiltered."

  pi_front:
    type: object
    additionalProperties: false
    default: {}
    description: "PI's accuracy-smoothness front on each axis, found as PD's is (src/vtd3/analysis/front.py; not in rule all, target results/tables/pi_vs_pd.md): a family of velocity-form PIs (controller pi), every combination of kp and ki below, the same on both axes, the rest the config's `pi`, each flown with the study's perception on every evaluation trajectory at the first seed (one job per member, 4 rollouts of about 20 s each). Its points are results/pi_front/point{i}.json and results/tables/pi_front.csv; each member on its front is compared with PD's front at equal smoothness and at equal accuracy (results/tables/pi_vs_pd.csv), what integral action alone buys over a PD. Controller pi_tuned flies the front's pick (rule tune_pi, results/controller/pi_tuned/gains.json; src/vtd3/analysis/pi_vs_pd.py), per axis independently: every member of the family (on PI's front or not) is read against PD's front at its own jitter on each evaluation trajectory, accuracy at equal smoothness 100 (F_E(J) - E) / F_E(J); a member undefined on any trajectory (smoother than every PD) is not eligible; the pick is the eligible member of highest mean accuracy over the trajectories, its kp and ki pi_tuned's on that axis. Not in the paper."
    properties:
      kp:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 1
        uniqueItems: true
        default: [10.0, 20.0, 40.0]
        description: "Proportional gains of the family (m/s per unit of s1, s2, on the state's change), the hand PD's and pi's kp (20) among them: the middle of PD's front (kp 10 to 80), since the integral adds the stiffness at low frequency that a PD buys with kp."
      ki:
        type: array
        items: {type: number, minimum: 0}
        minItems: 1
        uniqueItems: true
        default: [2.0, 5.0, 15.0]
        description: "Integral gains of the family (m/s per unit of s per second), pi's ki (5) among them. The loop is about critically damped at ki = kp^2 / 4 in metres (pi.ki), about 1.2, 5 and 19 for kp 10, 20 and 40 at 40 m: so each kp is flown below, near and above its critical ki, from a slow integral (damping ratio 3) to a ringing one (0.3). 0 would make a member a P on the state's change."

  report:
    type: object
    additionalProperties: false
    default: {}
    description: The comparison's tables, figures and reproduction report (tables.py, claims.py, figures/ and report.py in src/vtd3/analysis).
    properties:
      tolerance_pp: {type: number, minimum: 0, maximum: 100, default: 5.0, description: "A paper improvement counts as reproduced ('holds') when the lower bound of our interval is at most this many percentage points below it."}
      confidence: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.95, description: "Confidence level of every interval of TD3's improvement over a PD (tables, claims check)."}
      bootstrap_resamples: {type: integer, minimum: 100, maximum: 1000000, default: 9999, description: "Resamples of the seeds per interval (scipy.stats.bootstrap, paired by seed); with bootstrap_seed fixed, the same runs give byte-identical tables."}
      bootstrap_seed: {type: integer, minimum: 0, default: 0, description: "Seed of the bootstrap's resampling; each interval starts from it afresh, so adding a trajectory or a controller leaves the other intervals unchanged."}
      bootstrap_method: {type: string, enum: [BCa, percentile, basic], default: BCa, description: "scipy.stats.bootstrap's interval method. BCa (scipy's default) corrects the percentile interval for the bias and skew of the ratio statistic."}
      videos: {type: [array, "null"], items: {type: string}, uniqueItems: true, default: null, description: "Evaluated trajectories (names in `evaluate`) whose PD | TD3 video of the first seed `rule all` builds and the HTML report embeds, where both controllers run; null: every evaluated one. Each video replays two rollouts, so the smoke run makes one (docs/study.md, Rollout videos)."}

  dataset:
    type: object
    additionalProperties: false
    default: {}
    description: "The rendered vehicle dataset (paper Section 4.1.1; src/vtd3/perception/dataset.py). Images have the camera's size."
    properties:
      images: {type: integer, minimum: 10, default: 400, description: "Number of images; paper: 400."}
      val_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.1, description: "Share of each scenario drawn (seeded) into the validation split; paper: 10 %."}
      empty_fraction: {type: number, minimum: 0, maximum: 0.5, default: 0.04, description: "Share of frames with no car (label file empty), so that the detector learns that walls and ground are not cars; not in the paper."}
      distance_m: {$ref: "#/definitions/positive_pair", default: [10.0, 80.0], description: "Horizontal camera-to-car distance (m), drawn uniformly; the paper says only 'various distances'."}
      altitude_m: {$ref: "#/definitions/positive_pair", default: [2.0, 10.0], description: "Camera altitude (m), drawn uniformly; pairs that put the car outside the frame are drawn again."}
      occluded_visible: {$ref: "#/definitions/positive_pair", default: [0.25, 0.75], description: "Range of the visible fraction of the car accepted for the front- and rear-occluded scenarios."}
      seed: {type: integer, minimum: 0, default: 0, description: "Seed of every draw (poses, light, colours, split)."}

  detector:
    type: object
    additionalProperties: false
    default: {}
    description: "YOLOv8 training (paper Section 4.1.2; src/vtd3/perception/detector.py). Keys are ultralytics' train arguments."
    properties:
      model: {type: string, pattern: "\\.ya?ml$", default: yolov8n.yaml, description: "Ultralytics model yaml, built from scratch; paper: YOLOv8l with COCO weights (config/paper.yaml)."}
      weights: {type: [string, "null"], default: null, description: "Optional .pt file you own whose matching layers initialise the model (e.g. COCO weights); nothing is ever downloaded."}
      epochs: {type: integer, minimum: 1, default: 22, description: "Training epochs; paper: 300. 22 meet the quality bar (docs/study.md) within 30 min on the 2-core CPU."}
      batch: {type: integer, minimum: 1, default: 16, description: "Batch size; paper: 4."}
      nbs: {type: integer, minimum: 1, default: 16, description: "Nominal batch size: ultralytics accumulates the gradients of nbs / batch batches into one optimizer step. Its default, 64, would make 6 steps an epoch of 360 images; 16 makes one a batch. Not given by the paper. At least `batch`."}
      imgsz: {type: integer, minimum: 64, maximum: 1920, multipleOf: 32, default: 416, description: "Training and inference size (px, longest side); paper: 640. 416 keeps a 40 m car 16 px wide and one detection at 30 ms on one core."}
      optimizer: {type: string, enum: [SGD, Adam, AdamW], default: SGD, description: "Optimiser; paper: SGD."}
      lr0: {type: number, exclusiveMinimum: 0, default: 0.01, description: "Initial learning rate; paper: 0.01."}
      lrf: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.01, description: "Final learning rate as a fraction of lr0; paper: 0.0001 = 0.01 x lr0."}
      cos_lr: {type: boolean, default: true, description: "Cosine learning-rate decay from lr0 to lr0 x lrf; paper: cosine annealing."}
      momentum: {type: number, minimum: 0, maximum: 1, default: 0.937, description: "SGD momentum; paper: 0.937."}
      weight_decay: {type: number, minimum: 0, default: 0.0005, description: "Weight decay; paper: 0.0005."}
      warmup_epochs: {type: number, minimum: 0, default: 3.0, description: "Linear warm-up epochs (ultralytics default; not given by the paper); at most epochs - 1, as ultralytics leaves the last epoch to regular training."}
      fliplr: {type: number, minimum: 0, maximum: 1, default: 0.5, description: "Probability of a horizontal flip; paper: random horizontal flips."}
      scale: {type: number, minimum: 0, maximum: 1, default: 0.5, description: "Random scale gain (+-); paper: scale transformations."}
      mosaic: {type: number, minimum: 0, maximum: 1, default: 1.0, description: "Probability of mosaic augmentation (ultralytics default; not named by the paper)."}
      close_mosaic: {type: integer, minimum: 0, default: 10, description: "Last epochs trained without mosaic (ultralytics default); at or above `epochs`, every epoch is (the smoke run's one)."}
      threads: {type: integer, minimum: 1, maximum: 256, default: 2, description: "CPU threads for training; ultralytics alone would cap them at cpu_count - 1."}
      workers: {type: integer, minimum: 0, maximum: 64, default: 0, description: "Data loader processes that decode and augment the training batches beside the training thread (ultralytics' workers, which it caps at the CPU count); 0: in the training thread."}
      cache: {type: boolean, default: false, description: "Ultralytics' image cache (cache=ram): every training image decoded and resized once and kept in memory (a few MB for this dataset) instead of read from its file each time it is drawn."}
      seed: {type: integer, minimum: 0, default: 0, description: "Training seed."}
      runtime: {type: string, enum: [openvino, onnx, torch], default: openvino, description: "What runs the trained detector in the rollouts and the TD3 training: openvino or onnx run the model the export_detector job makes of best.pt (ultralytics export; OpenVINO measured fastest on this CPU, docs/performance.md), torch runs best.pt itself. Paper: PyTorch (on a GPU)."}
      precision: {type: string, enum: [fp32, fp16, int8], default: fp32, description: "Weights of the exported model: fp32, fp16 (half the file, computed at the runtime's default precision) or int8 (static quantisation calibrated on the train split). torch runs fp32 only. ONNX Runtime's int8 lost 0.04-0.06 mAP50-95 here, over the 0.01 the export job allows; OpenVINO's (nncf, calibrated at the loop's letterbox with full bias correction) stayed within 0.003 at 60 % of fp32's detection time (docs/performance.md)."}

  tracker:
    type: object
    additionalProperties: false
    default: {}
    description: "BoT-SORT settings (ultralytics botsort.yaml; paper Section 3.3), ReID off as in the paper. One frame is one control step."
    properties:
      track_high_thresh: {type: number, minimum: 0, maximum: 1, default: 0.25, description: "First-association score threshold."}
      track_low_thresh: {type: number, minimum: 0, maximum: 1, default: 0.1, description: "Second-association score threshold; also the detector's confidence floor (as in ultralytics' model.track)."}
      new_track_thresh: {type: number, minimum: 0, maximum: 1, default: 0.25, description: "Score a leftover detection needs to start a new track."}
      track_buffer: {type: integer, minimum: 1, default: 30, description: "Control steps a lost track is kept for re-identification (30 x 0.3 s = 9 s)."}
      match_thresh: {type: number, minimum: 0, maximum: 1, default: 0.8, description: "Largest association cost (1 - IoU, fused with the score) accepted as a match."}
      fuse_score: {type: boolean, default: true, description: "Fuse the detection score into the IoU cost."}
      gmc_method: {type: string, enum: [sparseOptFlow, orb, sift, ecc, none], default: sparseOptFlow, description: "Global motion compensation of the moving camera; paper: on (OpenCV sparse optical flow + RANSAC)."}
      gmc_downscale: {type: integer, minimum: 1, maximum: 16, default: 4, description: "Global motion compensation runs on the frame shrunk by this factor (each side). Paper and ultralytics' BOTSORT: 2; 4 works on a quarter of the pixels and cost a third of GMC's time at 2 (docs/performance.md)."}

  env:
    type: object
    additionalProperties: false
    default: {}
    description: The TD3 training environment (paper Section 4.2.1; src/vtd3/rl/env.py).
    properties:
      relocate_steps: {type: integer, minimum: 1, default: 100, description: "Control steps between two random placements of the car in the field of view; one placement is one episode. Paper: 100."}
      distance_range: {$ref: "#/definitions/positive_pair", default: [30.0, 80.0], description: "Distance (m) of a placed car ahead of the drone, drawn uniformly; not given by the paper. s2 then spans -0.75 to +0.78, from a car at 30 m to one that pulls away to 80 m, which covers the rollouts' boxes around the 40 m goal. Rspeed's far branch (s2 > 1.5) needs a car nearer than 25 m, so it never pays here; placing cars that near (20-70 m) spread the critic over s2 up to 3 and left it too coarse near the target, and 30-55 m left the policy lost when the car pulled away (docs/td3.md)."}
      lateral_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.7, description: "Largest lateral offset of a placed car, as a fraction of the half field of view at its distance; not given by the paper."}
      box:
        type: string
        enum: [perception, projected]
        default: perception
        description: "Where a training step's box comes from. perception: render the frame and run the configured `perception` (oracle, yolo or yolo_raw), the paper's end-to-end setting. projected: the training fast path, the car's shape projected into the camera with no frame rendered (within a pixel of the mask box; src/vtd3/perception/projected.py), so a step costs its physics alone. Rollouts always render."
      box_noise:
        type: string
        enum: [detector, none]
        default: detector
        description: "With `box: projected`: detector perturbs every box with the trained YOLO's box error, fitted on the dataset's validation images (results/detector/box_noise.json); none keeps the exact projected box (the smoke run, whose one-epoch detector finds nothing to fit)."
      moving_fraction: {type: number, minimum: 0, maximum: 1, default: 0.0, description: "Share of the episodes in which the car drives a random multi-leg path (the evaluation's speed profile: accelerate, cruise, decelerate, stop and turn) instead of standing parked. Paper: 0, the car is parked; it never drives the evaluation trajectories themselves."}
      legs: {type: array, items: {type: integer, minimum: 1}, minItems: 2, maxItems: 2, default: [1, 3], description: "Fewest and most legs of a moving car's path, drawn uniformly."}
      leg_length: {$ref: "#/definitions/positive_pair", default: [20.0, 60.0], description: "Length (m) of each leg, drawn uniformly; driven in vehicle.segment_s like the evaluation legs, so 20-60 m is 1.8-4.8 m/s at cruise (the evaluation: 4.0-5.6)."}
      max_turn_deg: {type: number, minimum: 0, maximum: 180, default: 150.0, description: "Largest turn (deg) between two legs, drawn uniformly either way (the evaluation turns by 90 to 180)."}
      pause_range: {$ref: "#/definitions/nonneg_pair", default: [0.5, 4.0], description: "Stop (s) between two legs while the car turns, drawn per episode (the evaluation: vehicle.pause_s, 2 s)."}

  reward:
    type: object
    additionalProperties: false
    default: {}
    description: "The TD3 reward: paper Section 3.4.4's R = W1 Rs + W2 Rspeed + W3 Rstability, or the dense or the privileged form (src/vtd3/rl/reward.py)."
    properties:
      weights: {type: array, items: {type: number, minimum: 0}, minItems: 3, maxItems: 3, default: [100.0, 0.1, 0.2], description: "W1, W2, W3; not given by the paper. W1 = 100 makes one full-speed step toward a car 40 m ahead worth about 9, so that progress outweighs the lost-target penalty (with W1 = 10 the policy learns to back away, where |s1| + |s2| tends to 1 and the car is never lost); the +-v terms stay small tie-breakers, which keeps reward/lost_target moderate."}
      unit: {type: number, exclusiveMinimum: 0, default: 1.0, description: "v, the magnitude of Rspeed and Rstability; not given by the paper (only W2 v and W3 v matter)."}
      far_state: {type: number, exclusiveMinimum: 0, default: 1.5, description: "|s| above which an axis counts as far off in Rspeed; paper: 1.5."}
      fast_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.9, description: "Rspeed pays when the command on a far axis exceeds this fraction of the max speed; paper: 0.9."}
      near_s1: {type: number, exclusiveMinimum: 0, default: 0.015, description: "|s1| under which the drone is on target laterally in Rstability; paper: 0.015."}
      near_s2: {type: number, exclusiveMinimum: 0, default: 0.02, description: "|s2| under which the drone is on target in distance in Rstability; paper: 0.02."}
      still_speed: {type: number, exclusiveMinimum: 0, default: 0.1, description: "Command (m/s) under which an on-target axis counts as still in Rstability; paper: 0.1."}
      stability_axes: {type: string, enum: [any, each], default: any, description: "Rstability: `any` pays +v when either axis is on target and still, -v otherwise (paper, Eq. 12); `each` pays +v/2 or -v/2 per axis, so that a policy gains by settling both axes, not just one (docs/td3.md)."}
      form: {type: string, enum: [paper, dense, privileged], default: paper, description: "paper: Eqs. (9)-(12) with `weights`. dense: We Rerror + Wc C with `dense_weights`, a penalty on |s1| and |s2| on every step and on the change term C of `change_of`, by default the change of command (not in the paper; src/vtd3/rl/reward.py). privileged: Wx Rx + Wy Ry + Wc C with `privileged_weights`, the true lateral offset and error to the following distance in metres, as the metrics' Xdif and Ydif measure them, which the training simulator knows; the actor still sees the box alone (not in the paper)."}
      dense_weights: {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2, default: [1.0, 1.0], description: "We, Wc of the dense form: the tracking error (mean of |s1| and min(|s2|, 1)), in [-1, 0], and the change term of `change_of` (by default the squared change of command in units of Max, over 8, also in [-1, 0]). Wc weighs the change term in the privileged form too; `change_weights`, where given, replace it with one weight per axis."}
      change_weights:
        oneOf:
          - {type: "null"}
          - {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2}
        default: null
        description: "Wc_x, Wc_y: the weights of the change term's x and y parts in the dense and privileged forms, per unit of the term `change_of` picks (Rchange; Rjitter, per (m/s)^2; Rjerk, per (m/s^3)^2). null: dense_weights' Wc on their sum, the same weight on both axes."
      change_of: {type: string, enum: [command, velocity, acceleration], default: command, description: "The change term C the dense and privileged forms pay, on each axis. command: Rchange, the change of command, ((a_t - a_t-1) / Max)^2 / 8 (unitless, at most 1/2 an axis). velocity: Rjitter, the mean square of the change of the drone's measured velocity over each log period of the step, in (m/s)^2, so that its mean over an episode is the metrics' JvX^2 and JvY^2. acceleration: Rjerk, the mean square of the measured velocity's second difference over the log period squared, in (m/s^3)^2, JrmsX^2 and JrmsY^2 over an episode. The last two clip each difference at `max_acceleration`. Every step logs all three, whichever pays."}
      max_acceleration: {type: number, exclusiveMinimum: 0, default: 10.0, description: "The largest horizontal acceleration (m/s^2) Rjitter and Rjerk price; a larger measured change is priced as this one (a velocity change of max_acceleration log_period_s in one log period, a second difference of 2 max_acceleration log_period_s), so that both terms are bounded and so is the lost-target bound. 10 m/s^2 is about g tan(45 deg), what the cascade's tilt limit (px4.MPC_TILTMAX_AIR) lets the drone reach in level flight: flown with random full-speed commands (+-Max on each axis every step) in the training env, the drone's velocity changed by at most 0.9 m/s in a log period and its second difference stayed under 55 m/s^3, so the clip does not bind."}
      privileged_weights: {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2, default: [0.025, 0.025], description: "Wx, Wy of the privileged form, per metre: Rx = -|x_drone - x_car| and Ry = -|y_car - y_drone - desired_distance|, each the mean over the step's log samples after the command was set and clipped at sim.desired_distance, so each lies in [-desired_distance, 0] m. 0.025 = 1 / 40: an error of the following distance, the largest priced, costs 1, as Rerror does at its worst."}
      lost_target: {type: number, maximum: 0, default: -50.0, description: "Reward of the step on which perception loses the car; the episode ends there. Not in the paper. Below the worst return of going on, so that losing the car never pays: -(W2 + W3) v / (1 - gamma) for the paper form, -(We + the worst Wc C) / (1 - gamma) for the dense one and -((Wx + Wy) desired_distance + the worst Wc C) / (1 - gamma) for the privileged one, where the worst Wc C sums each axis's weight times the most the change term costs it (src/vtd3/rl/reward.py)."}

  td3_paper:
    type: object
    additionalProperties: false
    default: {}
    description: "Controller td3_paper: TD3 trained as the paper writes it, beside the study's td3 on the same seeds, loop and detector (src/vtd3/config/recipes.py)."
    properties:
      recipe: {type: string, default: config/paper.yaml, description: "The config file (relative to the workflow's directory) whose td3, reward and env sections, and only those, over this schema's defaults, train and fly td3_paper: config/paper.yaml, the paper's own values (absolute action, Eqs. 9-12, Table 2, YOLOv8 + BoT-SORT on rendered frames)."}

  td3:
    type: object
    additionalProperties: false
    default: {}
    description: "TD3 (stable-baselines3) with the paper's Table 2 and its three training stages (src/vtd3/rl/training.py; the policy as a controller: src/vtd3/control/td3.py)."
    properties:
      net_arch: {type: array, items: {type: integer, minimum: 1}, minItems: 1, default: [64, 64], description: "Hidden layers of the actor and of both critics (ReLU); paper: 2 x 64."}
      learning_rate: {type: number, exclusiveMinimum: 0, default: 0.001, description: "Adam learning rate of the actor and the critics; paper: 0.001."}
      gamma: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.99, description: "Discount factor; paper: 0.99."}
      buffer_size: {type: integer, minimum: 1, default: 1000000, description: "Replay buffer capacity (transitions); paper: 1e6."}
      batch_size: {type: integer, minimum: 1, default: 64, description: "Minibatch size; paper: 64."}
      train_freq: {type: integer, minimum: 1, default: 50, description: "Environment steps between two updates (UPDATE_INTERVAL); paper: 50."}
      gradient_steps: {type: integer, minimum: 1, default: 500, description: "Gradient steps per update (one agent.Update of Algorithm 1); not given by the paper. 500 = ten per environment step collected: with one per step (50) the critic is too rough after 2000 steps and the policy flees the car."}
      random_steps: {type: integer, minimum: 0, default: 1000, description: "Stage 1: uniformly random actions (RANDOM_STEPS, SB3 learning_starts); paper: 1000."}
      warmup: {type: string, enum: [random, pd], default: random, description: "Who flies stage 1. random: uniformly random actions, the paper's. pd: the PD baseline (the pd section's gains) with the stage-2 noise's initial std (noise_sigma) added, so the replay buffer starts with the states and actions of a tracking flight, as DDPGfD seeds its buffer with demonstrations (Vecerik et al. 2017). Not in the paper: the critic of a policy trained from random actions ranks PD's action below its own where flying it gains (docs/td3.md)."}
      pd_share: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.0, description: "Share of the steps of stages 2 and 3 on which the PD baseline's command (plus that step's noise) flies instead of the policy's, drawn per step, so the replay buffer keeps PD's action on the states the policy reaches. 0: the paper's (the policy flies every step). Not in the paper: with PD's demonstrations only in stage 1 (warmup: pd) the critic still ranks PD's action below its policy's on those states (docs/td3.md)."}
      noise_steps: {type: integer, minimum: 0, default: 500, description: "Stage 2: policy plus decaying Gaussian noise (TD3_NOISE_STEPS); paper: 500."}
      policy_steps: {type: integer, minimum: 0, default: 500, description: "Stage 3: the pure policy, noise off (TD3_STEPS); paper: 500."}
      noise_sigma: {type: number, minimum: 0, default: 0.15, description: "Initial std of the stage-2 noise, in units of the max action; paper Explore_noise: 0.15."}
      noise_decay: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.998, description: "Factor applied to the noise std after every stage-2 step; paper Explore_noise_decay: 0.998."}
      tau: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.005, description: "Soft target update rate; not given by the paper (SB3 and TD3 paper default)."}
      policy_delay: {type: integer, minimum: 1, default: 2, description: "Critic updates per actor update; not given by the paper (TD3 default)."}
      target_policy_noise: {type: number, minimum: 0, default: 0.2, description: "Std of the target policy smoothing noise; not given by the paper (TD3 default)."}
      target_noise_clip: {type: number, minimum: 0, default: 0.5, description: "Clip of the target policy smoothing noise; not given by the paper (TD3 default)."}
      frame_stack: {type: integer, minimum: 1, maximum: 8, default: 1, description: "How many of the last states (s1, s2) the actor and the critics see, oldest first (SB3 VecFrameStack; zeros before the first). Paper: 1, the state alone. With 2 the policy also sees how the box moved over the last step, as the PD baseline's derivative term does (an ablation; docs/td3.md)."}
      observe_command: {type: boolean, default: false, description: "Append the previous command (vx, vy) / Max to the state the actor and the critics see. Paper: false, the state alone. The velocity loop takes about 1.3 s to follow a setpoint, so (s1, s2) alone does not tell a drone that is about to overshoot from one that is still; its own last command does, and it is no sensor (docs/td3.md)."}
      observe_previous_state: {type: boolean, default: false, description: "Append the previous state s_t-1 (the (s1, s2) seen one step before) to what the actor and the critics see, so that they see how the box moved, as PD's derivative (s_t - s_t-1) / T does (src/vtd3/control/observation.py). The previous state rather than the box's velocity: its bounds and its sensor noise are the state's, so CAPS' spatial noise perturbs it with the same std, where a velocity's noise would be sqrt(2) / T times the state's and need its own; the velocity is one linear layer away. After a reset or a loss it is the state itself (at rest, where PD's derivative restarts), not the zeros of frame_stack 2. Paper: false."}
      observe_base_command: {type: boolean, default: false, description: "action residual: append PD's command for the current state (the residual's base, (vx, vy) / Max: what a zero output flies) to what the actor and the critics see, so that they can answer what PD does (the kicks its derivative takes from a noisy box) instead of inferring it from the state. Needed by caps_on: command. Paper: false."}
      observe_integral: {type: [number, "null"], minimum: 0, exclusiveMaximum: 1, default: null, description: "A leak factor: append the leaky integral of the state, I_t = leak I_t-1 + s_t T per axis (T the control period; I_t-1 zero after a reset or a loss, so I_0 = s_0 T), to what the actor and the critics see: a memory of the error, with which a residual can remove the lag PD keeps behind a driving car, as a PI's integral does (src/vtd3/control/pi.py). 1 / (1 - leak) is about how many steps it remembers (0: s_t T alone). null: off, the paper's."}
      privileged_critic: {type: boolean, default: false, description: "Training only: give both critics (and their targets) the privileged state the training simulator knows, after the actor's stacked observation, while the actor still sees the box alone (asymmetric actor-critic, Pinto et al. 2018). Four numbers at the end of each step, not stacked: the drone's true lateral offset to the car (x_car - x_drone) / D and its true error to the following distance (y_car - y_drone - D) / D, each clipped to [-1, 1] (D = sim.desired_distance; what Xdif and Ydif measure, clipped as the privileged reward clips them), and the car's velocity relative to the drone (v_car - v_drone) / Max on x and y, clipped to [-2, 2] (two speeds of at most Max; the config check keeps training's moving cars under Max). Why: the box is a noisy, lagged view that hides the drone's and the car's velocities, so a critic that sees only the box averages the value of states it cannot tell apart; the offsets are what the metrics price and the relative velocity is their rate, so with them the critic values the state the reward is about, and its gradient still reaches an actor that sees only the box. The altitude is left out: no command moves it. The actor's features drop the block, so the saved policy flies rollouts from the box-only observation (src/vtd3/control/asymmetric.py). Paper: false."}
      action: {type: string, enum: [absolute, increment, residual], default: absolute, description: "What the actor's output in [-1, 1]^2 means. absolute: the command (vx, vy) / Max, the paper's. increment: the change of command, a_t = clip(a_t-1 + u Max max_increment, -Max, Max), the velocity form of a PI controller: a policy that holds its output still holds its command, so a steady lag can be integrated away and a command can change by at most max_increment Max per step (not in the paper; docs/td3.md). Needs observe_command, since the actor must know the command it changes. residual: a correction to the PD baseline's command for the same state (the pd section's gains), a_t = clip(PD(s_t) + u Max max_residual, -Max, Max), residual policy learning (Silver et al. 2018; Johannink et al. 2019): an output of zero flies PD, so TD3 starts from PD's law and learns what to add (not in the paper; docs/td3.md)."}
      max_residual: {type: number, exclusiveMinimum: 0, maximum: 2, default: 0.5, description: "action residual: the largest correction to PD's command, in units of Max (0.5 = up to 3 m/s either way at Max 6 m/s)."}
      max_increment: {type: number, exclusiveMinimum: 0, maximum: 2, default: 0.25, description: "action increment: the largest change of command in one control step, in units of Max (0.25 = 1.5 m/s per 0.3 s at Max 6 m/s, 5 m/s^2)."}
      lost_target: {type: string, enum: [hover, hold], default: hover, description: "Rollouts: when no target is seen, hover (zero velocity) or hold (keep the last command), as for pd."}
      caps_temporal: {type: number, minimum: 0, default: 0.0, description: "lambda_T of CAPS (Mysore et al., ICRA 2021): weight of the mean |pi(s_t) - pi(s_t+1)| added to the actor loss, so that successive states get similar commands. Paper: 0 (not used)."}
      caps_on: {type: string, enum: [correction, command], default: correction, description: "What CAPS' temporal term smooths. correction: the actor's output u, Mysore et al.'s pi(s). command: the command that flies, clip(PD(s) / Max + max_residual u, -1, 1) in units of Max (action residual), so that the actor is paid for cancelling PD's changes of command, not only for holding its own correction still; PD's part is read from the observation, so it needs observe_base_command. In units of Max the same caps_temporal prices a change of u max_residual times less. The spatial term stays on u: its noise moves the state, not the observed PD command. Paper: CAPS not used."}
      caps_spatial: {type: number, minimum: 0, default: 0.0, description: "lambda_S of CAPS: weight of the mean |pi(s) - pi(s + noise)| added to the actor loss, the noise on (s1, s2) only, with `caps_sigma`. Paper: 0 (not used)."}
      caps_sigma:
        oneOf:
          - {type: "null"}
          - {$ref: "#/definitions/positive_pair"}
        default: null
        description: "Std of the spatial CAPS noise on s1 and s2. null: the std that the fitted detector box noise gives a car at the following distance (needs env.box_noise: detector); a pair overrides it."
required: [trajectories]
