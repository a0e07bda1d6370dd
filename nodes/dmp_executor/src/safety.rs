//! The safety stop's latch: a small file in which the executor keeps whether the stop is
//! engaged, so that a stop outlives the process that received it.
//!
//! Why a file and not DDS durability: the stop is subscribed best-effort and volatile so that it
//! matches every writer (a volatile e-stop node, `ros2 topic pub` with its defaults, a
//! transient-local or best-effort one: the DDS matching rules). A volatile reader gets no
//! history, so a restarted executor cannot learn from the topic that the stop was engaged.
//! Instead it reads this file before it subscribes to anything: engaged stays engaged, across
//! restarts and crashes, until a `{data: false}` arrives. An unreadable or unknown file counts
//! as engaged (fail safe); a missing one as released (the first start).
//!
//! The file holds one word, `engaged` or `released`, written with
//! `ros_config::fs::write_durably`, so a crash or a power loss leaves either the old or the new
//! word.

use ros_config::fs::write_durably;
use std::ffi::OsString;
use std::path::{Path, PathBuf};

const ENGAGED: &str = "engaged";
const RELEASED: &str = "released";

/// Why the latch could not be read or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LatchError {
    /// The file exists but could not be read.
    #[error("reading the safety stop latch {path}: {source}")]
    Read {
        /// The latch file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file holds neither `engaged` nor `released`.
    #[error("the safety stop latch {path} holds {content:?}, not `engaged` or `released`")]
    Unknown {
        /// The latch file.
        path: PathBuf,
        /// What it holds (at most 40 characters of it).
        content: String,
    },
    /// The new state could not be written.
    #[error("writing the safety stop latch {path}: {source}")]
    Write {
        /// The latch file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// No path was given and neither `ROS_HOME` nor `HOME` is set.
    #[error("no safety_stop_file given and neither ROS_HOME nor HOME is set")]
    NoHome,
}

/// The latch file of the safety stop.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SafetyLatch {
    path: PathBuf,
}

impl SafetyLatch {
    /// The latch at `path`.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        Self { path: path.into() }
    }

    /// The latch of parameter `safety_stop_file`: that path, or, when it is empty, the node's
    /// file under the ROS home (`$ROS_HOME`, else `$HOME/.ros`, as rcl's logging directory):
    /// `<home>/hockey_hireps/<node_name>.safety_stop`.
    pub fn from_parameter(
        safety_stop_file: &str,
        node_name: &str,
        ros_home: Option<OsString>,
        home: Option<OsString>,
    ) -> Result<Self, LatchError> {
        if !safety_stop_file.is_empty() {
            return Ok(Self::new(safety_stop_file));
        }
        let base = match (ros_home.filter(|h| !h.is_empty()), home) {
            (Some(ros_home), _) => PathBuf::from(ros_home),
            (None, Some(home)) if !home.is_empty() => PathBuf::from(home).join(".ros"),
            _ => return Err(LatchError::NoHome),
        };
        Ok(Self::new(
            base.join("hockey_hireps")
                .join(format!("{node_name}.safety_stop")),
        ))
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the latch says engaged; a missing file is released.
    pub fn load(&self) -> Result<bool, LatchError> {
        let text = match std::fs::read_to_string(&self.path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
            Err(source) => {
                return Err(LatchError::Read {
                    path: self.path.clone(),
                    source,
                });
            }
        };
        match text.trim() {
            ENGAGED => Ok(true),
            RELEASED => Ok(false),
            other => Err(LatchError::Unknown {
                path: self.path.clone(),
                content: other.chars().take(40).collect(),
            }),
        }
    }

    /// Records `engaged` with [`write_durably`], creating the directory.
    pub fn store(&self, engaged: bool) -> Result<(), LatchError> {
        let write = || -> std::io::Result<()> {
            if let Some(dir) = self.path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)?;
            }
            let word = if engaged { ENGAGED } else { RELEASED };
            write_durably(&self.path, format!("{word}\n"))
        };
        write().map_err(|source| LatchError::Write {
            path: self.path.clone(),
            source,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("dmp_executor-latch-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn engaged_stays_engaged_until_released() {
        let dir = scratch("cycle");
        let latch = SafetyLatch::new(dir.join("a/b/executor.safety_stop"));
        assert!(!latch.load().unwrap(), "no file: released");
        latch.store(true).unwrap();
        assert!(SafetyLatch::new(latch.path()).load().unwrap());
        latch.store(false).unwrap();
        assert!(!latch.load().unwrap());
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn an_unknown_latch_is_an_error_that_names_it() {
        let dir = scratch("garbage");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("latch");
        std::fs::write(&path, "maybe\n").unwrap();
        let e = SafetyLatch::new(&path).load().unwrap_err().to_string();
        assert!(e.contains("\"maybe\"") && e.contains("latch"), "{e}");
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn the_default_path_is_under_the_ros_home() {
        let path = |file: &str, ros_home: Option<&str>, home: Option<&str>| {
            SafetyLatch::from_parameter(
                file,
                "dmp_executor",
                ros_home.map(Into::into),
                home.map(Into::into),
            )
            .map(|l| l.path().to_owned())
        };
        assert_eq!(
            path("", Some("/r"), Some("/h")).unwrap(),
            Path::new("/r/hockey_hireps/dmp_executor.safety_stop")
        );
        assert_eq!(
            path("", None, Some("/h")).unwrap(),
            Path::new("/h/.ros/hockey_hireps/dmp_executor.safety_stop")
        );
        assert_eq!(path("x/stop", None, None).unwrap(), Path::new("x/stop"));
        assert!(matches!(path("", Some(""), None), Err(LatchError::NoHome)));
    }
}
