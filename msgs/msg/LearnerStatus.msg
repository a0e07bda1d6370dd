# Health of the learner after a policy update (time-indexed HiREPS, Daniel et al., ICRA 2013).
# Per-step arrays hold one value per decision step k (0-based), then, where stated, one for the
# final state distribution.

# stamp: when the update finished; frame_id is not used (empty).
std_msgs/Header header
# Policy updates attempted so far, including this one.
uint64 iteration
# Episodes the learner has received so far.
uint64 episodes_seen
# Number of episodes (samples) used in this update.
uint32 samples
# Mean total reward of the episodes used in this update.
float64 mean_reward
# True if the new policy was taken; false if the old one was kept (see message).
bool applied
# Realised KL(p || q) [nats] per step k, then of the final state distribution (K + 1 values).
float64[] kl
# Expected option responsibility entropy [nats] per step k (K values), the quantity bounded by kappa.
float64[] entropy
# Largest feature-matching residual of the state-transition constraints, in standardised feature units.
float64 feature_mismatch
# Effective sample size 1 / sum(w_i^2) per step k, then of the final state distribution (K + 1 values).
float64[] effective_sample_size
# Value of the dual function g at the solution (on scaled rewards).
float64 dual_value
# Dual function evaluations the solver used.
uint32 solver_evaluations
# True if the solver reported convergence.
bool solver_ok
# Human-readable note: why the update was not applied, or empty.
string message
# The entropy bound kappa in force per step k [nats] (K values).
float64[] kappa
# Exploration left per step k: the geometric mean over parameters of each option's standard
# deviation relative to the initial one, averaged over options by the gating prior (1 at the
# start; near 0 once the search has converged) (K values).
float64[] exploration
# Lagrange multiplier eta of each KL bound, per step k, then of the final state distribution
# (on scaled rewards).
float64[] eta
# Lagrange multiplier xi of each entropy bound, per step k (K values).
float64[] xi
