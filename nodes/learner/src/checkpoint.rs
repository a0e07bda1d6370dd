//! Learner checkpoints: the whole learner state (configuration, policies, sample window, episodes
//! of the iteration in progress, random generator, iteration count, last dual solution) as one
//! versioned JSON document, written with `ros_config::fs::write_durably`, so a crash or a power
//! loss leaves either the old or the new checkpoint, never a torn one.
//!
//! Format `hockey-hireps/learner-checkpoint` version 1: `{"format": ..., "version": 1,
//! "learner": {...}}`. Floats are written and read back bit-exactly, so a resumed learner makes the
//! same decisions as one that never stopped.
//!
//! The learner node's checkpoint (`node` module) is another document written and read by the
//! same functions, so it survives a crash in the same way.

use crate::hireps::Hireps;
use ros_config::fs::write_durably;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The format name in every learner checkpoint.
pub const CHECKPOINT_FORMAT: &str = "hockey-hireps/learner-checkpoint";
/// The version this code writes and reads.
pub const CHECKPOINT_VERSION: u32 = 1;

/// Why a checkpoint could not be written or read.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum CheckpointError {
    /// The file system failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The failure.
        source: std::io::Error,
    },
    /// The file is not a readable checkpoint (truncated, edited, not JSON).
    #[error("{path}: not a valid checkpoint: {message}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What the parser said.
        message: String,
    },
    /// The file is a checkpoint of another format or version, or was written for another
    /// configuration.
    #[error("{path}: checkpoint is {found}, this program reads {expected}")]
    Incompatible {
        /// The file.
        path: PathBuf,
        /// The format and version (or configuration) found.
        found: String,
        /// What this program reads.
        expected: String,
    },
}

#[derive(Serialize)]
struct Written<'a, T> {
    format: &'static str,
    version: u32,
    #[serde(flatten)]
    body: &'a T,
}

/// Only the header, read first so an incompatible file is named as such, not as corrupt.
#[derive(Deserialize)]
struct Header {
    format: String,
    version: u32,
}

/// The body of a learner checkpoint (the learner's own fields are strict).
#[derive(Serialize, Deserialize)]
struct LearnerBody<L> {
    learner: L,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CheckpointError + '_ {
    move |source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The error for a file that parsed but does not hold what it should.
pub(crate) fn corrupt(path: &Path, message: impl ToString) -> CheckpointError {
    CheckpointError::Corrupt {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

/// Writes `{"format": format, "version": version, ...body}` to `path` with [`write_durably`].
/// Every checkpoint of the crate goes through here, so all of them survive a crash in the same
/// way.
pub(crate) fn save_document<T: Serialize>(
    path: &Path,
    format: &'static str,
    version: u32,
    body: &T,
) -> Result<(), CheckpointError> {
    let text = serde_json::to_vec(&Written {
        format,
        version,
        body,
    })
    .map_err(|e| corrupt(path, format!("cannot serialise: {e}")))?;
    write_durably(path, text).map_err(io(path))
}

/// Reads a document written by [`save_document`]: the header first (another format or version
/// is [`CheckpointError::Incompatible`]), then the body.
pub(crate) fn load_document<T: DeserializeOwned>(
    path: &Path,
    format: &str,
    version: u32,
) -> Result<T, CheckpointError> {
    let text = std::fs::read(path).map_err(io(path))?;
    let header: Header = serde_json::from_slice(&text).map_err(|e| corrupt(path, e))?;
    if header.format != format || header.version != version {
        return Err(CheckpointError::Incompatible {
            path: path.to_path_buf(),
            found: format!("{} version {}", header.format, header.version),
            expected: format!("{format} version {version}"),
        });
    }
    serde_json::from_slice(&text).map_err(|e| corrupt(path, e))
}

impl Hireps {
    /// Writes the learner's whole state to `path` atomically.
    pub fn save_checkpoint(&self, path: &Path) -> Result<(), CheckpointError> {
        save_document(
            path,
            CHECKPOINT_FORMAT,
            CHECKPOINT_VERSION,
            &LearnerBody { learner: self },
        )
    }

    /// Reads a learner saved by [`Hireps::save_checkpoint`]; refuses corrupt or incompatible
    /// files with an error that says which.
    pub fn load_checkpoint(path: &Path) -> Result<Self, CheckpointError> {
        let body: LearnerBody<Self> = load_document(path, CHECKPOINT_FORMAT, CHECKPOINT_VERSION)?;
        body.learner.check_loaded().map_err(|e| corrupt(path, e))?;
        Ok(body.learner)
    }
}
