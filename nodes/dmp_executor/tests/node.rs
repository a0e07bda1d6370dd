//! The node's logic without DDS: accept, clamp, reject, duplicates, the safety stop, joint
//! states, bit-identity with the in-process path, the parameter file, and (proptest) that
//! nothing outside the limits is ever sent.
#![cfg(feature = "assets")]

use dmp_executor::msg::round_trip_times;
use dmp_executor::node::{Arrival, Config, ExecutorNode, Response};
use dmp_executor::{LimitMode, PlannerSettings, Trajectory};
use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::msg::{ExecutorStatus, PrimitiveParameters};
use hockey_msgs::sensor_msgs::JointState;
use hockey_msgs::trajectory_msgs::JointTrajectory;
use proptest::prelude::*;

const NOW: Time = Time { sec: 5, nanosec: 0 };

fn node(mode: LimitMode) -> ExecutorNode {
    let params = Config {
        limit_mode: mode,
        ..Config::default()
    };
    ExecutorNode::from_texts(
        &params,
        robot_model::assets::URDF,
        robot_model::assets::DEMONSTRATION,
    )
    .unwrap()
}

fn demonstration() -> robot_model::Demonstration {
    robot_model::Demonstration::from_csv_str(robot_model::assets::DEMONSTRATION).unwrap()
}

/// The rest pose, names reversed (any order must do) plus a gripper joint we do not know.
fn joint_state(node: &ExecutorNode) -> JointState {
    let rest = demonstration().start_positions();
    let mut name: Vec<String> = node.joint_names().iter().rev().cloned().collect();
    let mut position: Vec<f64> = rest.iter().rev().copied().collect();
    name.push("gripper".into());
    position.push(0.5);
    JointState {
        name,
        position,
        ..JointState::default()
    }
}

fn parameters(node: &ExecutorNode, step: u32, omega: &[f64]) -> PrimitiveParameters {
    PrimitiveParameters {
        episode: 3,
        step,
        omega: omega.to_vec(),
        joint_names: node.joint_names().to_vec(),
        duration: node.planner().duration(),
        ..PrimitiveParameters::default()
    }
}

fn answer(response: Response) -> (Option<JointTrajectory>, ExecutorStatus) {
    match response {
        Response::Answer { trajectory, status } => (trajectory, status),
        other => panic!("expected an answer, got {other:?}"),
    }
}

/// The trajectory a message carries, decoded as the simulator does.
fn decoded(message: &JointTrajectory) -> Vec<(u64, Vec<u64>, Vec<u64>)> {
    message
        .points
        .iter()
        .map(|p| {
            let d = p.time_from_start;
            let t = d.sec as f64 + d.nanosec as f64 * 1e-9;
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect();
            (t.to_bits(), bits(&p.positions), bits(&p.velocities))
        })
        .collect()
}

fn in_process(t: &Trajectory) -> Vec<(u64, Vec<u64>, Vec<u64>)> {
    t.points()
        .map(|p| {
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect();
            (p.time.to_bits(), bits(p.positions), bits(p.velocities))
        })
        .collect()
}

#[test]
fn the_demonstration_is_accepted_and_bit_identical_to_the_in_process_plan() {
    let mut node = node(LimitMode::Clamp);
    assert_eq!(
        node.on_joint_state(&joint_state(&node)).as_deref(),
        Some("/joint_states: usable")
    );
    assert_eq!(
        node.on_joint_state(&joint_state(&node)),
        None,
        "no news twice"
    );
    let demo = demonstration();
    let (trajectory, status) =
        answer(node.on_parameters(&parameters(&node, 0, &demo.omega()), NOW));
    assert_eq!(
        status.status,
        ExecutorStatus::STATUS_ACCEPTED,
        "{}",
        status.reason
    );
    assert_eq!(
        (status.episode, status.step, status.header.stamp),
        (3, 0, NOW)
    );
    assert!(status.reason.is_empty());
    let trajectory = trajectory.unwrap();
    assert_eq!(trajectory.joint_names, node.joint_names());
    assert_eq!(trajectory.header.stamp, Time::default(), "start on arrival");
    assert!(trajectory.points.iter().all(|p| p.accelerations.is_empty()));
    let (planned, _) = node
        .planner()
        .plan(&demo.start_positions(), &demo.omega(), LimitMode::Clamp)
        .unwrap();
    assert_eq!(
        decoded(&trajectory),
        in_process(&round_trip_times(planned).unwrap())
    );
}

#[test]
fn omega_in_another_joint_order_is_reordered() {
    let mut node = node(LimitMode::Clamp);
    node.on_joint_state(&joint_state(&node));
    let omega = demonstration().omega();
    let (reference, _) = answer(node.on_parameters(&parameters(&node, 0, &omega), NOW));
    let mut shuffled = parameters(&node, 1, &omega);
    let n = shuffled.joint_names.len();
    let order = [3, 0, 6, 1, 5, 2, 4];
    shuffled.joint_names = order
        .iter()
        .map(|&j| node.joint_names()[j].clone())
        .collect();
    shuffled.omega = order
        .iter()
        .map(|&j| omega[j])
        .chain(order.iter().map(|&j| omega[n + j]))
        .collect();
    let (trajectory, status) = answer(node.on_parameters(&shuffled, NOW));
    assert_eq!(
        status.status,
        ExecutorStatus::STATUS_ACCEPTED,
        "{}",
        status.reason
    );
    assert_eq!(trajectory, reference);
}

#[test]
fn out_of_range_goals_are_clamped_and_named() {
    let mut node = node(LimitMode::Clamp);
    node.on_joint_state(&joint_state(&node));
    let mut omega = demonstration().omega().to_vec();
    omega[1] = 10.0;
    omega[7 + 3] = -50.0;
    let (trajectory, status) = answer(node.on_parameters(&parameters(&node, 0, &omega), NOW));
    assert_eq!(status.status, ExecutorStatus::STATUS_CLAMPED);
    let reason = &status.reason;
    let (j1, j3) = (&node.joint_names()[1], &node.joint_names()[3]);
    assert!(
        reason.contains(&format!("goal position of {j1} 10")),
        "{reason}"
    );
    assert!(
        reason.contains(&format!("goal velocity of {j3} -50")),
        "{reason}"
    );
    assert!(reason.contains("(limit "), "{reason}");
    assert!(trajectory.is_some());
}

#[test]
fn reject_mode_sends_nothing_beyond_a_limit() {
    let mut node = node(LimitMode::Reject);
    node.on_joint_state(&joint_state(&node));
    let mut omega = demonstration().omega().to_vec();
    // The fastest goal velocities the limits allow: the rollout overshoots them.
    for v in &mut omega[7..] {
        *v *= 40.0;
    }
    let (trajectory, status) = answer(node.on_parameters(&parameters(&node, 0, &omega), NOW));
    assert_eq!(
        status.status,
        ExecutorStatus::STATUS_REJECTED,
        "{}",
        status.reason
    );
    assert!(trajectory.is_none());
    assert!(
        status.reason.contains("beyond the limit"),
        "{}",
        status.reason
    );
    assert!(
        status.reason.contains("lwr_joint_"),
        "names the joint: {}",
        status.reason
    );
    assert!(
        status.reason.contains("limit_mode: reject"),
        "{}",
        status.reason
    );
}

#[test]
fn malformed_parameters_are_rejected_with_the_reason() {
    let mut node = node(LimitMode::Clamp);
    node.on_joint_state(&joint_state(&node));
    let omega = demonstration().omega();
    let mut cases: Vec<(PrimitiveParameters, &str)> = Vec::new();
    let mut m = parameters(&node, 0, &omega);
    m.omega[4] = f64::NAN;
    cases.push((m, "omega[4] is not finite"));
    let mut m = parameters(&node, 1, &omega);
    m.omega.pop();
    cases.push((m, "omega has 13 values"));
    let mut m = parameters(&node, 2, &omega);
    m.duration = 0.0;
    cases.push((m, "duration"));
    let mut m = parameters(&node, 3, &omega);
    m.duration += 0.5;
    cases.push((m, "is not the demonstration's"));
    let mut m = parameters(&node, 4, &omega);
    m.joint_names[2] = "elbow".into();
    cases.push((m, "missing [lwr_joint_3], unknown [elbow]"));
    for (message, expected) in cases {
        let (trajectory, status) = answer(node.on_parameters(&message, NOW));
        assert_eq!(status.status, ExecutorStatus::STATUS_REJECTED);
        assert!(trajectory.is_none());
        assert!(
            status.reason.contains(expected),
            "{expected}: {}",
            status.reason
        );
    }
}

#[test]
fn no_or_incomplete_joint_states_reject() {
    let mut node = node(LimitMode::Clamp);
    let omega = demonstration().omega();
    let (trajectory, status) = answer(node.on_parameters(&parameters(&node, 0, &omega), NOW));
    assert_eq!(status.reason, "no /joint_states received yet");
    assert!(trajectory.is_none());
    // Another device's joint states are none of our business.
    let gripper = JointState {
        name: vec!["gripper".into()],
        position: vec![0.1],
        ..JointState::default()
    };
    assert_eq!(node.on_joint_state(&gripper), None);
    let mut partial = joint_state(&node);
    partial.name.remove(0);
    partial.position.remove(0);
    let news = node.on_joint_state(&partial).unwrap();
    assert!(news.contains("lacks the joints lwr_joint_7"), "{news}");
    let (_, status) = answer(node.on_parameters(&parameters(&node, 1, &omega), NOW));
    assert_eq!(status.status, ExecutorStatus::STATUS_REJECTED);
    assert!(
        status.reason.contains("lacks the joints lwr_joint_7"),
        "{}",
        status.reason
    );
    let mut bad = joint_state(&node);
    bad.position[2] = f64::INFINITY;
    assert!(node.on_joint_state(&bad).unwrap().contains("malformed"));
    assert!(
        node.on_joint_state(&joint_state(&node)).is_some(),
        "usable again"
    );
    let (_, status) = answer(node.on_parameters(&parameters(&node, 2, &omega), NOW));
    assert_eq!(status.status, ExecutorStatus::STATUS_ACCEPTED);
}

/// Absurd but finite measured positions (a broken driver) never get past the checks.
#[test]
fn absurd_joint_states_send_nothing_unsafe() {
    for mode in [LimitMode::Clamp, LimitMode::Reject] {
        let mut node = node(mode);
        let mut state = joint_state(&node);
        state.position[0] = 1e308;
        state.position[3] = -1e300;
        node.on_joint_state(&state);
        let omega = demonstration().omega();
        let (trajectory, status) = answer(node.on_parameters(&parameters(&node, 0, &omega), NOW));
        assert_eq!(status.status, ExecutorStatus::STATUS_REJECTED, "{mode:?}");
        assert!(trajectory.is_none(), "{mode:?}: {}", status.reason);
    }
}

#[test]
fn a_repeat_is_answered_once() {
    let mut node = node(LimitMode::Clamp);
    node.on_joint_state(&joint_state(&node));
    let message = parameters(&node, 0, &demonstration().omega());
    let (first, _) = answer(node.on_parameters(&message, NOW));
    assert!(first.is_some());
    assert_eq!(
        node.on_parameters(&message, NOW),
        Response::Duplicate {
            episode: 3,
            step: 0
        }
    );
    let next = parameters(&node, 1, &demonstration().omega());
    assert!(matches!(
        node.on_parameters(&next, NOW),
        Response::Answer { .. }
    ));
}

#[test]
fn the_safety_stop_halts_and_refuses_until_released() {
    let mut node = node(LimitMode::Clamp);
    node.on_joint_state(&joint_state(&node));
    let stop = node.on_safety_stop(true).unwrap();
    assert!(stop.points.is_empty());
    assert_eq!(stop.joint_names, node.joint_names());
    assert!(node.safety_stop_engaged());
    let omega = demonstration().omega();
    let (trajectory, status) = answer(node.on_parameters(&parameters(&node, 0, &omega), NOW));
    assert!(trajectory.is_none());
    assert_eq!(
        (status.status, status.reason.as_str()),
        (ExecutorStatus::STATUS_REJECTED, "safety stop engaged")
    );
    assert!(
        node.on_safety_stop(true).is_some(),
        "every true stops again"
    );
    assert_eq!(node.on_safety_stop(false), None);
    // The refused step stays answered; the next one runs.
    assert!(matches!(
        node.on_parameters(&parameters(&node, 0, &omega), NOW),
        Response::Duplicate { .. }
    ));
    let (trajectory, _) = answer(node.on_parameters(&parameters(&node, 1, &omega), NOW));
    assert!(trajectory.is_some());
}

#[test]
fn the_params_file_spells_out_the_defaults() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../params/dmp_executor.yaml"
    ))
    .unwrap();
    let file = ros_common::ParamFile::parse("params/dmp_executor.yaml", &text).unwrap();
    let params = ros_common::NodeParams::resolve("/dmp_executor", std::slice::from_ref(&file), &[]);
    let config: Config = params.deserialize().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(config, Config::default());
    assert_eq!(config.planner_settings(), PlannerSettings::default());
    let (args, _) = ros_common::RosArgs::parse([
        "--ros-args",
        "-p",
        "limit_mode:=reject",
        "-p",
        "limit_mod:=clamp",
    ])
    .unwrap();
    let params = ros_common::NodeParams::resolve("/dmp_executor", &[file], args.params());
    let e = params.deserialize::<Config>().unwrap_err().to_string();
    assert!(e.contains("limit_mod"), "unknown keys are named: {e}");
}

/// A finite omega value: mostly plausible, sometimes huge.
fn finite_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -4.0..4.0f64,
        1 => -1e6..1e6f64,
        1 => Just(1e308),
        1 => Just(-1e308),
    ]
}

/// Omegas: mostly finite (so most cases plan), one in four with NaN or infinities too.
fn any_omega() -> impl Strategy<Value = Vec<f64>> {
    let anything = prop_oneof![
        finite_value(),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY)
    ];
    prop_oneof![
        3 => proptest::collection::vec(finite_value(), 14),
        1 => proptest::collection::vec(anything, 14),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Whatever the omega and the mode, what reaches the arm topic keeps every position,
    /// velocity and acceleration limit (checked on the decoded message, finite differences of
    /// the positions included, to the planner's margin).
    #[test]
    fn nothing_sent_breaks_a_limit(
        omega in any_omega(),
        start in proptest::collection::vec(-0.5..0.5f64, 7),
        reject in any::<bool>(),
    ) {
        let mode = if reject { LimitMode::Reject } else { LimitMode::Clamp };
        let mut node = node(mode);
        let mut state = joint_state(&node);
        // joint_state lists the joints reversed, the gripper last.
        for (p, d) in state.position.iter_mut().zip(start.iter().rev()) {
            *p += d;
        }
        node.on_joint_state(&state);
        let (trajectory, status) = answer(node.on_parameters(&parameters(&node, 0, &omega), NOW));
        let Some(trajectory) = trajectory else {
            prop_assert_eq!(status.status, ExecutorStatus::STATUS_REJECTED);
            return Ok(());
        };
        prop_assert_ne!(status.status, ExecutorStatus::STATUS_REJECTED);
        let limits = node.planner().limits();
        let urdf_velocity: Vec<f64> = limits.velocity.iter().map(|v| v / 0.97).collect();
        let mut previous: Option<(f64, &[f64])> = None;
        for point in &trajectory.points {
            let t = point.time_from_start.as_secs_f64();
            for j in 0..7 {
                let (p, v) = (point.positions[j], point.velocities[j]);
                prop_assert!(p >= limits.lower[j] && p <= limits.upper[j], "position {p} of {j}");
                prop_assert!(v.abs() <= limits.velocity[j] * (1.0 + 1e-9), "velocity {v} of {j}");
                if let Some((t0, p0)) = previous {
                    let speed = (p - p0[j]).abs() / (t - t0);
                    prop_assert!(speed <= urdf_velocity[j], "difference speed {speed} of {j}");
                }
            }
            previous = Some((t, &point.positions));
        }
        // Accelerations are not sent: the planned trajectory that was sent keeps them.
        let rest = demonstration().start_positions();
        let start: Vec<f64> = rest.iter().zip(&start).map(|(r, d)| r + d).collect();
        let (planned, _) = node.planner().plan(&start, &omega, mode).unwrap();
        let planned = round_trip_times(planned).unwrap();
        prop_assert_eq!(decoded(&trajectory), in_process(&planned));
        limits.check(&planned).unwrap();
    }
}

/// The stale-command rule: what was written before the executor started never moves the arm;
/// a live command before the first joint state waits for it.
#[test]
fn commands_written_before_the_start_are_stale() {
    let mut n = node(LimitMode::Clamp);
    let started_ns = 1_000_000_000;
    assert_eq!(
        n.on_arrival(Some(started_ns - 1), started_ns),
        Arrival::Stale
    );
    assert_eq!(
        n.on_arrival(Some(started_ns), started_ns),
        Arrival::HoldForArm
    );
    assert_eq!(n.on_arrival(None, started_ns), Arrival::HoldForArm);
    n.on_joint_state(&joint_state(&n));
    assert_eq!(
        n.on_arrival(Some(started_ns + 5), started_ns),
        Arrival::Answer
    );
    assert_eq!(n.on_arrival(None, started_ns), Arrival::Answer);
    assert_eq!(
        n.on_arrival(Some(started_ns - 1), started_ns),
        Arrival::Stale,
        "stale even once the arm is heard"
    );
}
