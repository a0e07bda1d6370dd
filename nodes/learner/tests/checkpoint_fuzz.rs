//! The checkpoint reader under corruption (proptest): a checkpoint with random edits either
//! loads into a learner that then works (decides and learns without panicking), or is refused
//! with an error; a truncated checkpoint is always refused as corrupt. Cases: 256 per property
//! (`PROPTEST_CASES` overrides).

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::OnceLock;

use learner::{CheckpointError, Hireps};
use proptest::prelude::*;

use common::SHAPE;

/// A learner that has learnt a little (so its state has policies, samples and statistics), and
/// its checkpoint text.
fn saved() -> &'static (Vec<u8>, PathBuf) {
    static SAVED: OnceLock<(Vec<u8>, PathBuf)> = OnceLock::new();
    SAVED.get_or_init(|| {
        let mut learner = common::toy_learner(10, 5);
        for i in 0..25 {
            let episode = common::play_episode(
                &mut learner,
                SHAPE.steps,
                vec![0.1 * i as f64, 0.0],
                |_, w| -w[0].powi(2),
                |s, w| vec![s[0] + 0.1 * w[0], s[1] + 0.1 * w[1]],
                |_| 0.0,
            );
            learner.record(episode).unwrap();
        }
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("checkpoint_fuzz");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("learner.json");
        learner.save_checkpoint(&path).unwrap();
        (std::fs::read(&path).unwrap(), dir)
    })
}

/// Loads `bytes` as a checkpoint; a learner that loads must decide and learn.
fn load_and_use(bytes: &[u8], name: &str) -> Result<(), TestCaseError> {
    let dir = &saved().1;
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let Ok(mut learner) = Hireps::load_checkpoint(&path) else {
            return;
        };
        for i in 0..12 {
            let Ok(decision) = learner.decide(0, &[0.1 * f64::from(i), 0.0]) else {
                return;
            };
            let episode = learner::EpisodeSample {
                states: vec![vec![0.0, 0.0]; SHAPE.steps + 1],
                options: vec![decision.option; SHAPE.steps],
                omegas: vec![decision.omega.clone(); SHAPE.steps],
                step_rewards: vec![-1.0; SHAPE.steps],
                final_reward: 0.0,
            };
            if learner.record(episode).is_err() {
                return;
            }
        }
    }));
    prop_assert!(
        outcome.is_ok(),
        "a corrupted checkpoint made the learner panic"
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Single characters replaced by digits, signs, brackets or letters: numbers and shapes
    /// change while the JSON mostly stays well-formed.
    #[test]
    fn edited_checkpoints_load_safely_or_are_refused(
        edits in prop::collection::vec((any::<prop::sample::Index>(), prop::sample::select(
            b"0123456789-.e,[]\"x ".to_vec())), 1..6),
    ) {
        let mut bytes = saved().0.clone();
        for (at, byte) in edits {
            let i = at.index(bytes.len());
            bytes[i] = byte;
        }
        load_and_use(&bytes, "edited.json")?;
    }

    /// Truncated files (a crash mid-write without the atomic rename): every cut short of the
    /// whole file.
    #[test]
    fn truncated_checkpoints_are_refused(cut in any::<prop::sample::Index>()) {
        let bytes = &saved().0;
        let cut = cut.index(bytes.len());
        assert_refused_as_truncated(&bytes[..cut], "truncated.json")?;
    }
}

/// Loads `bytes`, a proper prefix of the checkpoint, and checks that it is refused as
/// [`CheckpointError::Corrupt`] at its very end. A checkpoint is one line of JSON, a single
/// object without trailing whitespace, so no proper prefix is a complete JSON document: none
/// can load, nor be taken for another format or version (the header is read from the whole
/// text). serde_json says why in one of two ways: "EOF while parsing ...", or, for a number
/// cut right after its `-`, `.`, `e` or exponent sign while the header read skips the body,
/// "invalid number"; both at line 1, column `bytes.len()`.
fn assert_refused_as_truncated(bytes: &[u8], name: &str) -> Result<(), TestCaseError> {
    let path = saved().1.join(name);
    std::fs::write(&path, bytes).unwrap();
    let cut = bytes.len();
    match Hireps::load_checkpoint(&path) {
        Ok(_) => Err(TestCaseError::fail(format!(
            "the first {cut} of {} bytes loaded as a checkpoint",
            saved().0.len()
        ))),
        Err(CheckpointError::Corrupt {
            path: named,
            message,
        }) => {
            prop_assert_eq!(&named, &path, "the error names another file");
            let at_the_cut = format!(" at line 1 column {cut}");
            let in_a_number = bytes.last().is_some_and(|b| b"-.eE+".contains(b));
            prop_assert!(
                message.ends_with(&at_the_cut)
                    && (message.starts_with("EOF while parsing")
                        || (in_a_number && message.starts_with("invalid number"))),
                "the first {} bytes (ending {:?}): refused, but not for ending there: {}",
                cut,
                String::from_utf8_lossy(&bytes[cut.saturating_sub(12)..]),
                message
            );
            Ok(())
        }
        Err(other) => Err(TestCaseError::fail(format!(
            "the first {cut} bytes: refused as {other:?}, not as corrupt"
        ))),
    }
}

/// The untruncated checkpoint loads (so the refusals above are the truncation's doing), and
/// every cut in its first and last 512 bytes is refused (the empty file, the header, the
/// closing brackets), exhaustively where the property above samples.
#[test]
fn whole_checkpoint_loads_and_every_cut_near_its_ends_is_refused() {
    let bytes = &saved().0;
    let whole = saved().1.join("whole.json");
    std::fs::write(&whole, bytes).unwrap();
    Hireps::load_checkpoint(&whole).unwrap_or_else(|e| panic!("the saved checkpoint: {e}"));
    assert!(
        bytes.len() > 1024,
        "a learner's checkpoint of {} bytes",
        bytes.len()
    );
    for cut in (0..512).chain(bytes.len() - 512..bytes.len()) {
        assert_refused_as_truncated(&bytes[..cut], "cut.json").unwrap_or_else(|e| panic!("{e}"));
    }
}
