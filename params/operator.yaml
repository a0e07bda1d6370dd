# The operator node (nodes/operator, `hockey operator`): the reset service on a real robot,
# where a person puts the target puck down. It serves /operator/reset_puck (remap the episode
# manager's /simulator/reset_puck to it), prints where to put the puck and answers once Enter
# is pressed. These are the defaults compiled into the node; a --params-file or -p overrides
# single keys.
operator:
  ros__parameters:
    # The simulator parameter file whose start distribution (scene.target_start_mean_xy_m,
    # scene.target_start_std_dev_m) a request's seed is drawn from, as the simulator would;
    # empty: the embedded params/simulator.yaml.
    world_params_file: ""
    # A repeat of the last request this soon after its answer is answered alike, s: longer
    # than the manager's retry period (it asks again every 0.5 s while the puck is placed),
    # shorter than a restart of the manager (whose new request may find the puck moved).
    repeat_window_s: 1.0
