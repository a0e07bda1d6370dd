# The episode manager asks the learner for the primitive of decision step k in state s_k. The
# learner answers with hockey_msgs/PrimitiveParameters carrying the same episode and step.

# stamp: when the state was observed; frame_id: the frame of the state (the robot base).
std_msgs/Header header
# Episode counter, from 0.
uint64 episode
# Decision step k within the episode: the 0-based strike index.
uint32 step
# The state s_k the decision is taken in (for hockey: the target puck's x and y [m]).
float64[] state
# How many valid episode results the episode manager has published before this request: the
# learner answers only once it has recorded that many, so that every decision is taken by the
# policy that learnt from all earlier episodes, whatever order DDS delivers the two topics in.
uint64 episodes_recorded
