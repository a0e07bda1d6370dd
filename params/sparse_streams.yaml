# The simulator's streams thinned to about one message per strike, for the fastest training
# runs over DDS when nobody watches /clock, /joint_states or the puck paths (a bag of such a run
# holds the pucks at rest after each strike, not their paths). Give it to every node:
#   hockey train --node-params params/sparse_streams.yaml
# The results are the same as with the defaults (params/simulator.yaml): only what is
# published during a strike changes.
simulator:
  ros__parameters:
    clock_period_s: 1.0             # /clock during a strike, simulated seconds (default 0.01)
    joint_state_rate_hz: 1.0        # /joint_states during a strike, per simulated second (default 50)
    strike:
      path_sample_rate_hz: 1.0      # puck path samples per simulated second (default 30)
