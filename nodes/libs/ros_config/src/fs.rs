//! Durable, atomic replacement of a file: the one way the hockey-hireps nodes write a file that a
//! restarted node reads back (the learner's checkpoints, the executor's safety latch, the
//! episode manager's progress, a bag's `metadata.yaml`).
//!
//! It sits in this DDS-free crate, not in `ros_common`, so that the libraries that build
//! without DDS (the learner's and the executor's) share it with the nodes; `ros_common`
//! re-exports it as `ros_common::fs`.

use std::ffi::{OsStr, OsString};
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Temporary files of this process are numbered, so that two threads replacing the same file
/// never share one.
static NEXT_TEMPORARY: AtomicU64 = AtomicU64::new(0);

/// Replaces the file at `path` with `contents`, durably and atomically.
///
/// The guarantee: once this returns `Ok`, the file holds `contents`, even after a power loss;
/// at every moment before that, including a SIGKILL or a crash in the middle of the write, the
/// file holds either its old complete contents (or does not exist, if it did not) or the new
/// complete contents, never a torn or empty file.
///
/// How: the bytes go to a temporary file in the same directory (named after the target, this
/// process and a counter, so writers of different files, or of one file from several threads
/// or processes, never collide), which is fsynced, renamed over the target, and then the
/// directory is fsynced so the rename itself is on disk. On an error the temporary file is
/// removed; only a process killed mid-write leaves one behind (`.<name>.<pid>-<n>.tmp`).
///
/// The directory must exist. An error names the step and the file it failed on.
pub fn write_durably(path: impl AsRef<Path>, contents: impl AsRef<[u8]>) -> io::Result<()> {
    let path = path.as_ref();
    let file_name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} does not name a file", path.display()),
        )
    })?;
    let dir = path
        .parent()
        .filter(|dir| !dir.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let temporary = dir.join(temporary_name(file_name));

    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&temporary)
        .map_err(failed("creating", &temporary))?;
    if let Err(e) = fill_and_rename(file, contents.as_ref(), &temporary, path) {
        // Best effort: the write already failed, and that is the error to report.
        let _ = fs::remove_file(&temporary);
        return Err(e);
    }
    File::open(dir)
        .and_then(|dir| dir.sync_all())
        .map_err(failed("syncing the directory", dir))
}

/// `.<file name>.<pid>-<n>.tmp`: hidden, and unique to this process and call.
fn temporary_name(file_name: &OsStr) -> OsString {
    let mut name = OsString::from(".");
    name.push(file_name);
    name.push(format!(
        ".{}-{}.tmp",
        std::process::id(),
        NEXT_TEMPORARY.fetch_add(1, Ordering::Relaxed)
    ));
    name
}

/// Writes and fsyncs the temporary file, closes it, and renames it over `target`.
fn fill_and_rename(
    mut file: File,
    contents: &[u8],
    temporary: &Path,
    target: &Path,
) -> io::Result<()> {
    file.write_all(contents)
        .map_err(failed("writing", temporary))?;
    file.sync_all().map_err(failed("syncing", temporary))?;
    drop(file);
    fs::rename(temporary, target).map_err(|e| {
        io::Error::new(
            e.kind(),
            format!(
                "renaming {} to {}: {e}",
                temporary.display(),
                target.display()
            ),
        )
    })
}

/// The error of `step` on `path`, with the path in its message (an `io::Error` names none).
fn failed(step: &'static str, path: &Path) -> impl FnOnce(io::Error) -> io::Error {
    let path: PathBuf = path.to_path_buf();
    move |e| io::Error::new(e.kind(), format!("{step} {}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "ros_config-write_durably-{}-{name}",
            std::process::id()
        ));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn entries(dir: &Path) -> Vec<OsString> {
        let mut names: Vec<_> = fs::read_dir(dir)
            .unwrap()
            .map(|entry| entry.unwrap().file_name())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn creates_then_replaces_leaving_only_the_target() {
        let dir = scratch("replace");
        let path = dir.join("state.json");
        write_durably(&path, "old").unwrap();
        write_durably(&path, b"new, and longer").unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "new, and longer");
        assert_eq!(entries(&dir), ["state.json"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_missing_directory_is_an_error_naming_the_path() {
        let dir = scratch("missing");
        let path = dir.join("not-there").join("state.json");
        let err = write_durably(&path, "x").unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::NotFound, "{err}");
        let message = err.to_string();
        assert!(message.contains("not-there"), "{message}");
        assert!(message.contains("state.json"), "{message}");
        assert!(entries(&dir).is_empty(), "{:?}", entries(&dir));
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failed_rename_removes_the_temporary_file_and_keeps_the_target() {
        let dir = scratch("rename");
        // A non-empty directory where the file should go: the temporary file is written and
        // synced, then the rename fails.
        let path = dir.join("occupied");
        fs::create_dir(&path).unwrap();
        fs::write(path.join("inside"), "kept").unwrap();
        let err = write_durably(&path, "x").unwrap_err();
        assert!(err.to_string().contains("renaming"), "{err}");
        assert!(err.to_string().contains("occupied"), "{err}");
        assert_eq!(entries(&dir), ["occupied"]);
        assert_eq!(fs::read_to_string(path.join("inside")).unwrap(), "kept");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_path_without_a_file_name_is_refused() {
        let err = write_durably("/", "x").unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput, "{err}");
    }

    #[test]
    fn temporary_names_are_unique_within_a_process() {
        let name = OsStr::new("a.json");
        assert_ne!(temporary_name(name), temporary_name(name));
    }
}
