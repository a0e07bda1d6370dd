//! The episode manager's files, without DDS: the progress file (where the run stands, replaced
//! durably after every episode, so a restarted manager goes on from there) and the results
//! journal (every valid episode's result, one JSON line each, which a restarted manager sends
//! again and the launcher reads back). Behind the `ros` feature with the node, whose JSON and
//! durable write (`ros_common::fs`) come with it.

#![cfg(feature = "ros")]

use std::io::Write;
use std::path::{Path, PathBuf};

use hockey_msgs::msg::EpisodeResult;
use ros_common::fs::write_durably;
use serde::{Deserialize, Serialize};

use episode_loop::Progress;

/// The format a progress file names, so that another file is never taken for one.
pub const PROGRESS_FORMAT: &str = "hockey-hireps/episode-manager-progress v1";

/// Why a progress file or the results journal could not be read or written. Each message names
/// the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum JournalError {
    /// The progress file is there but cannot be read.
    #[error("reading {}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The progress file is no JSON of a progress file.
    #[error("{}: not a progress file", path.display())]
    NotProgress {
        /// The file.
        path: PathBuf,
        /// serde_json's error.
        #[source]
        source: serde_json::Error,
    },
    /// A progress file of another format.
    #[error("{}: format '{format}', expected '{PROGRESS_FORMAT}'", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// The format it names.
        format: String,
    },
    /// A progress file of a run with another seed: never silently restarted from 0.
    #[error(
        "{}: belongs to the run with seed {found}, not {seed}; remove it to start afresh",
        path.display()
    )]
    OtherRun {
        /// The file.
        path: PathBuf,
        /// The seed it names.
        found: u64,
        /// This run's seed.
        seed: u64,
    },
    /// The results journal cannot be opened for appending.
    #[error("opening {}", path.display())]
    Open {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A line could not be appended to the results journal.
    #[error("writing {}", path.display())]
    Append {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The progress file could not be replaced.
    #[error("replacing {}", path.display())]
    Replace {
        /// The file.
        path: PathBuf,
        /// The I/O error of the durable write.
        #[source]
        source: std::io::Error,
    },
    /// A value that JSON cannot hold.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
}

/// The progress file's content: the progress and the run it belongs to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProgressFile {
    format: String,
    seed: u64,
    progress: Progress,
}

/// The progress of the run with `seed` in `path`, or none yet ([`Progress::default`]) if there
/// is no file; a file of another run or format is an error (never silently restarted from 0).
pub fn load_progress(path: &Path, seed: u64) -> Result<Progress, JournalError> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Progress::default()),
        Err(source) => {
            return Err(JournalError::Read {
                path: path.to_owned(),
                source,
            });
        }
    };
    let file: ProgressFile =
        serde_json::from_str(&text).map_err(|source| JournalError::NotProgress {
            path: path.to_owned(),
            source,
        })?;
    if file.format != PROGRESS_FORMAT {
        return Err(JournalError::Format {
            path: path.to_owned(),
            format: file.format,
        });
    }
    if file.seed != seed {
        return Err(JournalError::OtherRun {
            path: path.to_owned(),
            found: file.seed,
            seed,
        });
    }
    Ok(file.progress)
}

/// Replaces the progress file with [`write_durably`]: a crash or a power loss leaves the old or
/// the new progress, never a torn one.
pub fn save_progress(path: &Path, seed: u64, progress: Progress) -> Result<(), JournalError> {
    let file = ProgressFile {
        format: PROGRESS_FORMAT.into(),
        seed,
        progress,
    };
    write_durably(path, serde_json::to_string(&file)?).map_err(|source| JournalError::Replace {
        path: path.to_owned(),
        source,
    })
}

/// Appends one result to the results journal as a JSON line and flushes it.
pub fn append_result(path: &Path, result: &EpisodeResult) -> Result<(), JournalError> {
    let mut file = std::fs::File::options()
        .create(true)
        .append(true)
        .open(path)
        .map_err(|source| JournalError::Open {
            path: path.to_owned(),
            source,
        })?;
    writeln!(file, "{}", serde_json::to_string(result)?).map_err(|source| JournalError::Append {
        path: path.to_owned(),
        source,
    })
}

/// The episode results journalled by [`append_result`], in order. A line that does not parse
/// (the one being written when the manager was stopped) is skipped, and a result journalled
/// twice is read twice (the learner records each episode once); none if the file is not there.
pub fn journalled_results(path: &Path) -> Vec<EpisodeResult> {
    std::fs::read_to_string(path)
        .map(|text| {
            text.lines()
                .filter_map(|line| serde_json::from_str(line).ok())
                .collect()
        })
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A directory of its own for each test, empty.
    fn dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "episode_manager-journal-{}-{name}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn result(episode: u64) -> EpisodeResult {
        EpisodeResult {
            episode,
            seed: 7,
            reward: -0.5 * episode as f64,
            valid: true,
            ..EpisodeResult::default()
        }
    }

    #[test]
    fn the_progress_file_round_trips() {
        let dir = dir("round-trip");
        let path = dir.join("progress.json");
        assert_eq!(load_progress(&path, 3).unwrap(), Progress::default());
        let progress = Progress {
            next_episode: 12,
            valid: 10,
            invalid: 2,
        };
        save_progress(&path, 3, progress).unwrap();
        assert_eq!(load_progress(&path, 3).unwrap(), progress);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains(PROGRESS_FORMAT), "{text}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_progress_file_of_another_run_or_format_is_refused() {
        let dir = dir("refused");
        let path = dir.join("progress.json");
        save_progress(&path, 3, Progress::default()).unwrap();
        let e = load_progress(&path, 4).unwrap_err().to_string();
        assert!(
            e.ends_with("belongs to the run with seed 3, not 4; remove it to start afresh"),
            "{e}"
        );
        let other = std::fs::read_to_string(&path)
            .unwrap()
            .replace(PROGRESS_FORMAT, "something else v1");
        std::fs::write(&path, other).unwrap();
        let e = load_progress(&path, 3).unwrap_err().to_string();
        assert!(
            e.ends_with(&format!(
                "format 'something else v1', expected '{PROGRESS_FORMAT}'"
            )),
            "{e}"
        );
        std::fs::write(&path, "{\"format\": ").unwrap();
        let e = load_progress(&path, 3).unwrap_err();
        assert!(matches!(e, JournalError::NotProgress { .. }), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn journalled_results_come_back_in_order() {
        let dir = dir("in-order");
        let path = dir.join("results.jsonl");
        assert!(journalled_results(&path).is_empty());
        for episode in 0..3 {
            append_result(&path, &result(episode)).unwrap();
        }
        assert_eq!(journalled_results(&path), [result(0), result(1), result(2)]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_torn_last_line_is_skipped() {
        let dir = dir("torn");
        let path = dir.join("results.jsonl");
        append_result(&path, &result(0)).unwrap();
        append_result(&path, &result(1)).unwrap();
        let whole = serde_json::to_string(&result(2)).unwrap();
        let mut file = std::fs::File::options().append(true).open(&path).unwrap();
        file.write_all(&whole.as_bytes()[..whole.len() / 2])
            .unwrap();
        assert_eq!(journalled_results(&path), [result(0), result(1)]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_result_journalled_twice_is_read_twice() {
        let dir = dir("twice");
        let path = dir.join("results.jsonl");
        append_result(&path, &result(4)).unwrap();
        append_result(&path, &result(4)).unwrap();
        assert_eq!(journalled_results(&path), [result(4), result(4)]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
