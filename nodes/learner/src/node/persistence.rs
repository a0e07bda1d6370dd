//! What a restarted learner node continues from: the checkpoint (`learner.json`, the learner
//! and the recorded episodes, written atomically after every recorded result) and the decision
//! journal (`decisions.jsonl`, every request answered since, appended before its answer is
//! published), and the check that a checkpoint belongs to the node's parameters.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::msg::{DecisionRequest, PrimitiveParameters};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::Learner;
use crate::checkpoint::{self, CheckpointError};

use super::logic::{Answer, LearnerNode};
use super::{Config, NODE_CHECKPOINT_FORMAT, NODE_CHECKPOINT_VERSION, NodeError};

/// Everything a restarted node needs to continue the same run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct State {
    pub(super) policy: Learner,
    /// Indices of the recorded episodes.
    pub(super) recorded: BTreeSet<u64>,
    /// Updates attempted so far.
    pub(super) updates: u64,
    /// The episode whose requests are being answered.
    pub(super) episode: Option<u64>,
    /// The answers given in `episode`, by step.
    pub(super) answers: BTreeMap<u32, PrimitiveParameters>,
}

/// One line of the decision journal: an answered request and the stamp its answer got.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JournalledDecision {
    request: DecisionRequest,
    stamp: Time,
}

/// A node checkpoint: the parameters it was written with and the state.
#[derive(Serialize, Deserialize)]
struct Body<C, S> {
    config: C,
    state: S,
}

impl LearnerNode {
    /// Writes the checkpoint (atomically, fsynced), then empties the decision journal: what
    /// it held is in the checkpoint now.
    pub(super) fn save(&self) -> Result<(), NodeError> {
        if let (Some(path), Some(journal)) = (
            self.config.checkpoint_path(),
            self.config.decision_journal_path(),
        ) {
            checkpoint::save_document(
                &path,
                NODE_CHECKPOINT_FORMAT,
                NODE_CHECKPOINT_VERSION,
                &Body {
                    config: &self.config,
                    state: &self.state,
                },
            )?;
            std::fs::File::create(&journal).map_err(|source| CheckpointError::Io {
                path: journal,
                source,
            })?;
        }
        Ok(())
    }

    /// Appends an answered request to the decision journal, before the answer is published. Not
    /// fsynced: a killed process loses nothing (the page cache keeps it); after a power loss the
    /// manager resumes with a new episode and the lost lines' draws are drawn for it instead.
    pub(super) fn journal_decision(
        &self,
        request: &DecisionRequest,
        stamp: Time,
    ) -> Result<(), NodeError> {
        use std::io::Write;
        let Some(path) = self.config.decision_journal_path() else {
            return Ok(());
        };
        let mut line = serde_json::to_vec(&JournalledDecision {
            request: request.clone(),
            stamp,
        })
        .map_err(|e| checkpoint::corrupt(&path, format!("cannot serialise: {e}")))?;
        line.push(b'\n');
        std::fs::File::options()
            .append(true)
            .create(true)
            .open(&path)
            .and_then(|mut file| file.write_all(&line))
            .map_err(|source| CheckpointError::Io { path, source }.into())
    }

    /// Answers the journalled requests again, in order, as they were answered: the same draws,
    /// the same answers. A torn last line (the node was killed while writing it) was never
    /// published and is dropped; any other unreadable line is an error.
    pub(super) fn replay_decisions(&mut self) -> Result<(), NodeError> {
        let Some(path) = self.config.decision_journal_path() else {
            return Ok(());
        };
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
            Err(source) => return Err(CheckpointError::Io { path, source }.into()),
        };
        for (i, line) in text.split_inclusive('\n').enumerate() {
            let at =
                |message: String| checkpoint::corrupt(&path, format!("line {}: {message}", i + 1));
            if !line.ends_with('\n') {
                // Only the last piece can lack its newline: the line being written at the kill.
                break;
            }
            let decision: JournalledDecision =
                serde_json::from_str(line).map_err(|e| at(e.to_string()))?;
            match self.answer(&decision.request, decision.stamp) {
                Ok(Answer::Decided(_) | Answer::Repeated(_)) | Err(NodeError::Stale { .. }) => {}
                Ok(Answer::Waiting { recorded, needed }) => {
                    return Err(at(format!(
                        "a request that needs {needed} recorded episodes, the checkpoint has \
                         {recorded}"
                    ))
                    .into());
                }
                Err(e) => return Err(at(e.to_string()).into()),
            }
        }
        Ok(())
    }
}

/// Reads a node checkpoint and checks it belongs to this configuration: same parameters (but
/// `checkpoint_dir`, which may move), and a learner of the algorithm, shape and hyper-parameters
/// a fresh one (`fresh`) would have.
pub(super) fn load(path: &Path, config: &Config, fresh: &Learner) -> Result<State, NodeError> {
    let body: Body<Config, State> =
        checkpoint::load_document(path, NODE_CHECKPOINT_FORMAT, NODE_CHECKPOINT_VERSION)?;
    let differences = differences(&body.config, config);
    if !differences.is_empty() {
        return Err(NodeError::CheckpointParameters {
            path: path.to_path_buf(),
            differences: differences.join(", "),
        });
    }
    let kind = |l: &Learner| {
        (
            l.algorithm(),
            l.shape(),
            l.config().clone(),
            l.model_config().cloned(),
        )
    };
    if kind(&body.state.policy) != kind(fresh) {
        return Err(checkpoint::corrupt(
            path,
            "its learner does not match the parameters it was written with",
        )
        .into());
    }
    body.state
        .policy
        .check_loaded()
        .map_err(|e| NodeError::from(checkpoint::corrupt(path, e)))?;
    Ok(body.state)
}

/// `name: saved != given` for every parameter that differs, `checkpoint_dir` aside.
fn differences(saved: &Config, given: &Config) -> Vec<String> {
    fn walk(prefix: &str, saved: &Value, given: &Value, out: &mut Vec<String>) {
        match (saved, given) {
            (Value::Object(a), Value::Object(b)) => {
                let keys: BTreeSet<&String> = a.keys().chain(b.keys()).collect();
                for key in keys {
                    let name = format!("{prefix}{key}");
                    if name == "checkpoint_dir" {
                        continue;
                    }
                    let (x, y) = (
                        a.get(key).unwrap_or(&Value::Null),
                        b.get(key).unwrap_or(&Value::Null),
                    );
                    walk(&format!("{name}."), x, y, out);
                }
            }
            (a, b) if a != b => out.push(format!(
                "{}: {a} in the checkpoint, {b} now",
                prefix.trim_end_matches('.')
            )),
            _ => {}
        }
    }
    let mut out = Vec::new();
    match (serde_json::to_value(saved), serde_json::to_value(given)) {
        (Ok(a), Ok(b)) => walk("", &a, &b, &mut out),
        (a, b) => out.push(format!(
            "parameters not comparable ({:?}, {:?})",
            a.err(),
            b.err()
        )),
    }
    out
}
