//! Checkpoints: a resumed learner continues exactly where the saved one was; corrupt and
//! incompatible files are refused with a message that says which.

mod common;

use learner::{CheckpointError, Hireps};
use std::path::PathBuf;

use common::SHAPE;

fn learner() -> Hireps {
    common::toy_learner(30, 3)
}

/// Plays `n` episodes (recording them) and returns every decision's omega.
fn play(l: &mut Hireps, n: usize) -> Vec<Vec<f64>> {
    let mut omegas = Vec::new();
    for i in 0..n {
        let reward = |_: usize, w: &[f64]| -(w[0] - 1.0).powi(2) - w[1].powi(2);
        let next = |s: &[f64], w: &[f64]| vec![s[0] + 0.1 * w[0], s[1] + 0.1 * w[2]];
        let e = common::play_episode(
            l,
            SHAPE.steps,
            vec![0.01 * i as f64, 0.0],
            reward,
            next,
            |_| 0.0,
        );
        omegas.extend(e.omegas.iter().cloned());
        l.record(e).unwrap();
    }
    omegas
}

fn file(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("learner-checkpoint-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn resumed_learner_makes_the_same_decisions() {
    let mut original = learner();
    play(&mut original, 45); // one update done, 15 episodes of the next batch pending
    let path = file("resume.json");
    original.save_checkpoint(&path).unwrap();
    let mut resumed = Hireps::load_checkpoint(&path).unwrap();
    let a = play(&mut original, 40);
    let b = play(&mut resumed, 40);
    assert_eq!(a, b, "bit-identical decisions after resuming");
    assert_eq!(original.iteration(), resumed.iteration());
    assert_eq!(original.iteration(), 2);
}

#[test]
fn corrupt_and_incompatible_files_are_refused() {
    let path = file("good.json");
    learner().save_checkpoint(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();

    let truncated = file("truncated.json");
    std::fs::write(&truncated, &text[..text.len() / 2]).unwrap();
    let err = Hireps::load_checkpoint(&truncated).unwrap_err();
    assert!(matches!(err, CheckpointError::Corrupt { .. }), "{err}");

    let newer = file("newer.json");
    std::fs::write(&newer, text.replacen("\"version\":1", "\"version\":2", 1)).unwrap();
    let err = Hireps::load_checkpoint(&newer).unwrap_err();
    assert!(matches!(err, CheckpointError::Incompatible { .. }), "{err}");
    assert!(err.to_string().contains("version 2"), "{err}");

    let edited = file("edited.json");
    std::fs::write(
        &edited,
        text.replacen("\"epsilon\":0.5", "\"epsilon\":-1.0", 1),
    )
    .unwrap();
    let err = Hireps::load_checkpoint(&edited).unwrap_err();
    assert!(err.to_string().contains("epsilon"), "{err}");

    // More options than the policies hold (a fuzzed file made the next update index past them).
    assert!(
        text.contains("\"options\":4,"),
        "the toy learner has 4 options"
    );
    std::fs::write(
        &edited,
        text.replacen("\"options\":4,", "\"options\":5,", 1),
    )
    .unwrap();
    let err = Hireps::load_checkpoint(&edited).unwrap_err();
    assert!(matches!(err, CheckpointError::Corrupt { .. }), "{err}");
    assert!(err.to_string().contains("gating priors"), "{err}");

    let missing = file("missing.json");
    assert!(matches!(
        Hireps::load_checkpoint(&missing).unwrap_err(),
        CheckpointError::Io { .. }
    ));
    // The durable write's temporary files of this checkpoint (`.<name>.<pid>-<n>.tmp`) are all
    // renamed away (the other test writes its own in the same directory meanwhile).
    let directory = path.parent().expect("a checkpoint directory");
    let prefix = format!(".{}.", path.file_name().unwrap().to_string_lossy());
    let left: Vec<_> = std::fs::read_dir(directory)
        .unwrap()
        .filter_map(|entry| entry.ok())
        .map(|entry| entry.file_name().to_string_lossy().into_owned())
        .filter(|name| name.starts_with(&prefix) && name.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left behind: {left:?}");
}
