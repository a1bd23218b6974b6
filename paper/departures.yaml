# Every way this reproduction departs from the paper, with its reason. The report lists them all
# (src/vtd3/analysis/report.py). Every engineer appends here when a choice differs from the paper or fills
# a gap the paper leaves. Keys: topic, paper, ours, reason, and optionally `when`: a mapping of
# dotted config keys to values, so that the entry is listed only for configs that have them
# (a list value matches when it contains the given one; {not: V} matches any value but V).
- topic: Simulator
  paper: SIGMA Free (UE4 rendering, the flight controller in the loop) on a Windows GPU machine.
  ours: >-
    PyBullet in DIRECT mode (TinyRenderer on the CPU) with our own F450 rigid body: rotors with
    thrust and moment coefficients, first-order motor lag and linear drag (src/vtd3/sim/).
  reason: >-
    SIGMA needs UE4 and a GPU; the reproduction must run headless, offline and from one command
    on a 2-core CPU.
- topic: Flight controller
  paper: PX4 as the low-level controller of the F450, in the loop of the simulator.
  ours: >-
    A PX4-style cascade written in Python (velocity PID -> thrust and tilt -> attitude P -> rate
    PID -> mixer) with PX4's parameter names and v1.14 defaults (src/vtd3/sim/px4.py), fed the
    ideal state of the rigid body instead of an EKF2 estimate.
  reason: >-
    PX4 SITL cannot be embedded in a PyBullet loop on this machine. The tracking controllers only
    send velocity setpoints (vx, vy) every 0.3 s, so what matters is the cascade's response to a
    setpoint, which we keep; the estimator's noise is not modelled.
- topic: Third wall of the square-wave trajectory
  paper: Walls at (55, 95), (105, 145) and (155, 105).
  ours: Walls at (55, 95), (105, 145) and (155, 95).
  reason: >-
    A wall at y = 105 stands 5 m beyond the car's y = 100 leg, on the far side from a drone 40 m
    behind it, so it can hide nothing; y = 95 mirrors the first wall and makes the paper's third
    occlusion happen (config/config.yaml).
- topic: Camera
  paper: 1280 x 720 images (Section 4.1.1); field of view and mounting not given.
  ours: >-
    60 deg horizontal field of view, on a roll- and pitch-stabilised gimbal pitched 5 deg down,
    heading fixed along +y (config camera.*); 640 x 360 px by default.
  reason: >-
    CPU rendering time; the field of view and mount are unspecified, and these put a car 40 m
    ahead near the image centre from 4 m of altitude.
- topic: Frame size
  paper: 1280 x 720 images (Section 4.1.1), read by YOLOv8 at 640 px.
  ours: >-
    416 x 234 px frames, the detector's input size (detector.imgsz 416), for the dataset, the
    TD3 training and every rollout.
  reason: >-
    YOLO letterboxes a larger frame to 416 x 234 before it reads it, so rendering more pixels
    only costs TinyRenderer time (about twice as much at 640 x 360). PD with YOLO + BoT-SORT
    flew the four trajectories on seeds 0-4 with the same Xdif, Ydif, JvX and JvY at 416 x 234
    as at 640 x 360 (docs/study.md, "Choices for a 2-core CPU").
  when: {camera.width: 416}
- topic: Trajectory geometry
  paper: >-
    Four shapes (Fig. 11), 16.5 s per segment in three phases (uniform acceleration, constant
    speed, uniform deceleration) and a 2 s stop to turn; leg lengths and phase durations not
    given.
  ours: >-
    Legs of 40-60 m (waypoints in config/config.yaml) and a 4 s acceleration and deceleration
    phase in each 16.5 s segment, so the car's top speed (4.6-5.6 m/s) stays under the drone's
    6 m/s.
  reason: The paper does not give the leg lengths or the phase durations.
- topic: Ydif
  paper: >-
    Ydif = mean |y_drone - y_vehicle - 40|, described as the deviation from the 40 m distance.
  ours: Ydif = mean |y_vehicle - y_drone - 40|, the deviation the text describes.
  reason: >-
    With the drone behind the car (y_drone < y_vehicle) the printed formula is about 80 m for
    perfect tracking; the text's definition is the only reading under which a lower Ydif is
    better (src/vtd3/analysis/metrics.py).
- topic: Velocity jitter Jv
  paper: >-
    Described as the standard deviation of the first difference of the velocity; the formula is
    the root mean square of that difference.
  ours: The formula, sqrt(sum (v[i+1] - v[i])^2 / (N - 1)), on the drone's measured vx and vy.
  reason: The text and the formula disagree; the formula is the one printed.
- topic: Seeds and spread
  paper: One run per controller and trajectory; no spread reported, and the claims compare single numbers.
  ours: >-
    Every run is repeated for each configured seed: the seed draws the drone's start within 1 %
    of (30, 60, 4) and, for TD3, its own training, so the PD and TD3 runs of one seed are a
    pair. Tables and bar figures give the mean and the sample standard deviation over seeds,
    the improvement of the means with its confidence interval (scipy's bootstrap of the seeds,
    paired), and the number of seeds on which TD3 beats PD. A claim holds when the interval's
    lower bound reaches the paper's number minus the tolerance, and is undecided when the
    interval holds zero; it is checked against each PD (hand and searched gains) separately.
  reason: >-
    A single run cannot tell a controller's difference from the luck of one start, nor a mean
    over a few seeds a real difference from their spread.
- topic: Improvement
  paper: The improvement of TD3 over PD in percent, formula not printed.
  ours: 100 (PD - TD3) / PD of the means over seeds, positive when TD3 is better.
  reason: Every metric is an error or a roughness, so a relative reduction is the natural reading.
- topic: Perception
  paper: YOLOv8 detections tracked by BoT-SORT.
  ours: >-
    The ground-truth box of the car's visible pixels from the segmentation mask (perception:
    oracle).
  reason: This run's config chose the oracle perception, which isolates the controllers.
  when: {perception: oracle}
- topic: Perception
  paper: YOLOv8 detections tracked by BoT-SORT.
  ours: >-
    YOLOv8 detections without a tracker: each frame's highest-confidence box at or above
    tracker.track_high_thresh, nothing carried from one frame to the next (perception: yolo_raw,
    src/vtd3/perception/raw.py).
  reason: This run's config chose the raw detections, the ablation of what BoT-SORT contributes.
  when: {perception: yolo_raw}
- topic: Dataset source and labels
  paper: >-
    400 images of the vehicle collected in SIGMA (UE4) at 1280 x 720 and labelled by hand with
    Labelme; three scenarios (unoccluded, front half occluded, rear half occluded).
  ours: >-
    400 images rendered by the closed loop's own PyBullet camera at its size (640 x 360 by
    default), labelled with the box of the car's visible pixels in the segmentation mask; the
    same three scenarios in equal shares (the occluders are the trajectories' 8 m x 5 m grey
    wall, placed so that its edge splits the car and 25-75 % of it stays visible), plus 4 % of
    frames with no car (src/vtd3/perception/dataset.py).
  reason: >-
    The images must come from the simulator the drone flies in. Mask labels are exact, where a
    hand label is not, and an occluded car is labelled by what can be seen of it. Car-free
    frames (some with a wall) teach the detector that a wall hiding the car is not a car.
- topic: Dataset variety
  paper: Various lighting conditions, distances, altitudes and environmental contexts (ranges not given).
  ours: >-
    Light direction (elevation 20-85 deg), colour, ambient, diffuse and specular drawn per image;
    any car colour (hue, saturation, brightness); distance 10-80 m, altitude 2-10 m (pairs that
    put the car out of frame drawn again); any heading (side-on within 50 deg for the occluded
    scenarios); the car anywhere across the frame; one ground texture, and the sky is
    TinyRenderer's flat background. Split 90/10, seeded and stratified by scenario.
  reason: >-
    The paper gives no ranges; these cover what the closed loop shows (a car 20-60 m ahead from
    4 m) with margin. PyBullet's renderer has no sky or scenery to vary.
- topic: Detector size, initialisation and schedule
  paper: >-
    YOLOv8l initialised from COCO weights, 300 epochs, batch 4, 640 x 640 input, on an RTX 4070
    Ti Super.
  ours: >-
    YOLOv8n built from yolov8n.yaml (random initialisation, nothing downloaded), 22 epochs,
    batch 16 with one optimizer step per batch (nbs 16), a smaller input (detector.imgsz, the
    next entry), on 2 CPU cores; the paper's sizes are the detector.* keys model, epochs, batch
    and imgsz, for a GPU. A user may name COCO weights they own in
    detector.weights.
  reason: >-
    The quality bar (val mAP50 >= 0.90 and mAP50-95 >= 0.60) must be met in under 30 minutes on
    a 2-core CPU, offline: YOLOv8l is about 20 times the compute of YOLOv8n, and COCO weights
    would have to be downloaded. Ultralytics' nominal batch of 64 would accumulate 4 batches per
    step, leaving 6 optimizer steps an epoch on 360 images: too few to learn from scratch in
    22 epochs (mAP50-95 0.20 after 10 epochs, against 0.43 with a step per batch).
  when: {detector.model: yolov8n.yaml}
- topic: Detector input size
  paper: 640 x 640 input.
  ours: 416 px (detector.imgsz), a 416 x 256 letterbox of the 416 x 234 frame; a car 40 m ahead is about 16 px wide in it.
  reason: >-
    On the 2-core CPU one detection costs about 30 ms at 416 px in PyTorch, 50 ms at 640. At
    320 px the detector still met the quality bar (val mAP50 0.994, mAP50-95 0.659), but PD held
    the distance worse with its boxes (the triangle's Ydif 4.03 m against 2.68, the square's
    JvY +28 %) and its int8 model lost 0.0195 mAP50-95, so 416 was kept (docs/performance.md).
  when: {detector.imgsz: 416}
- topic: Detector training settings kept and added
  paper: SGD, momentum 0.937, weight decay 0.0005, cosine decay of the learning rate from 0.01 to 0.0001, random horizontal flips and scale transformations.
  ours: >-
    The same, plus ultralytics' defaults the paper does not mention: 3 warm-up epochs, mosaic
    (off for the last 10 epochs), HSV and translation augmentation.
  reason: These are the defaults of the ultralytics trainer the paper used; with a few hundred images, mosaic matters most.
- topic: Tracker details
  paper: BoT-SORT without ReID, with camera motion compensation; how the target is chosen among tracks is not said.
  ours: >-
    Ultralytics' BOTSORT with its botsort.yaml settings (track_buffer counted in 0.3 s control
    steps), ReID off, sparse-optical-flow GMC; the target is the first confirmed track with the
    highest score, kept while BoT-SORT outputs its id; when that id is not output there is no
    target, unless another track is, which then becomes the target if nearest to the last seen
    box (src/vtd3/perception/tracker.py).
  reason: >-
    The paper follows a single car and leaves the target choice open; this rule never swaps the
    target while it is tracked and re-acquires the car when it comes out from behind a wall
    under a new id.
  when: {perception: yolo}
- topic: TD3 reward weights and unit
  paper: R = W1 Rs + W2 Rspeed + W3 Rstability (Eqs. 9-12); neither the weights nor the magnitude v of the +-v terms is given.
  ours: >-
    W1 = 100, W2 = 0.1, W3 = 0.2, v = 1 (config reward.*). The thresholds are the paper's (1.5,
    0.9 Max, 0.015, 0.02, 0.1 m/s), taken on magnitudes of the state and of the command in m/s.
  reason: >-
    With W1 = 10 the policy learned to back away from the car: far off, |s1| + |s2| tends to 1
    so backing away costs little Rs, and it can never lose the car. W1 = 100 makes progress
    outweigh that; the +-v terms stay small because they are -v almost everywhere, which forces
    the lost-target penalty below -(W2 + W3) v / (1 - gamma).
  when: {controllers: td3, reward.near_s1: 0.015}
- topic: TD3 reward, Rstability that can be earned
  paper: >-
    Eq. (12) pays +v when |s1| < 0.015 or |s2| < 0.02 with that axis's speed under 0.1, and -v
    otherwise; the weights W and the unit v are not given.
  ours: >-
    Rstability counts each axis: +v/2 when |s1| < 0.05 and |vx| < 0.5 m/s, else -v/2, plus the
    same for |s2| < 0.1 and |vy| < 0.5 m/s (config reward.near_s1, near_s2, still_speed,
    stability_axes: each). The thresholds are the issue's quality bar. W1 = 100, W2 = 0.1,
    W3 = 1, v = 1, and the lost-target penalty -150, below -(W2 + W3) v / (1 - gamma). Rs and
    Rspeed are the paper's.
  reason: >-
    With the paper's thresholds Rstability was earned on 7 to 18 of 8000 training steps, so near
    the car only Rs shaped the policy. Rs telescopes (an oscillation around the target returns
    about what holding still does), and the policies learned a bang-bang law that chattered
    between full-speed commands. With the paper's "either axis", a policy earned +v by settling
    one axis and crept along the other (seed 2: mean |s2| 0.25 over the last 200 steps, |s1|
    0.05). docs/td3.md has the numbers of each variant.
  when: {controllers: td3, reward.near_s1: 0.05}
- topic: TD3 observation, the previous command
  paper: The state is (s1, s2) of Eqs. (7)-(8).
  ours: >-
    The actor and the critics see (s1, s2, vx / Max, vy / Max): the state and the command of the
    step before (config td3.observe_command; zero after a reset, when the drone hovers). No
    sensor is added: the command is the policy's own output.
  reason: >-
    The PX4-style velocity loop takes about a second to follow a setpoint, so (s1, s2) alone
    cannot tell a drone that is still from one about to overshoot. The critic of the policy
    trained on (s1, s2) alone (seed 0 of the run published at commit 3649517) ranked vx = -Max
    best at s1 = 0, 0.1 and 0.3 alike, where s1 > 0 calls for +x. docs/td3.md has the numbers of each variant.
  when: {td3.observe_command: true}
- topic: TD3 observation, two stacked frames
  paper: The state is (s1, s2) of Eqs. (7)-(8), of the current frame.
  ours: >-
    The actor and the critics see the last two observations, oldest first (td3.frame_stack 2,
    SB3's VecFrameStack; zeros before the first after a reset), each with its previous command.
  reason: >-
    A PD acts on the change of the state and a velocity-form PI on s_t - s_t-1; with one frame
    the policy cannot see how fast the box moves, so it cannot tell a car that pulls away from
    one that stands. With YOLO in the rollouts (research/td3_variants.yaml, variant D on
    seeds 0-3 against G on seeds 0-4) the second frame cut the mean Xdif by 26-51 % and the mean
    Ydif by 42-61 % on the four trajectories (docs/td3.md).
  when: {td3.frame_stack: 2}
- topic: TD3 reward, which state gates Rspeed and Rstability
  paper: Eqs. (11)-(12) test s1, s2 and the speeds fb, lr without a time index.
  ours: >-
    Both terms test the state the command was chosen in (s_t-1) and the command itself (not the
    measured velocity); Rs uses s_t-1 and s_t as printed. On our camera |s1| <= 1 always, so
    only the s2 branch of Rspeed (a car closer than about 25 m) can pay.
  reason: Judging the (state, action) pair the critic sees keeps those two terms free of the velocity loop's lag.
  when: {controllers: td3}
- topic: TD3 training when perception reports no target
  paper: Not described.
  ours: >-
    The episode terminates on that step with reward reward.lost_target, which the config check
    keeps below the worst return of going on, so that losing the car never pays: below -(W2 +
    W3) v / (1 - gamma) with the paper's reward form (-150 against -110 with the study's
    weights in config/config.yaml, -50 against -30 with config/paper.yaml's), below -(We + Wc)
    / (1 - gamma) with the dense one (-250 against -200 in docs/td3.md's variants). The
    observation is the last state seen. In rollouts the TD3 controller then hovers
    (td3.lost_target), like the PD.
  reason: Without a box there is no state; ending the episode keeps the replay buffer free of made-up states.
  when: {controllers: td3}
- topic: TD3 training episodes and car placements
  paper: >-
    The car is moved to a new random place in the drone's field of view every 100 steps; the
    range of places and whether the drone is reset are not given.
  ours: >-
    One placement is one gymnasium episode of at most 100 steps (truncated, so TD3 bootstraps
    through its end): the drone restarts hovering at its jittered start and the car is parked
    30-80 m ahead, within 70 % of the half field of view sideways, at any heading
    (config env.*). S_des is measured from 40 m behind that car (rendered, or projected on the
    fast path). With env.moving_fraction above zero, that share of the episodes gives the car a
    random path of env.legs legs from there instead (see "TD3 training with moving cars").
  reason: >-
    s2 then spans -0.75 to +0.78, from a car at 30 m to one that pulls away to 80 m, which
    covers the boxes of the rollouts around the 40 m goal. Rspeed's far branch (s2 > 1.5) needs a car nearer than 25 m,
    so it never pays in training. With placements at 20-70 m, where it can, the critic spread
    over s2 up to 3; with 30-55 m the policies fell 60-75 m behind a car that pulled away, a box
    smaller than any they had trained on (docs/td3.md). Measuring S_des per placement makes s2 = 0
    mean 40 m whatever the heading.
  when: {controllers: td3}
- topic: TD3 updates and constants the paper does not give
  paper: >-
    An agent.Update every 50 steps (Algorithm 1, apparently from step 100 on); the number of
    gradient steps per update, tau, the policy delay and the target policy noise are not given;
    Explore_noise 0.15 with decay 0.998 without units.
  ours: >-
    SB3 TD3 with train_freq 50 and td3.gradient_steps per update (500 in config/paper.yaml, 200
    in the study's 10000 steps), starting after the random
    steps of stage 1 (SB3 learning_starts); tau 0.005, policy delay 2, target noise 0.2 clipped at
    0.5 (TD3 defaults); the exploration noise is in units of the max action, its std decays by
    0.998 per step of stage 2 only, and it is off in stage 3.
  reason: >-
    SB3's learning_starts ties random actions to the start of updates. With 50 gradient steps
    per update (one per step collected) the critic is too rough after 2000 steps and the policy
    flees the car.
  when: {controllers: td3}
- topic: Fig. 10 axis
  paper: Total reward per "episode" over 2000 episodes, stages at 1000 and 1500.
  ours: >-
    The reward per training step (the paper's 2000 "episodes" are Table 2's 2000 steps) with its
    50-step moving average, and below it the total per episode (one car placement), per seed.
  reason: The stage boundaries of Fig. 10 are Table 2's step counts, so the paper's episode is one step.
  when: {controllers: td3}
- topic: TD3 training budget
  paper: 2000 steps (Table 2 MAX_STEPS) in three stages of 1000, 500 and 500.
  ours: >-
    10000 steps on the training fast path: 2000 random, 4000 noisy, 4000 pure policy, with an
    update of 200 gradient steps every 50 steps (four per step collected); config/paper.yaml
    keeps 2000 steps and 500 gradient steps an update.
  reason: >-
    In our PyBullet plant (PX4-style velocity loop lagging the 0.3 s step, pixel-quantised box)
    2000 steps left a policy that fled or lost the car on 8 of 12 rollouts (3 seeds x 4
    trajectories, measured with the oracle perception and the paper's state and reward, at an
    earlier commit). On the fast path a step costs its physics and its updates alone, so five
    seeds of 10000 steps cost less than three of the 8000 rendered steps the study trained with
    before. The Training section gives this run's tracking error at the end of training.
  when: {td3.random_steps: 2000}
- topic: TD3 training boxes, the fast path
  paper: Every training step renders the simulator's frame and runs YOLOv8 + BoT-SORT on it.
  ours: >-
    No frame is rendered in training (env.box: projected): the car's shape (its part corners
    and wheel rims) is projected into the camera, which gives the box of its rendered mask
    within a pixel (tests/test_projected.py, 100 placements), and each box gets one draw of the
    trained detector's box error, fitted on the dataset's validation images where the whole car
    is visible (results/detector/box_noise.json; the Training section states it). The rollouts
    render and run YOLO + BoT-SORT as the paper does; env.box: perception puts the paper's
    setting back.
  reason: >-
    A training step with YOLO in the loop costs a render (about 38 ms) and a detection with
    tracking (about 43 ms) beside its 9 ms of physics, so 8000 steps took 10 to 21 min and every
    variant could be tried on one to three seeds only. The training env has no walls, so the box
    of the visible pixels is the box of the whole car, which projection gives without rendering.
    The detector's misses are not drawn: BoT-SORT carries a track through a missed detection in
    the rollouts, while a training episode ends on a loss.
  when: {controllers: td3, env.box: projected}
- topic: TD3 training with moving cars
  paper: The car stands still while the drone trains; it is moved to a new place every 100 steps.
  ours: >-
    In a share env.moving_fraction of the episodes the car drives a random path of env.legs
    legs from its placement, each env.leg_length long and turned by up to env.max_turn_deg
    from the one before, with the evaluation's speed profile (accelerate, cruise, decelerate,
    a stop of env.pause_range while it turns); the other episodes keep the paper's parked car.
    None of the paths is an evaluation trajectory.
  reason: >-
    Training on parked cars only, the policy never met the lag of following a car that drives
    at 4-5.6 m/s, which is all the evaluation asks; a velocity-form PI controller that removes
    that lag halves PD's Xdif, so there is room to learn it.
  when: {controllers: td3, env.moving_fraction: 0.5}
- topic: TD3 reward, the dense form
  paper: R = W1 Rs + W2 Rspeed + W3 Rstability, Eqs. (9)-(12).
  ours: >-
    R = We Rerror + Wc Rchange (reward.form: dense): Rerror = -(|s1| + min(|s2|, 1)) / 2 on
    every step and Rchange = -|(a_t - a_t-1) / Max|^2 / 8, the change of command, with
    We, Wc = reward.dense_weights; the lost-target penalty stays below -(We + Wc) / (1 - gamma).
  reason: >-
    Rs is a potential difference (Ng et al. 1999): over an episode it sums to |s_0| - |s_T|, so
    a policy that chatters around the target earns what one that holds still does, and at gamma
    0.99 the error itself is priced at only 1 - gamma per step. In the published run the command
    changed by 2.0-5.7 m/s RMS per step against PD's 0.17-0.70. A dense error penalty with a
    cost on the change of command prices both.
  when: {controllers: td3, reward.form: dense}
- topic: TD3 actor, smoothness regularisers (CAPS)
  paper: The actor maximises Q alone.
  ours: >-
    The actor loss adds CAPS' temporal and spatial terms (Mysore et al., ICRA 2021):
    td3.caps_temporal times the mean |pi(s_t) - pi(s_t+1)| over successive states of one
    episode, and td3.caps_spatial times the mean |pi(s) - pi(s + eps)|, eps drawn on (s1, s2)
    with the std that the fitted detector box noise gives a car at 40 m.
  reason: >-
    A policy whose command swings between two values for nearly the same state chatters with
    period two, as the published run's did; CAPS asks for similar commands for similar states.
  when: {controllers: td3, td3.caps_spatial: {not: 0.0}}
- topic: TD3 action, the change of command
  paper: The actor's output in [-1, 1] times Max_action is the velocity command.
  ours: >-
    With td3.action increment the output is the change of the last command, a_t = clip(a_t-1 +
    u Max td3.max_increment, -Max, Max), in training and in the rollouts alike; the actor sees
    its last command (td3.observe_command).
  reason: >-
    This is the velocity form of a PI controller: a policy whose output is zero holds its
    command, so a steady lag behind a driving car can be integrated away, and no step can swing
    the command by more than max_increment Max. A velocity-form PI written by hand, with the
    ground-truth box, halves PD's Xdif at PD's jitter; with absolute commands the trained
    policies chattered with period two and hung back.
  when: {controllers: td3, td3.action: increment}
- topic: TD3 action, a correction to PD's command
  paper: The actor's output is the velocity command (vx, vy) itself.
  ours: >-
    With td3.action residual the output corrects the PD baseline's command for the same state,
    a_t = clip(PD(s_t) + u Max td3.max_residual, -Max, Max), in training and in the rollouts
    alike (residual policy learning, Silver et al. 2018; Johannink et al. 2019): a zero output
    flies the hand PD, the pd section's gains.
  reason: >-
    Every TD3 trained from scratch lost to PD; its critics ranked PD's action below their own
    where flying it gains. Starting from PD's law, the policy has only to learn what PD lacks
    (a lag a driving car opens, which a velocity-form PI closes by hand), and a reader sees
    whether TD3 improves on PD at all. It is no longer the paper's end-to-end policy, so the
    TD3 it beats is a PD with a learnt correction.
  when: {controllers: td3, td3.action: residual}
- topic: A PD with searched gains
  paper: One PD baseline, its gains not given.
  ours: >-
    Beside the hand-tuned PD (pd: kp 20, kd 2 on both axes), a PD whose (kp, kd) per axis
    Optuna's TPE sampler searched (controller pd_tuned, rule tune_pd; budget in pd_search) on
    seeded random multi-leg tuning paths that no evaluated or held-out trajectory is, minimising
    Xdif + Ydif with JvX and JvY at most those of the hand gains there, the boxes projected from
    the car's shape instead of rendered (research/pd_rank_yolo.py checks the ranking with YOLO).
    Where the search keeps the hand gains, pd_tuned is pd: its rollouts copy pd's logs of the
    same trajectories and seeds instead of flying the same PD again.
  reason: >-
    With gains chosen by hand a reader cannot tell whether TD3 beats PD or only these gains; a
    PD searched under the hand gains' jitter is a baseline no less smooth and at least as
    accurate on the tuning paths.
  when: {controllers: pd_tuned}
- topic: A PI beside the PD
  paper: One classical baseline, a PD.
  ours: >-
    Controller pi, a velocity-form PI on the same state, a_t = a_t-1 + ki s_t T + kp (s_t -
    s_t-1) per axis, clipped to Max with the clipped command carried on (no windup), hovering
    when the car is lost as PD does; its gains (config `pi`: kp 20, PD's, and ki 5 on both
    axes) are a starting point, not searched.
  reason: >-
    A PD flies a car's constant speed only while it trails the car by v / kp; integral action
    removes that lag, so a reader sees how much of what TD3 gains over PD a classical
    controller with memory gains as well.
  when: {controllers: pi}
- topic: The paper's TD3 beside the study's
  paper: One TD3, trained end to end as Section 4.2 and Table 2 write it.
  ours: >-
    Controller td3_paper is that TD3, trained and flown with config/paper.yaml's td3, reward and
    env sections over the schema's defaults (td3_paper.recipe): the command itself as the
    action, the reward of Eqs. (9)-(12), Table 2's networks and stages, every training frame
    rendered and seen by YOLOv8 + BoT-SORT, the car parked; the loop, the detector, the tracker
    and the seeds are the study's. Table 2's MAX_STEPS 2000 is read as 2000 steps (Fig. 10's
    2000 "episodes", stages at 1000 and 1500, are one step each); it took 2.8 to 3.2 min per
    seed on the 2-vCPU host, every frame rendered. The other reading, 2000 episodes of up to
    env.relocate_steps (100) steps, 200,000 steps, is measured beside the study on the same five
    seeds (research/variants/workflow/R3, docs/td3.md), on the fast path (projected boxes with the
    detector's fitted error) and with Table 2's 500 x 64 samples an update seen as 63 batches of
    512: its Xdif is 1.25 to 2.17 times the hand PD's and its Ydif 1.05 to 2.70 times, against
    4.5 to 13.5 and 1.85 to 4.67 times for the 2000-step reading; both are better than the hand
    PD on none of the 28 pairs. It cost 10.4 to 14.2 s per 1000 steps (35 to 47 min per seed on
    one loaded core).
  reason: >-
    The study's td3 is PD with a learnt correction; without the paper's own recipe in the same
    tables a reader cannot tell what the paper's method does here. The 2000-step reading is the
    one the study flies because it is the paper's loop as written, every training frame seen by
    YOLOv8 + BoT-SORT, at a cost the study can carry; the 200,000-step reading runs only on the
    fast path and its five trainings alone would take about as long as the whole study.
  when: {controllers: td3_paper}
- topic: PD's accuracy-smoothness front
  paper: One PD baseline, its gains not given.
  ours: >-
    A family of PDs (pd_front: every combination of kp, kd and a first-order low-pass beta on
    the command, the same on both axes) flown with the study's perception on the four
    evaluation trajectories at the first seed; per axis, its lower envelope of error against
    jitter (x: Xdif and JvX; y: Ydif and JvY) is PD's front. Each TD3 is compared with the front
    at its own jitter and at its own error (matched.md), and each claim is also checked against
    it.
  reason: >-
    A stiffer PD tracks closer and jitters more, so a TD3 that does both is better than one PD
    and no better than another; only the whole front tells whether TD3 is beyond what gains and
    a filter give.
- topic: Held-out trajectories
  paper: The four evaluation trajectories only.
  ours: >-
    Two more, rolled out for every controller and seed and reported apart: a closed 10-gon of
    radius 60 m (37 m legs, 36 deg turns) and a seeded random polyline with legs of 26 to 62 m
    and an occluding wall beside its third leg (config heldout). Neither the TD3 training nor the
    PD search sees them.
  reason: >-
    TD3's recipe (and the PD search, where pd_tuned runs) was shaped by choices made while
    looking at the four paper trajectories; paths nobody tuned on show whether what they
    learned generalises.
  when: {heldout: circle}
- topic: Detector inference runtime
  paper: YOLOv8 run by PyTorch (ultralytics) on a desktop GPU; detection to action about 0.05 s.
  ours: >-
    The trained best.pt exported by ultralytics to OpenVINO and run on one CPU thread by our own
    session wrapper (src/vtd3/perception/export.py); detector.runtime torch keeps the .pt path.
  reason: >-
    On the 2-core CPU the PyTorch detector alone cost about 32 ms a frame; OpenVINO ran the same
    network about twice as fast in fp32, with val mAP50 and mAP50-95 equal to the torch model's
    (the export job refuses an export that moves either by more than 0.01; docs/performance.md).
  when: {detector.runtime: openvino}
- topic: Detector precision
  paper: fp32 (PyTorch on a GPU).
  ours: >-
    int8 weights and activations: nncf's post-training quantisation of the OpenVINO model,
    calibrated on the train split at the loop's letterbox, the detection head's box decoding
    and sigmoids left in fp32.
  reason: >-
    It runs a detection in about 60 % of fp32's time on one core, with val mAP50 and mAP50-95
    within the export job's 0.01 of best.pt's (results/detector/export_metrics.json).
  when: {detector.precision: int8}
- topic: Global motion compensation downscale
  paper: >-
    BoT-SORT with camera-motion compensation; the downscale is not given (BoT-SORT's and
    ultralytics' GMC shrink the frame 2 times).
  ours: GMC (sparse optical flow + RANSAC) on the frame shrunk 4 times (tracker.gmc_downscale).
  reason: >-
    At 2, GMC was most of BoT-SORT's time a frame; at 4 it works on a quarter of the pixels and
    cost a third as much, with the square wave's id changes and PD's metrics unchanged (docs/performance.md).
  when: {tracker.gmc_downscale: 4}
