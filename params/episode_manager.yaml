# The episode manager (nodes/episode_manager), ROS 2 parameter file: three strikes per episode,
# rewards of the paper (sec. V-C), wall-clock timeouts of every wait. The node runs `episodes`
# valid episodes of run `seed` and exits. With ground truth from the simulator, remap
# /puck_tracker/target_puck:=/simulator/target_puck (and control_puck likewise).
episode_manager:
  ros__parameters:
    episodes: 1500
    seed: 0
    steps: 3                        # strikes per episode
    state_dim: 2                    # target puck x, y [m]
    omega_dim: 14                   # 7 goal positions [rad] + 7 goal velocities [rad/s]
    reward:                         # zones: distances from the robot base [m]
      base_xy_m: [0.0, 0.0]
      edges_m: [1.4, 1.8, 2.2, 2.6]
    referee:                        # who judges each strike
      source: simulator             # simulator: its ~/strike_result; tracker: the tracked pucks
      puck_radius_m: 0.038          # (tracker) gap = centre distance - 2 radii
      rest_tolerance_m: 0.003       # (tracker) a puck rests once it moves less than this ...
      rest_time_s: 0.5              # ... over this long
      area_min_xy_m: [-0.5, -1.6]   # (tracker) play area; a target outside is out of play
      area_max_xy_m: [3.5, 1.6]
    timeouts:                       # wall-clock seconds
      reset_s: 10.0                 # reset service (real robot: the operator placing the puck)
      decision_s: 10.0              # learner's primitive parameters
      strike_s: 30.0                # strike result after the primitive was sent
      state_s: 5.0                  # puck observation after a reset or strike
    startup_timeout_s: 60.0         # waiting for the reset service at start
    target_start: random            # random: the simulator draws each start; fixed: always at
    fixed_target_start_xy_m: [1.2, 0.0]  # ... this point [m] (the paper's real-robot setting)
    progress_file: ""               # JSON kept after every episode; a restart continues from it
    results_file: ""                # JSON lines of every valid episode result, kept as published
