//! The learner node's logic without DDS: waiting for results, duplicates of either topic,
//! stale and malformed messages, and resuming from its checkpoint after a kill.

use std::path::PathBuf;

use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::msg::{DecisionRequest, EpisodeResult, PrimitiveParameters};
use learner::node::{Algorithm, Answer, Config, DECISION_JOURNAL_FILE, LearnerNode, NodeError};
use learner::{CheckpointError, HirepsConfig, ModelConfig};

const STEPS: usize = 2;
const STATE_DIM: usize = 2;
const OMEGA_DIM: usize = 4;

fn config(algorithm: Algorithm, checkpoint_dir: &str) -> Config {
    Config {
        algorithm,
        seed: 11,
        steps: STEPS,
        state_dim: STATE_DIM,
        joint_names: vec!["a".into(), "b".into()],
        primitive_duration_s: 1.5,
        initial_mean: vec![0.0; OMEGA_DIM],
        initial_std: vec![1.0; OMEGA_DIM],
        option_spread: 1.0,
        initial_covariance: vec![],
        hireps: HirepsConfig {
            options: 2,
            episodes_per_iteration: 5,
            reuse_iterations: 2,
            ..learner::node::hockey_preset().expect("params/learner.yaml has the preset")
        },
        model: ModelConfig::default(),
        checkpoint_dir: checkpoint_dir.into(),
    }
}

fn node(algorithm: Algorithm) -> LearnerNode {
    LearnerNode::new(config(algorithm, "")).unwrap()
}

fn stamp(n: i64) -> Time {
    Time::from_nanos(n).unwrap()
}

fn request(episode: u64, step: u32, state: &[f64], episodes_recorded: u64) -> DecisionRequest {
    DecisionRequest {
        episode,
        step,
        state: state.to_vec(),
        episodes_recorded,
        ..DecisionRequest::default()
    }
}

/// The episode manager's side of a toy task: start state from the episode index, next state
/// s + 0.1 omega[..2], strike reward -(omega - 1)^2, zone reward -|s_final|.
struct Episode {
    index: u64,
    states: Vec<Vec<f64>>,
    answers: Vec<PrimitiveParameters>,
}

impl Episode {
    fn new(index: u64) -> Self {
        let x = (index as f64 * 0.37).sin();
        Self {
            index,
            states: vec![vec![x, 0.5 * x]],
            answers: Vec::new(),
        }
    }

    fn request(&self, episodes_recorded: u64) -> DecisionRequest {
        let step = self.answers.len();
        request(
            self.index,
            step as u32,
            &self.states[step],
            episodes_recorded,
        )
    }

    fn take(&mut self, answer: PrimitiveParameters) {
        let s = self.states.last().unwrap();
        let next = vec![s[0] + 0.1 * answer.omega[0], s[1] + 0.1 * answer.omega[1]];
        self.states.push(next);
        self.answers.push(answer);
    }

    fn result(&self) -> EpisodeResult {
        let last = self.states.last().unwrap();
        EpisodeResult {
            episode: self.index,
            strike_rewards: self
                .answers
                .iter()
                .map(|a| -a.omega.iter().map(|w| (w - 1.0).powi(2)).sum::<f64>())
                .collect(),
            zone_reward: -last[0].hypot(last[1]),
            state_dim: STATE_DIM as u32,
            states: self.states.concat(),
            omega_dim: OMEGA_DIM as u32,
            omegas: self.answers.iter().flat_map(|a| a.omega.clone()).collect(),
            options: self.answers.iter().map(|a| a.option).collect(),
            valid: true,
            ..EpisodeResult::default()
        }
    }
}

fn decided(answer: Result<Answer, NodeError>) -> PrimitiveParameters {
    match answer {
        Ok(Answer::Decided(p)) => p,
        other => panic!("expected a new decision, got {other:?}"),
    }
}

/// Plays `episodes` in protocol order and returns every answer.
fn play(node: &mut LearnerNode, episodes: std::ops::Range<u64>) -> Vec<PrimitiveParameters> {
    let mut all = Vec::new();
    for index in episodes {
        let mut episode = Episode::new(index);
        for _ in 0..STEPS {
            let recorded = node.episodes_recorded();
            let answer = decided(node.on_decision_request(&episode.request(recorded), stamp(1)));
            episode.take(answer);
        }
        node.on_episode_result(&episode.result(), stamp(2)).unwrap();
        all.extend(episode.answers);
    }
    all
}

#[test]
fn a_request_waits_until_its_results_are_recorded() {
    let mut reference = node(Algorithm::TimeIndexed);
    let expected = play(&mut reference, 0..2);

    let mut node = node(Algorithm::TimeIndexed);
    let mut first = Episode::new(0);
    for _ in 0..STEPS {
        let answer = decided(node.on_decision_request(&first.request(0), stamp(1)));
        first.take(answer);
    }
    // The request of episode 1 overtakes the result of episode 0.
    let mut second = Episode::new(1);
    let early = second.request(1);
    assert_eq!(
        node.on_decision_request(&early, stamp(1)).unwrap(),
        Answer::Waiting {
            recorded: 0,
            needed: 1
        }
    );
    assert_eq!(node.take_ready_request(), None);
    node.on_episode_result(&first.result(), stamp(2)).unwrap();
    let ready = node.take_ready_request().expect("released by the result");
    assert_eq!(ready, early);
    second.take(decided(node.on_decision_request(&ready, stamp(1))));
    assert_eq!(node.take_ready_request(), None, "released once");
    second.take(decided(
        node.on_decision_request(&second.request(1), stamp(1)),
    ));
    let got: Vec<_> = first.answers.into_iter().chain(second.answers).collect();
    assert_eq!(got, expected);
}

#[test]
fn duplicates_are_answered_again_or_ignored_and_never_drawn_twice() {
    let mut reference = node(Algorithm::TimeIndexed);
    let expected = play(&mut reference, 0..12);
    assert_eq!(reference.iteration(), 2, "two updates in 12 episodes");

    let mut node = node(Algorithm::TimeIndexed);
    let mut got = Vec::new();
    for index in 0..12 {
        let mut episode = Episode::new(index);
        for _ in 0..STEPS {
            let request = episode.request(node.episodes_recorded());
            let answer = decided(node.on_decision_request(&request, stamp(1)));
            let again = node.on_decision_request(&request, stamp(99)).unwrap();
            assert_eq!(
                again,
                Answer::Repeated(answer.clone()),
                "same answer, same stamp"
            );
            episode.take(answer);
        }
        let result = episode.result();
        let update = node.on_episode_result(&result, stamp(2)).unwrap();
        assert_eq!(update.is_some(), (index + 1) % 5 == 0);
        if let Some(update) = update {
            assert_eq!(update.status.iteration, (index + 1) / 5);
            assert_eq!(update.status.episodes_seen, index + 1);
            assert_eq!(update.status.header.stamp, stamp(2));
            assert_eq!(update.status.samples as usize, update.health.samples);
            assert_eq!(update.status.mean_reward, update.health.mean_reward);
        }
        let e = node.on_episode_result(&result, stamp(2)).unwrap_err();
        assert!(
            matches!(e, NodeError::Duplicate { episode } if episode == index),
            "{e}"
        );
        assert_eq!(node.episodes_recorded(), index + 1);
        // A late repeat of the episode's last request still gets its answer.
        let last = request(index, STEPS as u32 - 1, &episode.states[STEPS - 1], index);
        assert!(matches!(
            node.on_decision_request(&last, stamp(1)),
            Ok(Answer::Repeated(_))
        ));
        got.extend(episode.answers);
    }
    assert_eq!(got, expected);
}

#[test]
fn stale_failed_and_malformed_messages_are_refused() {
    let mut node = node(Algorithm::TimeIndexed);
    play(&mut node, 0..3);
    let stale = node.on_decision_request(&request(1, 0, &[0.0, 0.0], 1), stamp(1));
    assert!(
        matches!(
            stale,
            Err(NodeError::Stale {
                episode: 1,
                current: 2,
                ..
            })
        ),
        "{stale:?}"
    );

    let mut failed = Episode::new(3);
    failed.take(decided(
        node.on_decision_request(&failed.request(3), stamp(1)),
    ));
    let mut result = failed.result();
    result.valid = false;
    result.failure_reason = "strike 1 timed out".into();
    let e = node.on_episode_result(&result, stamp(2)).unwrap_err();
    assert!(
        matches!(e, NodeError::FailedEpisode { episode: 3, .. }),
        "{e}"
    );
    assert!(!e.is_fatal());

    for bad in [
        request(4, 0, &[0.0], 3),
        request(4, 0, &[0.0, f64::NAN], 3),
        request(4, STEPS as u32, &[0.0, 0.0], 3),
    ] {
        let e = node.on_decision_request(&bad, stamp(1)).unwrap_err();
        assert!(
            matches!(e, NodeError::Shape { .. } | NodeError::Malformed { .. }),
            "{e}"
        );
    }
    let mut wrong = Episode::new(4);
    for _ in 0..STEPS {
        let answer = decided(node.on_decision_request(&wrong.request(3), stamp(1)));
        wrong.take(answer);
    }
    let mut result = wrong.result();
    result.omega_dim = 2;
    result.omegas = result
        .omegas
        .chunks(OMEGA_DIM)
        .flat_map(|w| w[..2].to_vec())
        .collect();
    let e = node.on_episode_result(&result, stamp(2)).unwrap_err();
    assert!(
        e.to_string().contains("omega_dim is 2, the learner has 4"),
        "{e}"
    );
    let mut result = wrong.result();
    result.states.pop();
    let e = node.on_episode_result(&result, stamp(2)).unwrap_err();
    assert!(matches!(e, NodeError::Malformed { .. }), "{e}");
    let mut result = wrong.result();
    result.options = vec![7; STEPS];
    let e = node.on_episode_result(&result, stamp(2)).unwrap_err();
    assert!(matches!(e, NodeError::Learner { .. }), "{e}");
    assert_eq!(node.episodes_recorded(), 3, "none of them recorded");
    node.on_episode_result(&wrong.result(), stamp(2)).unwrap();
    assert_eq!(node.episodes_recorded(), 4);
}

#[test]
fn episodic_answers_are_slices_of_one_draw() {
    let mut node = node(Algorithm::Episodic);
    let answers = play(&mut node, 0..7);
    assert_eq!(node.iteration(), 1, "the concatenated learner updated");
    for episode in answers.chunks(STEPS) {
        assert!(episode.iter().all(|a| a.option == episode[0].option));
        assert_eq!(episode[1].step, 1);
    }
    // Step 1 of an episode whose step 0 was never asked cannot be answered.
    let e = node.on_decision_request(&request(9, 1, &[0.0, 0.0], 7), stamp(1));
    assert!(matches!(e, Err(NodeError::Learner { .. })), "{e:?}");
}

fn dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("learner-node-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Kill-and-restart: the node is dropped and built again from its checkpoint directory after
/// every answer and every result (so across updates too); each time the episode manager's
/// transient-local topics replay the last request and the result history.
#[test]
fn a_restarted_node_continues_with_the_same_decisions() {
    for algorithm in [
        Algorithm::TimeIndexed,
        Algorithm::Episodic,
        Algorithm::ModelBased,
    ] {
        let mut reference = node(algorithm);
        let expected = play(&mut reference, 0..13);

        let path = dir(&format!("{algorithm:?}"));
        let config = config(algorithm, path.to_str().unwrap());
        let mut node = LearnerNode::new(config.clone()).unwrap();
        assert!(!node.resumed());
        let mut history: Vec<EpisodeResult> = Vec::new();
        let restart = |node: &mut LearnerNode, history: &[EpisodeResult]| {
            *node = LearnerNode::new(config.clone()).expect("resumes");
            assert!(node.resumed());
            for result in history {
                let replay = node.on_episode_result(result, stamp(2));
                assert!(
                    matches!(replay, Err(NodeError::Duplicate { .. })),
                    "{replay:?}"
                );
            }
        };
        let mut got = Vec::new();
        for index in 0..13 {
            let mut episode = Episode::new(index);
            for _ in 0..STEPS {
                let request = episode.request(node.episodes_recorded());
                let answer = decided(node.on_decision_request(&request, stamp(1)));
                restart(&mut node, &history);
                let replay = node.on_decision_request(&request, stamp(5)).unwrap();
                assert_eq!(replay, Answer::Repeated(answer.clone()));
                episode.take(answer);
            }
            let result = episode.result();
            node.on_episode_result(&result, stamp(2)).unwrap();
            history.push(result);
            restart(&mut node, &history);
            got.extend(episode.answers);
        }
        assert_eq!(got, expected, "{algorithm:?}");
        assert_eq!(node.iteration(), reference.iteration());
        assert_eq!(node.iteration(), 2);
        let _ = std::fs::remove_dir_all(&path);
    }
}

#[test]
fn a_bad_checkpoint_is_refused_with_a_clear_error() {
    let path = dir("bad");
    let config = config(Algorithm::TimeIndexed, path.to_str().unwrap());
    let mut node = LearnerNode::new(config.clone()).unwrap();
    play(&mut node, 0..2);
    drop(node);
    let file = path.join(learner::node::CHECKPOINT_FILE);
    let text = std::fs::read_to_string(&file).unwrap();

    let other_seed = Config {
        seed: 12,
        ..config.clone()
    };
    let e = LearnerNode::new(other_seed).unwrap_err();
    assert!(e.is_fatal());
    assert!(
        e.to_string().contains("seed: 11 in the checkpoint, 12 now"),
        "{e}"
    );
    let other_algorithm = Config {
        algorithm: Algorithm::Episodic,
        ..config.clone()
    };
    let e = LearnerNode::new(other_algorithm).unwrap_err();
    assert!(e.to_string().contains("algorithm"), "{e}");

    std::fs::write(&file, &text[..text.len() / 2]).unwrap();
    let e = LearnerNode::new(config.clone()).unwrap_err();
    assert!(
        matches!(e, NodeError::Checkpoint(CheckpointError::Corrupt { .. })),
        "{e}"
    );
    assert!(e.is_fatal());
    std::fs::write(&file, text.replacen("\"version\":1", "\"version\":7", 1)).unwrap();
    let e = LearnerNode::new(config.clone()).unwrap_err();
    assert!(
        matches!(
            e,
            NodeError::Checkpoint(CheckpointError::Incompatible { .. })
        ),
        "{e}"
    );
    assert!(e.to_string().contains("version 7"), "{e}");
    std::fs::write(&file, &text).unwrap();
    let node = LearnerNode::new(config).unwrap();
    assert_eq!(node.episodes_recorded(), 2);
    let _ = std::fs::remove_dir_all(&path);
}

/// A node with a checkpoint after one episode and two answers of the next in its decision
/// journal: its config, the two requests, their answers and the journal's text.
fn journalled(
    name: &str,
) -> (
    Config,
    [DecisionRequest; 2],
    [PrimitiveParameters; 2],
    String,
) {
    let path = dir(name);
    let config = config(Algorithm::TimeIndexed, path.to_str().unwrap());
    let mut node = LearnerNode::new(config.clone()).unwrap();
    play(&mut node, 0..1);
    let mut episode = Episode::new(1);
    let first = episode.request(node.episodes_recorded());
    let a0 = decided(node.on_decision_request(&first, stamp(1)));
    episode.take(a0.clone());
    let second = episode.request(node.episodes_recorded());
    let a1 = decided(node.on_decision_request(&second, stamp(1)));
    let text = std::fs::read_to_string(path.join(DECISION_JOURNAL_FILE)).unwrap();
    assert_eq!(
        text.lines().count(),
        2,
        "one line per answer since the checkpoint"
    );
    (config, [first, second], [a0, a1], text)
}

/// The decision journal: a torn last line (the node killed while writing it; its answer was
/// never published) is dropped and the request drawn again alike; an unreadable line before the
/// last is refused, naming the file and the line.
#[test]
fn a_torn_journal_line_is_dropped_and_a_corrupt_one_refused() {
    let (config, [first, second], [a0, a1], text) = journalled("journal");
    let journal = PathBuf::from(&config.checkpoint_dir).join(DECISION_JOURNAL_FILE);
    let lines: Vec<&str> = text.lines().collect();
    std::fs::write(
        &journal,
        format!("{}\n{}", lines[0], &lines[1][..lines[1].len() / 2]),
    )
    .unwrap();
    let mut node = LearnerNode::new(config.clone()).unwrap();
    assert_eq!(
        node.on_decision_request(&first, stamp(5)).unwrap(),
        Answer::Repeated(a0)
    );
    assert_eq!(decided(node.on_decision_request(&second, stamp(1))), a1);
    drop(node);

    std::fs::write(&journal, format!("{{\"request\": 3}}\n{}\n", lines[1])).unwrap();
    let e = LearnerNode::new(config.clone()).unwrap_err();
    assert!(
        matches!(e, NodeError::Checkpoint(CheckpointError::Corrupt { .. })),
        "{e}"
    );
    assert!(
        e.to_string().contains(DECISION_JOURNAL_FILE) && e.to_string().contains("line 1"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&config.checkpoint_dir);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: 128,
        failure_persistence: None,
        ..proptest::prelude::ProptestConfig::default()
    })]

    /// Random edits of the journal: the node resumes and answers (a new or repeated decision,
    /// or, when an edit moved the journalled episode past the request's, refuses it as stale),
    /// or refuses the journal as corrupt, naming it and the line; it never panics.
    #[test]
    fn an_edited_journal_resumes_or_is_refused(
        edits in proptest::collection::vec((proptest::prelude::any::<proptest::sample::Index>(),
            proptest::sample::select(b"0123456789-.e,[]{}\"x \n".to_vec())), 1..6),
    ) {
        use std::sync::OnceLock;
        static SAVED: OnceLock<(Config, DecisionRequest, String)> = OnceLock::new();
        let (config, request, text) = SAVED.get_or_init(|| {
            let (config, [_, second], _, text) = journalled("journal-fuzz");
            (config, second, text)
        });
        let mut bytes = text.clone().into_bytes();
        for (at, byte) in edits {
            let i = at.index(bytes.len());
            bytes[i] = byte;
        }
        let journal = PathBuf::from(&config.checkpoint_dir).join(DECISION_JOURNAL_FILE);
        std::fs::write(&journal, &bytes).unwrap();
        let outcome = std::panic::catch_unwind(|| match LearnerNode::new(config.clone()) {
            Ok(mut node) => match node.on_decision_request(request, stamp(1)) {
                Ok(Answer::Decided(_) | Answer::Repeated(_)) | Err(NodeError::Stale { .. }) => {
                    Ok(())
                }
                other => Err(format!("resumed, but answered {other:?}")),
            },
            Err(NodeError::Checkpoint(CheckpointError::Corrupt { path, message }))
                if path == journal && message.starts_with("line ") =>
            {
                Ok(())
            }
            Err(e) => Err(format!("refused, but not as a corrupt journal line: {e}")),
        });
        let outcome = outcome.map_err(|_| "an edited journal made the node panic".to_owned());
        proptest::prop_assert!(matches!(outcome, Ok(Ok(()))), "{:?}", outcome);
    }
}
