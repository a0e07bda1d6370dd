# The dmp_executor node (nodes/dmp_executor): plans the demonstration's DMP for each
# PrimitiveParameters message from the latest /joint_states, keeps the joint limits and sends
# the trajectory to /joint_trajectory_controller/joint_trajectory. These are the defaults
# compiled into the node (the constants of dmp_executor::planner); a --params-file or -p
# overrides single keys.
dmp_executor:
  ros__parameters:
    # clamp: slow the trajectory down and clamp positions into the limits, or where that still
    # breaks one, follow it joint by joint within them; reject: refuse a trajectory that breaks
    # one (status REJECTED, nothing sent).
    limit_mode: clamp
    # Acceleration bound of every joint, rad/s^2.
    max_acceleration_rad_per_s2: 60.0
    # Fraction of the URDF velocity limits a trajectory may use.
    velocity_margin: 0.97
    # Deceleration of the follow-through that brings a strike to rest, rad/s^2.
    stop_deceleration_rad_per_s2: 20.0
    # Sampling rate of the sent trajectory, Hz.
    rate_hz: 240.0
    # URDF with the joint limits (chain to the link hockey_stick); empty: the embedded
    # urdf/lwr4plus_hockey.urdf.
    robot_description_file: ""
    # Demonstration CSV (time_s and one column per joint); empty: the embedded
    # params/demonstration.csv.
    demonstration_file: ""
    # The safety stop's latch (engaged stays engaged across restarts until {data: false});
    # empty: $ROS_HOME/hockey_hireps/<node name>.safety_stop ($ROS_HOME defaults to ~/.ros).
    safety_stop_file: ""
