# The state_publisher node (nodes/state_publisher): robot_state_publisher's job on the project's
# own kinematics. /robot_description (the URDF), /tf (every moving joint, per joint state) and
# /tf_static (the fixed joints, the camera, the tracker's base frame). These are the defaults
# compiled into the node; a --params-file or -p overrides single keys.
state_publisher:
  ros__parameters:
    # URDF path; empty: the embedded urdf/lwr4plus_hockey.urdf (the simulator's and the
    # executor's). Published verbatim on /robot_description.
    robot_description_file: ""
    # The link whose collision shapes are the stick (the end of robot_model's chain).
    stick_link: hockey_stick
    # A frame published on /tf_static as the URDF's root itself (identity): the frame the
    # puck tracker publishes in (params/kinect.yaml base_frame_id). Empty: none.
    base_frame_alias: base_link
    camera:
      # The depth camera's optical frame (z forward, x right, y down), as its images name it,
      # and its pose in the URDF's root frame (world). The defaults are robot_model's and the
      # tracker's (params/kinect.yaml): 2.2 m above (1.7, 0) m, looking straight down.
      frame_id: kinect_camera_optical
      position_m: [1.7, 0.0, 2.2]
      orientation_xyzw: [1.0, 0.0, 0.0, 0.0]
