# The TD3 variants of docs/td3.md's table (issue 11): each is config/config.yaml with `base` and
# then its own `set` merged on top, one ingredient added per row. Run:
#   nice -n 10 python -m research.td3_variant --variants research/td3_variants.yaml
# `base` is the fast path with the study's observation and reward (parked cars, the paper's
# reward form with Rstability reachable on each axis), 10000 steps with four gradient steps
# per step collected, so the rows do not move when config/config.yaml does.
# The base also pins, at the schema's values, every key a variant's set changes, so that a
# study config that sets one (a parked car, one frame, no CAPS, the paper's reward form) leaves
# each row as measured.
base:
  env: {box: projected, box_noise: detector, moving_fraction: 0.0}
  td3: {random_steps: 2000, noise_steps: 4000, policy_steps: 4000, gradient_steps: 200,
        observe_command: true, frame_stack: 1, caps_temporal: 0.0, caps_spatial: 0.0,
        action: absolute, noise_decay: 0.998, warmup: random, pd_share: 0.0}
  reward: {form: paper, near_s1: 0.05, near_s2: 0.1, still_speed: 0.5, stability_axes: each,
           weights: [100.0, 0.1, 1.0], lost_target: -150.0, dense_weights: [1.0, 1.0]}
variants:
  - name: A_fast_path
    set: {}
  - name: B_moving
    set: {env: {moving_fraction: 0.5}}
  - name: C_moving_dense
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0}}
  - name: D_moving_dense_caps
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0},
          td3: {caps_temporal: 0.5, caps_spatial: 0.5}}
  - name: E_moving_dense_caps_increment
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0},
          td3: {caps_temporal: 0.5, caps_spatial: 0.5, action: increment, max_increment: 0.25}}
  # E's increments cost at most 1/64 of what a full jump costs under Wc = 1, and its actors
  # saturate the increment; Wc = 16 prices a full increment at 1/4 of Rerror's range.
  - name: F_moving_dense_caps_increment_wc16
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0,
                                                dense_weights: [1.0, 16.0]},
          td3: {caps_temporal: 0.5, caps_spatial: 0.5, action: increment, max_increment: 0.25}}
  # D sees s_t and its last command but not s_t-1, so it cannot form the derivative PD and the
  # velocity-form PI act on (Kp (s_t - s_t-1)), nor see how fast a driving car pulls away.
  # The last two observations stacked give it s_t-1 and the command before the last.
  - name: G_moving_dense_caps_stack2
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0},
          td3: {caps_temporal: 0.5, caps_spatial: 0.5, frame_stack: 2}}
  # The stage-2 noise decays by 0.998 a step (the paper's), so it is under 0.02 Max after 1000
  # of the base's 4000 noisy steps; in the paper's 500 it ends at 0.37 of its start. H decays it
  # in the paper's proportion over the base's 4000 steps: 0.37 ** (1 / 4000) = 0.99975.
  - name: H_moving_dense_caps_stack2_noise
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0},
          td3: {caps_temporal: 0.5, caps_spatial: 0.5, frame_stack: 2, noise_decay: 0.99975}}
  # G's policies return less than PD in G's own training env (training_env_return.py): the
  # budget, 50000 steps in the base's proportions with one gradient step per step collected
  # (TD3's own ratio; the base's 10000 steps make four).
  - name: G50k_moving_dense_caps_stack2_50k
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0},
          td3: {caps_temporal: 0.5, caps_spatial: 0.5, frame_stack: 2, random_steps: 10000,
                noise_steps: 20000, policy_steps: 20000, gradient_steps: 50}}
  # A, the study's recipe, with G50k's budget: whether five times the steps, at TD3's own one
  # gradient step per step collected, bring the closest-tracking recipe nearer PD.
  - name: A50k_fast_path_50k
    set: {td3: {random_steps: 10000, noise_steps: 20000, policy_steps: 20000, gradient_steps: 50}}
  # G's policies change their command less than PD does (Rchange -0.003 to -0.03 a step against
  # PD's -0.054 in the training env) and lag: CAPS prices exactly that change. I is G without
  # CAPS (C with the stacked frames).
  - name: I_moving_dense_stack2
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0},
          td3: {frame_stack: 2}}
  # G's critics rank PD's action 0.3 to 0.9 below their policy's where flying it once gains a
  # little (training_env_return.py --branches): their stage 1 was random actions, then their
  # own. J lets the PD baseline fly stage 1, with the stage-2 noise's start added.
  - name: J_moving_dense_caps_stack2_pdwarmup
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0},
          td3: {caps_temporal: 0.5, caps_spatial: 0.5, frame_stack: 2, warmup: pd}}
  # J's critics still rank PD's action below their own on the lagging states their policies
  # reach: its demonstrations were PD's own flights. K keeps G's stage 1 and lets PD's command
  # fly on a quarter of the later steps, drawn per step, so PD's action is tried, and learnt,
  # on the policy's own states.
  - name: K_moving_dense_caps_stack2_pdshare
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0},
          td3: {caps_temporal: 0.5, caps_spatial: 0.5, frame_stack: 2, pd_share: 0.25}}
  # Every policy above learnt from scratch and lost to PD, its critic ranking PD's action below
  # its own (training_env_return.py). L starts from PD's law: the actor's output corrects PD's
  # command for the same state by at most half of Max (residual policy learning), so a zero
  # output flies PD and TD3 has only to learn what PD lacks. L is A with it.
  - name: L_fast_path_residual
    set: {td3: {action: residual, max_residual: 0.5}}
  # PD's lag is a driving car's (Xdif 1.4-2.8 m behind a car at 4-5.6 m/s); parked placements
  # never show it. M is C (moving cars, the dense reward) with the residual.
  - name: M_moving_dense_residual
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0},
          td3: {action: residual, max_residual: 0.5}}
  # M tracks closer than PD in x but its command changes by 0.83-1.25 m/s a step there against
  # PD's 0.25-0.70: JvX 1.8-4.0 times PD's. Under Wc = 1 a change of 1 m/s costs 0.0035, a
  # tenth of a typical Rerror; N prices it eight times as high (lost_target below the new
  # bound -(We + Wc) / (1 - gamma) = -900), O smooths the correction itself with CAPS.
  - name: N_moving_dense_residual_wc8
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -1000.0,
                                                dense_weights: [1.0, 8.0]},
          td3: {action: residual, max_residual: 0.5}}
  - name: O_moving_dense_residual_caps
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0},
          td3: {action: residual, max_residual: 0.5, caps_temporal: 0.5, caps_spatial: 0.5}}
  # O's CAPS at 0.5 smooths the correction to PD's jitter and takes most of M's lead in x
  # with it; P is O with a fifth of the weight.
  - name: P_moving_dense_residual_caps01
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0},
          td3: {action: residual, max_residual: 0.5, caps_temporal: 0.1, caps_spatial: 0.1}}
  # P misses only JvX (1.4-2.3 times PD's): its correction answers the box noise that PD's law
  # answers at kp 20 alone. CAPS' spatial term prices exactly that (|pi(s) - pi(s + noise)|,
  # the fitted box noise), its temporal term also the correction's lead on a moving car; Q is
  # P with the spatial weight ten times as high and the temporal one kept.
  - name: Q_moving_dense_residual_caps01_spatial1
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0},
          td3: {action: residual, max_residual: 0.5, caps_temporal: 0.1, caps_spatial: 1.0}}
  # Q: 13 of 16, JvX 1.2-1.9 times PD's (P: 1.4-2.3) with Xdif 16-30 % under PD's; seeds 0 and
  # 1 meet JvX on three trajectories, seeds 2-4 on none. R is P with the spatial weight 30 times
  # as high, the dose after Q's.
  - name: R_moving_dense_residual_caps01_spatial3
    set: {env: {moving_fraction: 0.5}, reward: {form: dense, lost_target: -250.0},
          td3: {action: residual, max_residual: 0.5, caps_temporal: 0.1, caps_spatial: 3.0}}
  # R: 13 of 16 as Q, the same three JvX misses (1.5-2.0 times PD's); JvX is no lower than Q's
  # beyond the seeds' spread, so the spatial term has done what it can between 1 and 3.
