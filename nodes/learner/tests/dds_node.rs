//! The `learner` binary over DDS: a fake episode manager publishes decision requests and
//! episode results and reads the answers and statuses. The answers must be those of a
//! [`LearnerNode`] fed the same messages in process, also across a `kill -9` and restart from
//! the checkpoint; a corrupt checkpoint must stop the node with a non-zero exit.
//!
//! DDS discovery multicasts, so this test is `#[ignore]`d and refuses to run unless this
//! process's network namespace has only `lo` (the project's network rule). Build first, then run
//! `unshare -n sh -c 'ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4
//! dev lo; exec cargo test -p learner --offline -- --include-ignored'`.
#![cfg(feature = "ros")]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::Duration;

use anyhow::{Context, anyhow, bail};
use futures::{Stream, StreamExt};
use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::msg::{DecisionRequest, EpisodeResult, LearnerStatus, PrimitiveParameters};
use learner::node::{Answer, Config, DEFAULT_PARAMS, LearnerNode};
use ros_common::{NodeParams, ParamFile, RosArgs, RosNode, qos};

/// An unusual domain, so that even a mistake could not disturb a real ROS graph.
const DOMAIN: u16 = 89;
const STEPS: usize = 3;
const EPISODES: u64 = 3;
const WAIT: Duration = Duration::from_secs(30);
/// A small run: an update after every 3 episodes.
const OVERRIDES: [&str; 6] = [
    "-p",
    "seed:=3",
    "-p",
    "hireps.episodes_per_iteration:=3",
    "-p",
    "hireps.reuse_iterations:=1",
];

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("learner-dds-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Starts the node binary with the small run's parameters and `checkpoint_dir`; its stderr goes
/// to `log`.
fn spawn_learner(checkpoint_dir: &Path, log: &Path) -> anyhow::Result<Child> {
    let stderr = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(log)?;
    Ok(Command::new(env!("CARGO_BIN_EXE_learner"))
        .arg("--ros-args")
        .args(OVERRIDES)
        .arg("-p")
        .arg(format!("checkpoint_dir:={}", checkpoint_dir.display()))
        .env("ROS_DOMAIN_ID", DOMAIN.to_string())
        .stdout(Stdio::null())
        .stderr(stderr)
        .spawn()?)
}

/// The in-process twin: the same parameters, no checkpoint.
fn reference() -> anyhow::Result<LearnerNode> {
    let file = ParamFile::parse("params/learner.yaml", DEFAULT_PARAMS)?;
    let (args, _) = RosArgs::parse(std::iter::once("--ros-args").chain(OVERRIDES))?;
    let config: Config = NodeParams::resolve("/learner", &[file], args.params()).deserialize()?;
    Ok(LearnerNode::new(config)?)
}

/// The next message on `stream` that `wanted` accepts, within [`WAIT`].
async fn next_matching<M>(
    stream: &mut (
             impl Stream<
        Item = Result<
            (M, ros_common::ros2_client::MessageInfo),
            ros_common::ros2_client::ReadError,
        >,
    > + Unpin
         ),
    what: &str,
    wanted: impl Fn(&M) -> bool,
) -> anyhow::Result<M> {
    let found = tokio::time::timeout(WAIT, async {
        while let Some(item) = stream.next().await {
            match item {
                Ok((message, _)) if wanted(&message) => return Ok(message),
                Ok(_) => {}
                Err(e) => return Err(anyhow!("reading {what}: {e:?}")),
            }
        }
        Err(anyhow!("{what}: stream ended"))
    })
    .await;
    found.map_err(|_| anyhow!("no {what} within {WAIT:?}"))?
}

fn result_of(episode: u64, states: &[Vec<f64>], answers: &[PrimitiveParameters]) -> EpisodeResult {
    let strike_rewards: Vec<f64> = answers.iter().map(|a| -0.1 * a.omega[0].abs()).collect();
    let zone_reward = (episode % 3) as f64;
    EpisodeResult {
        episode,
        seed: episode,
        reward: zone_reward + strike_rewards.iter().sum::<f64>(),
        strike_rewards,
        zone_reward,
        state_dim: 2,
        states: states.concat(),
        omega_dim: 14,
        omegas: answers.iter().flat_map(|a| a.omega.clone()).collect(),
        options: answers.iter().map(|a| a.option).collect(),
        valid: true,
        ..EpisodeResult::default()
    }
}

/// Asks SIGTERM of the child (by its id) and waits for it to exit.
async fn terminate(child: &mut Child) -> anyhow::Result<ExitStatus> {
    Command::new("kill")
        .arg("-TERM")
        .arg(child.id().to_string())
        .status()?;
    wait_exit(child).await
}

async fn wait_exit(child: &mut Child) -> anyhow::Result<ExitStatus> {
    for _ in 0..300 {
        if let Some(status) = child.try_wait()? {
            return Ok(status);
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    child.kill()?;
    bail!("the learner did not exit within 30 s")
}

/// The episodes of the run against the node `child`, which is killed and restarted once.
async fn exchange(
    manager: &mut RosNode,
    child: &mut Child,
    checkpoints: &Path,
    log: &Path,
) -> anyhow::Result<()> {
    let requests = manager.create_publisher::<DecisionRequest>(
        "/episode_manager/decision_request",
        &qos::commands(),
    )?;
    let results = manager
        .create_publisher::<EpisodeResult>("/episode_manager/episode_result", &qos::results())?;
    let answers = manager.create_subscription::<PrimitiveParameters>(
        "/learner/primitive_parameters",
        &qos::commands(),
    )?;
    let statuses =
        manager.create_subscription::<LearnerStatus>("/learner/status", &qos::results())?;
    let answer_stream = answers.async_stream();
    let status_stream = statuses.async_stream();
    futures::pin_mut!(answer_stream, status_stream);

    let mut twin = reference()?;
    let mut twin_status = None;
    for episode in 0..EPISODES {
        let mut states = vec![vec![1.2 + 0.05 * episode as f64, -0.03 * episode as f64]];
        let mut taken = Vec::new();
        for step in 0..STEPS {
            let request = DecisionRequest {
                episode,
                step: step as u32,
                state: states[step].clone(),
                episodes_recorded: episode,
                ..DecisionRequest::default()
            };
            requests
                .publish(request.clone())
                .map_err(|e| anyhow!("{e:?}"))?;
            let what = format!("answer to episode {episode} step {step}");
            let answer = next_matching(&mut answer_stream, &what, |a: &PrimitiveParameters| {
                (a.episode, a.step) == (episode, step as u32)
            })
            .await
            .with_context(|| std::fs::read_to_string(log).unwrap_or_default())?;
            let Answer::Decided(expected) = twin.on_decision_request(&request, Time::default())?
            else {
                bail!("the twin did not decide");
            };
            assert_eq!(answer.option, expected.option, "{what}");
            assert_eq!(answer.omega, expected.omega, "{what}: bit for bit");
            assert_eq!(answer.joint_names.len(), 7);
            assert_eq!(answer.duration, 1.35);

            if (episode, step) == (1, 1) {
                // kill -9 after an answer: the restarted node must answer the replayed request
                // with the same parameters, and skip the replayed results.
                child.kill()?;
                child.wait()?;
                *child = spawn_learner(checkpoints, log)?;
                let again = next_matching(&mut answer_stream, "the repeated answer", |a| {
                    (a.episode, a.step) == (episode, step as u32)
                })
                .await
                .with_context(|| std::fs::read_to_string(log).unwrap_or_default())?;
                assert_eq!(again, answer, "the same answer, stamp included");
            }
            states.push(vec![states[step][0] + 0.1, states[step][1]]);
            taken.push(answer);
        }
        let result = result_of(episode, &states, &taken);
        results
            .publish(result.clone())
            .map_err(|e| anyhow!("{e:?}"))?;
        if let Some(update) = twin.on_episode_result(&result, Time::default())? {
            twin_status = Some(update.status);
        }
    }
    let status = next_matching(&mut status_stream, "a LearnerStatus", |_| true)
        .await
        .with_context(|| std::fs::read_to_string(log).unwrap_or_default())?;
    assert_eq!(status.iteration, 1);
    assert_eq!(
        status.episodes_seen, EPISODES,
        "replayed results not recorded twice"
    );
    assert_eq!(status.samples, 3);
    let mut expected = twin_status.context("the twin updated")?;
    expected.header = status.header.clone();
    assert_eq!(status, expected, "the same update as in process");
    let exit = terminate(child).await?;
    assert!(exit.success(), "clean exit on SIGTERM: {exit:?}");

    Ok(())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "opens DDS participants: run only in a loopback-only netns (see the file docs)"]
async fn the_node_answers_learns_and_resumes_over_dds() -> anyhow::Result<()> {
    ros_common::assert_loopback_only_network();
    let checkpoints = scratch("checkpoint");
    let log = scratch("log").with_extension("txt");
    let mut child = spawn_learner(&checkpoints, &log)?;

    let mut manager = RosNode::builder("episode_manager")
        .domain_id(DOMAIN)
        .build()?;
    let exchanged = exchange(&mut manager, &mut child, &checkpoints, &log).await;
    if exchanged.is_err() {
        let _ = child.kill();
    }
    exchanged?;

    // A corrupt checkpoint: the node refuses to start.
    let corrupt = scratch("corrupt");
    std::fs::create_dir_all(&corrupt)?;
    std::fs::write(
        corrupt.join(learner::node::CHECKPOINT_FILE),
        "{\"format\": ",
    )?;
    let mut child = spawn_learner(&corrupt, &log)?;
    let exit = wait_exit(&mut child).await?;
    let text = std::fs::read_to_string(&log)?;
    assert_eq!(exit.code(), Some(1), "{text}");
    assert!(text.contains("not a valid checkpoint"), "{text}");

    manager.shutdown().await;
    for dir in [checkpoints, corrupt] {
        let _ = std::fs::remove_dir_all(dir);
    }
    let _ = std::fs::remove_file(log);
    Ok(())
}
