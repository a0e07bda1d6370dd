//! The learner node's logic against the in-process episode loop, on a toy task that sometimes
//! fails mid-episode: a node fed the protocol's messages (each twice) takes exactly the
//! decisions of `train` with the same seed, for time-indexed HiREPS and for the episodic
//! baseline; and the learner's `Episodic` adapter is bit for bit the `Concatenated` task.

use episode_loop::{EpisodeError, Policy, Task, TaskError, Transition, train};
use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::msg::{DecisionRequest, EpisodeResult};
use learner::node::{Algorithm, Answer, Config, LearnerNode, NodeError};
use learner::{
    Decision, EpisodeSample, Episodic, HealthReport, Hireps, HirepsConfig, Learner, ModelConfig,
    ProblemShape,
};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

const SHAPE: ProblemShape = ProblemShape {
    steps: 3,
    state_dim: 2,
    omega_dim: 4,
};
const EPISODES: u64 = 32;

/// A toy sequential task: the state moves by 0.2 omega[..2] each step; one episode in eight
/// fails at step 1 (decided at the reset, from the episode's random stream).
struct Toy {
    state: Vec<f64>,
    fail_at: Option<usize>,
}

impl Task for Toy {
    fn shape(&self) -> ProblemShape {
        SHAPE
    }

    fn reset(&mut self, rng: &mut ChaCha8Rng) -> Result<Vec<f64>, TaskError> {
        self.state = vec![rng.random::<f64>() - 0.5, 0.2 * (rng.random::<f64>() - 0.5)];
        self.fail_at = (rng.random::<f64>() < 0.125).then_some(1);
        Ok(self.state.clone())
    }

    fn step(&mut self, k: usize, omega: &[f64]) -> Result<Transition, TaskError> {
        if self.fail_at == Some(k) {
            return Err(TaskError::world("the toy arm stalled"));
        }
        self.state = vec![
            self.state[0] + 0.2 * omega[0],
            self.state[1] + 0.2 * omega[1],
        ];
        Ok(Transition {
            reward: -(omega[2] - 0.3 * k as f64).powi(2) - 0.1 * omega[3].powi(2),
            next_state: self.state.clone(),
        })
    }

    fn final_reward(&self, s: &[f64]) -> f64 {
        -(s[0] - 1.0).powi(2) - s[1].powi(2)
    }
}

fn toy() -> Toy {
    Toy {
        state: vec![],
        fail_at: None,
    }
}

fn node_config(algorithm: Algorithm) -> Config {
    Config {
        algorithm,
        seed: 5,
        steps: SHAPE.steps,
        state_dim: SHAPE.state_dim,
        joint_names: vec!["j1".into(), "j2".into()],
        primitive_duration_s: 1.0,
        initial_mean: vec![0.1, -0.2, 0.0, 0.3],
        initial_std: vec![0.5, 0.5, 1.0, 0.2],
        option_spread: 0.3,
        initial_covariance: vec![],
        hireps: HirepsConfig {
            options: 2,
            episodes_per_iteration: 6,
            reuse_iterations: 2,
            ..learner::node::hockey_preset().expect("params/learner.yaml has the preset")
        },
        model: ModelConfig {
            virtual_episodes: 50,
            data_episodes: 20,
            hyperparameter_points: 20,
            ..ModelConfig::default()
        },
        checkpoint_dir: String::new(),
    }
}

/// The learner node behind the episode loop's [`Policy`], as the episode manager drives it over
/// DDS: requests carry the episode index and the valid results so far, every message is
/// delivered twice, and a failed episode is published with `valid: false`.
struct OverTopics {
    node: LearnerNode,
    episode: u64,
    recorded: u64,
    /// Whether the current episode has had a request (so a new step 0 means it failed).
    started: bool,
}

impl OverTopics {
    fn new(algorithm: Algorithm) -> Self {
        Self {
            node: LearnerNode::new(node_config(algorithm)).unwrap(),
            episode: 0,
            recorded: 0,
            started: false,
        }
    }
}

impl Policy for OverTopics {
    fn decide(&mut self, k: usize, state: &[f64]) -> Result<Decision, EpisodeError> {
        if k == 0 && std::mem::replace(&mut self.started, true) {
            let failed = EpisodeResult {
                episode: self.episode,
                valid: false,
                failure_reason: "step 1 failed".into(),
                ..EpisodeResult::default()
            };
            let e = self.node.on_episode_result(&failed, Time::default());
            assert!(matches!(e, Err(NodeError::FailedEpisode { .. })), "{e:?}");
            self.episode += 1;
        }
        let request = DecisionRequest {
            episode: self.episode,
            step: k as u32,
            state: state.to_vec(),
            episodes_recorded: self.recorded,
            ..DecisionRequest::default()
        };
        let Ok(Answer::Decided(answer)) = self.node.on_decision_request(&request, Time::default())
        else {
            panic!("episode {} step {k}: no new decision", self.episode);
        };
        let again = self.node.on_decision_request(&request, Time::default());
        assert_eq!(again.unwrap(), Answer::Repeated(answer.clone()));
        Ok(Decision {
            option: answer.option as usize,
            omega: answer.omega,
        })
    }

    fn record(&mut self, episode: EpisodeSample) -> Result<Option<HealthReport>, EpisodeError> {
        let result = EpisodeResult {
            episode: self.episode,
            strike_rewards: episode.step_rewards.clone(),
            zone_reward: episode.final_reward,
            reward: episode.total_reward(),
            state_dim: SHAPE.state_dim as u32,
            states: episode.states.concat(),
            omega_dim: SHAPE.omega_dim as u32,
            omegas: episode.omegas.concat(),
            options: episode.options.iter().map(|o| *o as u32).collect(),
            valid: true,
            ..EpisodeResult::default()
        };
        let update = self
            .node
            .on_episode_result(&result, Time::default())
            .unwrap();
        let again = self.node.on_episode_result(&result, Time::default());
        assert!(
            matches!(again, Err(NodeError::Duplicate { .. })),
            "{again:?}"
        );
        self.recorded += 1;
        self.episode += 1;
        self.started = false;
        Ok(update.map(|u| u.health))
    }
}

/// The in-process episodic baseline as the launcher builds it: a one-step learner on the
/// concatenated task, its initial policy the per-strike one repeated K times.
fn concatenated_run(config: &Config) -> (Vec<Vec<f64>>, Vec<String>) {
    let initial = config.initial_policy();
    let repeated = initial.repeated(SHAPE.steps).unwrap();
    let mut task = Concatenated::new(toy());
    let mut learner =
        Hireps::new(config.hireps.clone(), task.shape(), &repeated, config.seed).unwrap();
    let log = train(&mut task, &mut learner, config.seed, EPISODES, |_, _| {}).unwrap();
    assert!(!log.invalid.is_empty(), "the toy task failed some episodes");
    omegas_and_updates(&log.records)
}

/// Every episode's omegas concatenated, and every update's report (`Debug`, so NaN == NaN and
/// floats compare bit for bit).
fn omegas_and_updates(records: &[episode_loop::EpisodeRecord]) -> (Vec<Vec<f64>>, Vec<String>) {
    let omegas = records.iter().map(|r| r.sample.omegas.concat()).collect();
    let updates: Vec<String> = records
        .iter()
        .filter_map(|r| r.update.as_ref().map(|u| format!("{u:?}")))
        .collect();
    assert_eq!(updates.len() as u64, EPISODES / 6, "updates happened");
    (omegas, updates)
}

#[test]
fn episodic_adapter_is_the_concatenated_task_bit_for_bit() {
    let config = node_config(Algorithm::Episodic);
    let expected = concatenated_run(&config);
    let mut policy = Episodic::new(
        config.hireps.clone(),
        SHAPE,
        &config.initial_policy(),
        config.seed,
    )
    .unwrap();
    let log = train(&mut toy(), &mut policy, config.seed, EPISODES, |_, _| {}).unwrap();
    assert_eq!(omegas_and_updates(&log.records), expected);
}

#[test]
fn the_node_takes_the_decisions_of_the_in_process_run() {
    let config = node_config(Algorithm::TimeIndexed);
    let mut learner = Hireps::new(
        config.hireps.clone(),
        SHAPE,
        &config.initial_policy(),
        config.seed,
    )
    .unwrap();
    let in_process = train(&mut toy(), &mut learner, config.seed, EPISODES, |_, _| {}).unwrap();
    let mut node = OverTopics::new(Algorithm::TimeIndexed);
    let over_topics = train(&mut toy(), &mut node, config.seed, EPISODES, |_, _| {}).unwrap();
    assert_eq!(
        omegas_and_updates(&over_topics.records),
        omegas_and_updates(&in_process.records)
    );
    assert_eq!(over_topics.invalid, in_process.invalid);
    assert_eq!(node.node.episodes_recorded(), EPISODES);
}

#[test]
fn the_model_based_node_takes_the_decisions_of_the_in_process_run() {
    let config = node_config(Algorithm::ModelBased);
    let mut learner = Learner::new(
        Algorithm::ModelBased,
        &config.hireps,
        &config.model,
        SHAPE,
        &config.initial_policy(),
        config.seed,
    )
    .unwrap();
    let in_process = train(&mut toy(), &mut learner, config.seed, EPISODES, |_, _| {}).unwrap();
    let mut node = OverTopics::new(Algorithm::ModelBased);
    let over_topics = train(&mut toy(), &mut node, config.seed, EPISODES, |_, _| {}).unwrap();
    let (omegas, updates) = omegas_and_updates(&in_process.records);
    assert_eq!(
        omegas_and_updates(&over_topics.records),
        (omegas, updates.clone())
    );
    // The node's updates are model-based ones (their reports equal the in-process ones).
    assert!(
        updates
            .iter()
            .all(|u| u.contains("model: Some(ModelHealth")),
        "{updates:?}"
    );
}

#[test]
fn the_episodic_node_takes_the_decisions_of_the_concatenated_run() {
    let config = node_config(Algorithm::Episodic);
    let expected = concatenated_run(&config);
    let mut node = OverTopics::new(Algorithm::Episodic);
    let log = train(&mut toy(), &mut node, config.seed, EPISODES, |_, _| {}).unwrap();
    assert_eq!(omegas_and_updates(&log.records), expected);
}

/// The reference formulation of the episodic baseline: a K-step task seen as one decision: omega is the
/// concatenation of the K primitives' parameters, the state is s_1, the step reward is the sum of
/// the K step rewards, and the final state and reward are those of the inner task.
struct Concatenated<T> {
    inner: T,
}

impl<T: Task> Concatenated<T> {
    /// Wraps `inner`.
    fn new(inner: T) -> Self {
        Self { inner }
    }
}

impl<T: Task> Task for Concatenated<T> {
    fn shape(&self) -> ProblemShape {
        let inner = self.inner.shape();
        ProblemShape {
            steps: 1,
            state_dim: inner.state_dim,
            omega_dim: inner.steps * inner.omega_dim,
        }
    }

    fn reset(&mut self, rng: &mut ChaCha8Rng) -> Result<Vec<f64>, TaskError> {
        self.inner.reset(rng)
    }

    fn step(&mut self, k: usize, omega: &[f64]) -> Result<Transition, TaskError> {
        if k != 0 {
            return Err(TaskError::world(format!(
                "the concatenated task has one step, got step {k}"
            )));
        }
        let inner = self.inner.shape();
        if omega.len() != inner.steps * inner.omega_dim {
            return Err(TaskError::world(format!(
                "omega has {} values, expected {}",
                omega.len(),
                inner.steps * inner.omega_dim
            )));
        }
        let mut reward = 0.0;
        let mut next_state = Vec::new();
        for (j, part) in omega.chunks_exact(inner.omega_dim).enumerate() {
            let t = self.inner.step(j, part)?;
            reward += t.reward;
            next_state = t.next_state;
        }
        Ok(Transition { reward, next_state })
    }

    fn final_reward(&self, final_state: &[f64]) -> f64 {
        self.inner.final_reward(final_state)
    }
}
