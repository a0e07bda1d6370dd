# The learner node (nodes/learner): time-indexed HiREPS (or the episodic baseline) answering the
# episode manager's DecisionRequest with PrimitiveParameters and learning from EpisodeResult.
# Compiled into the node as its defaults; a --params-file or -p overrides single keys.
# Run: learner --ros-args -p seed:=3 -p checkpoint_dir:=runs/learner
# The same seed and values as `hockey train --in-process` take the same decisions.
learner:
  ros__parameters:
    # time-indexed (one policy per strike, the paper's method), episodic (one policy over
    # the concatenated parameters of all strikes, the paper's baseline) or model-based
    # (time-indexed with a learned transition model: the `model` group below).
    algorithm: time-indexed
    # Seed of the learner's random draws (the run seed of the in-process run).
    seed: 0
    # Strikes per episode K and the state length (the target puck's x, y in m).
    steps: 3
    state_dim: 2
    # The arm's joints in omega's order (urdf/lwr4plus_hockey.urdf); omega is 7 goal positions
    # (rad), then 7 goal velocities (rad/s).
    joint_names: [lwr_joint_1, lwr_joint_2, lwr_joint_3, lwr_joint_4, lwr_joint_5, lwr_joint_6, lwr_joint_7]
    # Duration of one primitive: the demonstration's (params/demonstration.csv), s.
    primitive_duration_s: 1.35
    # Where the search starts, per strike: the demonstration's omega
    # (`cargo run -- evaluate --print-demonstration`) ...
    initial_mean: [0.0, -1.771328, 0.0, 0.901064, 0.0, -0.316069, 0.0,
                   0.0, -0.4089499999999742, 0.0, -1.4241999999999853, 0.0, 2.0472999999999972, 0.0]
    # ... with this exploration: 0.05 rad per goal position, 0.25 rad/s per goal velocity
    # (the defaults of `hockey train --position-std --velocity-std`).
    initial_std: [0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05,
                  0.25, 0.25, 0.25, 0.25, 0.25, 0.25, 0.25]
    # Random offset of each option's initial mean, in units of initial_std.
    option_spread: 0.3
    # HiREPS hyper-parameters (learner::HirepsConfig): the hockey preset, in this one place
    # (`hockey train --in-process` reads it from here too, so both learn alike). One option per
    # step (the demonstration is one strategy; 2 and 4 options learned slower over seeds 0-2),
    # 50 episodes per update, the last 2 iterations reused, quartic value features (the zone
    # reward has sharp edges) and the covariance shrunk 0.3 toward the old one (with both:
    # 1.78 -> 2.22 over seeds 0-4, 1.50 -> 1.77 over seeds 5-9). A --params-file or -p
    # overrides single keys.
    hireps:
      epsilon: 0.5                  # KL bound per step
      kappa: 1.0                    # entropy bound on the option responsibilities (nats)
      kappa_mode: absolute          # or relative_to_current
      options: 1                    # options per step
      episodes_per_iteration: 50    # episodes between policy updates
      reuse_iterations: 2           # iterations whose episodes enter an update
      reuse_weighting: uniform      # or importance: older episodes weighted by their density ratio
      ridge: 1.0e-6
      covariance_floor: 1.0e-6
      covariance_shrinkage: 0.3     # weight of the old covariance in the new one (0 = plain ML)
      feature_degree: 4             # polynomial degree of the value features (the paper: 2)
      state_dependent_options: true
      final_state_distribution: false
      final_distance_bonus: 0.0     # learning bonus per unit of |s_{K+1} - final_distance_origin| (0 = none)
      max_solver_iterations: 500
      kl_tolerance: 0.1
    # The model-based learner's transition model (learner::ModelConfig; read with
    # algorithm: model-based only). Every key is optional.
    model:
      virtual_episodes: 150         # episodes imagined per update
      data_episodes: 150            # the model is fitted to this many most recent real episodes
      hyperparameter_points: 150    # transitions the GP hyperparameters are learnt on
      hyperparameter_iterations: 25
      max_latent_fraction: 0.9      # trust region: drop a virtual episode beyond it
      pool_steps: true              # one model for all strikes (the same physics each time)
      zone_reward:                  # the known final reward: the referee's zones (params/simulator.yaml reward)
        base_xy_m: [0.0, 0.0]
        edges_m: [1.4, 1.8, 2.2, 2.6]
    # Checkpoint directory ("" = none): the learner, its recorded episodes and the current
    # episode's answers, written after every change; a restarted node resumes from it.
    checkpoint_dir: ""
