# The game_markers node (nodes/game_markers): the zones, both pucks, the target puck's path in
# the current episode and the score as a visualization_msgs/MarkerArray on
# /game_markers/markers, and the pucks as tf frames. These are the defaults compiled into the
# node; a --params-file or -p overrides single keys.
game_markers:
  ros__parameters:
    # Frame of the zones (the URDF's root, where the simulator's pucks are).
    frame_id: world
    # The simulator parameter file the zones and the puck size come from; empty: the embedded
    # params/simulator.yaml (what the simulator node runs on by default).
    world_params_file: ""
    # While the pucks move, at most one MarkerArray per this much message time, s; every
    # strike result, episode result and new episode publishes one at once. The path keeps
    # every sample.
    publish_period_s: 0.1
    # Whose target puck the path follows: simulator (its truth) or tracker (the estimate).
    path_source: simulator
