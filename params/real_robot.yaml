# hockey-hireps on a real arm and a Kinect: no simulator. One file for the three nodes that
# change; the learner keeps params/learner.yaml, the puck tracker params/kinect.yaml (measure
# the camera pose first). The arm is driven by ros2_control's joint_trajectory_controller
# (e.g. a KUKA LWR 4+ or iiwa driver) on /joint_trajectory_controller/joint_trajectory, with
# /joint_states from its joint_state_broadcaster; the Kinect driver publishes
# depth/image_raw (16UC1, mm) and depth/camera_info. Commands (README, "Real arm and Kinect"):
#   dmp_executor --ros-args --params-file params/real_robot.yaml
#   puck_tracker --ros-args --params-file params/kinect.yaml \
#       -r depth/image_raw:=/kinect/depth/image_raw -r depth/camera_info:=/kinect/depth/camera_info
#   learner --ros-args --params-file params/learner.yaml -p checkpoint_dir:=runs/robot/learner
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
