# The outcome of one strike (decision step k), published by the episode manager once both pucks
# have come to rest or the strike has timed out.

# stamp: when the strike ended; frame_id: the frame of the positions below (the robot base).
std_msgs/Header header
# Episode counter, from 0.
uint64 episode
# Decision step k: the 0-based strike index within the episode.
uint32 step
# Minimum distance between the control puck and the target puck during the strike [m], >= 0.
float64 min_distance
# Reward of the strike (the punishment by min_distance, as the episode manager computes it).
float64 reward
# Position of the target puck at rest after the strike [m], in header.frame_id.
geometry_msgs/Point target_final
# Position of the control puck at rest after the strike [m], in header.frame_id.
geometry_msgs/Point control_final
# False once the target puck has left the play area (target_final is where it crossed the
# border): it is out of play for the rest of the episode and scores no zone reward.
bool target_in_play
# True if the strike ran as planned; false if it failed (then the values above may be partial).
bool valid
# Why the strike failed: empty if and only if valid is true.
string failure_reason
