# hockey-hireps on a real arm and a Kinect: no simulator. One file for the three nodes that
# change (the learner's real-robot preset over its embedded params/learner.yaml); the puck
# tracker keeps params/kinect.yaml (measure the camera pose first). The arm is driven by ros2_control's joint_trajectory_controller
# (e.g. a KUKA LWR 4+ or iiwa driver) on /joint_trajectory_controller/joint_trajectory, with
# /joint_states from its joint_state_broadcaster; the Kinect driver publishes
# depth/image_raw (16UC1, mm) and depth/camera_info. Commands (docs/real-robot.md):
#   dmp_executor --ros-args --params-file params/real_robot.yaml
#   puck_tracker --ros-args --params-file params/kinect.yaml \
#       -r depth/image_raw:=/kinect/depth/image_raw -r depth/camera_info:=/kinect/depth/camera_info
#   learner --ros-args --params-file params/real_robot.yaml -p checkpoint_dir:=runs/robot/learner
#   episode_manager --ros-args --params-file params/real_robot.yaml \
#       -r /simulator/reset_puck:=/operator/reset_puck
dmp_executor:
  ros__parameters:
    # On hardware a trajectory outside the limits is refused rather than reshaped.
    limit_mode: reject
    max_acceleration_rad_per_s2: 30.0   # half the simulator's: a gentler first run
    velocity_margin: 0.8
    stop_deceleration_rad_per_s2: 15.0
    rate_hz: 240.0
    robot_description_file: ""          # or the robot's own URDF (chain to hockey_stick)
    demonstration_file: ""              # or a demonstration recorded on this arm
    safety_stop_file: runs/robot/dmp_executor.safety_stop   # a stop holds across restarts
episode_manager:
  ros__parameters:
    episodes: 300                       # ~30 s per episode: 2.5 hours of robot time
    seed: 0
    steps: 3
    state_dim: 2
    omega_dim: 14
    reward:
      base_xy_m: [0.0, 0.0]
      edges_m: [1.4, 1.8, 2.2, 2.6]
    referee:
      source: tracker                   # judged from the tracked pucks: no simulator here
      puck_radius_m: 0.038
      rest_tolerance_m: 0.005           # Kinect noise at 2 m is a few mm
      rest_time_s: 1.0
      area_min_xy_m: [-0.5, -1.6]
      area_max_xy_m: [3.5, 1.6]
    timeouts:
      reset_s: 120.0                    # the operator places the puck
      decision_s: 10.0
      strike_s: 20.0
      state_s: 5.0
    startup_timeout_s: 600.0
    progress_file: runs/robot/episode_manager.json
learner:
  ros__parameters:
    # The real-robot preset: 300 episodes from one fixed start (docs/exploration.md, "The
    # real-robot preset"; chosen on seeds 0-9, checked on 10-19). Over the embedded
    # params/learner.yaml: an update every 10 episodes from the last 5 updates' episodes (50 per
    # update, 30 updates in 300 episodes), cumulative step-size adaptation, a learning bonus of
    # 2 per metre the target puck ends from the reward's base (below; the rewards reported stay
    # the zones), and the exploration given on the blade where it passes the puck (task space)
    # instead of per joint.
    hireps:
      episodes_per_iteration: 10
      reuse_iterations: 5
      step_size_adaptation: true
      final_distance_bonus: 2.0
      final_distance_origin: [0.0, 0.0]   # episode_manager's reward.base_xy_m
    # Printed by `hockey exploration --params` (its defaults: blade position 1, 1, 0.2 cm,
    # orientation 0.01 rad, velocity 0.03, 0.05, 0.02 m/s, angular velocity 0.05 rad/s, the
    # null space 0.05 of the per-joint exploration) from this repository's URDF and
    # demonstration; run it again for another arm's (tests/task_space_exploration.rs checks
    # that these values are what it prints).
    initial_std: [2.6533338170932e-2, 1.6195503113411436e-2, 1.6599763708589944e-2, 5.0574414890708914e-2, 1.2228267103120857e-2, 4.0136100415368116e-2, 2.332994668810483e-2, 1.201474311470239e-1, 8.786645141284104e-2, 9.86756376993276e-2, 1.9380911043237165e-1, 3.24514515692782e-2, 1.557850762544792e-1, 1.396126293115466e-1]
    initial_covariance: [
      7.040180344930372e-4, 0.0e0, -3.762447846541624e-4, 0.0e0, 2.7353052742718365e-4, 0.0e0, 5.720097839186399e-4, 1.0197516044423644e-3, 0.0e0, -2.2306571946492937e-3, 0.0e0, 1.578681551033681e-4, 0.0e0, 2.2118091208654755e-3,
      0.0e0, 2.6229432109651954e-4, 0.0e0, 7.962003810651173e-4, 0.0e0, 5.795727563277413e-4, 0.0e0, 0.0e0, 6.538946905814643e-4, 0.0e0, 1.2574698076847507e-3, 0.0e0, 6.309021776913616e-4, 0.0e0,
      -3.762447846541624e-4, 0.0e0, 2.755521551810198e-4, 0.0e0, -1.5814129122784543e-4, 0.0e0, -3.301761349620806e-4, -6.93958941154845e-4, 0.0e0, 1.3695581949656245e-3, 0.0e0, -1.8544412409582858e-4, 0.0e0, -1.5317488795882467e-3,
      0.0e0, 7.962003810651173e-4, 0.0e0, 2.5577714415375595e-3, 0.0e0, 1.9482519284792993e-3, 0.0e0, 0.0e0, 1.8599821702493073e-3, 0.0e0, 3.766811682430448e-3, 0.0e0, 2.0104352906097304e-3, 0.0e0,
      2.7353052742718365e-4, 0.0e0, -1.5814129122784543e-4, 0.0e0, 1.4953051634526774e-4, 0.0e0, 2.2147707543853295e-4, 9.487375343081922e-4, 0.0e0, -1.0476316392775992e-3, 0.0e0, 1.847762456332091e-4, 0.0e0, 1.4058813114379205e-3,
      0.0e0, 5.795727563277413e-4, 0.0e0, 1.9482519284792993e-3, 0.0e0, 1.610906556552513e-3, 0.0e0, 0.0e0, 1.0157752126563591e-3, 0.0e0, 2.4049341021405773e-3, 0.0e0, 1.5202691836642577e-3, 0.0e0,
      5.720097839186399e-4, 0.0e0, -3.301761349620806e-4, 0.0e0, 2.2147707543853295e-4, 0.0e0, 5.442864124698136e-4, 3.098768245973981e-4, 0.0e0, -1.644563756267186e-3, 0.0e0, 6.944332239390834e-5, 0.0e0, 1.3823763297765791e-3,
      1.0197516044423644e-3, 0.0e0, -6.93958941154845e-4, 0.0e0, 9.487375343081922e-4, 0.0e0, 3.098768245973981e-4, 1.4435405211228849e-2, 0.0e0, -6.947382119443827e-3, 0.0e0, 2.7077853756628193e-3, 0.0e0, 1.4896880969976507e-2,
      0.0e0, 6.538946905814643e-4, 0.0e0, 1.8599821702493073e-3, 0.0e0, 1.0157752126563591e-3, 0.0e0, 0.0e0, 7.720513283885155e-3, 0.0e0, 1.524066280464953e-2, 0.0e0, 8.767698612802004e-3, 0.0e0,
      -2.2306571946492937e-3, 0.0e0, 1.3695581949656245e-3, 0.0e0, -1.0476316392775992e-3, 0.0e0, -1.644563756267186e-3, -6.947382119443827e-3, 0.0e0, 9.736881475368962e-3, 0.0e0, -1.2068922805627766e-3, 0.0e0, -1.1360558938389278e-2,
      0.0e0, 1.2574698076847507e-3, 0.0e0, 3.766811682430448e-3, 0.0e0, 2.4049341021405773e-3, 0.0e0, 0.0e0, 1.524066280464953e-2, 0.0e0, 3.756197128658723e-2, 0.0e0, 2.7051173294149723e-2, 0.0e0,
      1.578681551033681e-4, 0.0e0, -1.8544412409582858e-4, 0.0e0, 1.847762456332091e-4, 0.0e0, 6.944332239390834e-5, 2.7077853756628193e-3, 0.0e0, -1.2068922805627766e-3, 0.0e0, 1.0530967089532087e-3, 0.0e0, 3.389240310122625e-3,
      0.0e0, 6.309021776913616e-4, 0.0e0, 2.0104352906097304e-3, 0.0e0, 1.5202691836642577e-3, 0.0e0, 0.0e0, 8.767698612802004e-3, 0.0e0, 2.7051173294149723e-2, 0.0e0, 2.42689899836139e-2, 0.0e0,
      2.2118091208654755e-3, 0.0e0, -1.5317488795882467e-3, 0.0e0, 1.4058813114379205e-3, 0.0e0, 1.3823763297765791e-3, 1.4896880969976507e-2, 0.0e0, -1.1360558938389278e-2, 0.0e0, 3.389240310122625e-3, 0.0e0, 1.949168626328332e-2]
