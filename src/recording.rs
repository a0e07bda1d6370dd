//! `--record DIR`: a ROS 2 bag (MCAP, `ros2msg` schemas, CDR) of a run over DDS, written by a
//! recorder node of its own, `/hockey_recorder`, beside the node set (as `ros2 bag record`
//! would be). Recorded: every topic of `docs/nodes.md` except the depth images (large, and
//! re-rendered from the pucks' positions anyway), with what a 3D viewer needs to replay the run
//! (`/tf`, `/tf_static`, `/robot_description`, `/game_markers/markers`: the arm striking and the
//! pucks moving in Foxglove).

use std::path::Path;

use anyhow::{Context, Result};
use hockey_msgs::geometry_msgs::PointStamped;
use hockey_msgs::msg::{
    DecisionRequest, EpisodeResult, ExecutorStatus, LearnerStatus, PrimitiveParameters,
    StrikeResult,
};
use hockey_msgs::rosgraph_msgs::Clock;
use hockey_msgs::sensor_msgs::JointState;
use hockey_msgs::std_msgs::String as StringMsg;
use hockey_msgs::tf2_msgs::TFMessage;
use hockey_msgs::trajectory_msgs::JointTrajectory;
use hockey_msgs::visualization_msgs::MarkerArray;
use ros_common::bag::BagWriter;
use ros_common::recorder::Recorder;
use ros_common::{RosArgs, RosNode, qos};

/// The topics recorded, as the node set names them.
pub const RECORDED_TOPICS: [&str; 17] = [
    "/clock",
    "/joint_states",
    "/joint_trajectory_controller/joint_trajectory",
    "/learner/primitive_parameters",
    "/learner/status",
    "/dmp_executor/status",
    "/simulator/target_puck",
    "/simulator/control_puck",
    "/simulator/strike_result",
    "/episode_manager/decision_request",
    "/episode_manager/strike_result",
    "/episode_manager/episode_result",
    "/puck_tracker/target_puck",
    "/tf",
    "/tf_static",
    "/robot_description",
    "/game_markers/markers",
];

/// Starts recording into the new bag directory `dir` (it must not exist or be empty).
pub fn start(dir: &Path) -> Result<Recorder> {
    let bag =
        BagWriter::create(dir).with_context(|| format!("creating the bag {}", dir.display()))?;
    let (args, _) = RosArgs::parse(["hockey"])?;
    let node = RosNode::builder("hockey_recorder").args(args).build()?;
    let mut recorder = Recorder::new(node, bag)?;
    let [
        clock,
        joint_states,
        arm,
        primitives,
        learner_status,
        executor_status,
        sim_target,
        sim_control,
        referee,
        decisions,
        strikes,
        episodes,
        tracked_target,
        tf,
        tf_static,
        robot_description,
        markers,
    ] = RECORDED_TOPICS;
    recorder.record::<Clock>(clock, &qos::clock())?;
    recorder.record::<JointState>(joint_states, &qos::reliable(10))?;
    recorder.record::<JointTrajectory>(arm, &qos::reliable(10))?;
    recorder.record::<PrimitiveParameters>(primitives, &qos::commands())?;
    recorder.record::<LearnerStatus>(learner_status, &qos::results())?;
    recorder.record::<ExecutorStatus>(executor_status, &qos::results())?;
    recorder.record::<PointStamped>(sim_target, &qos::reliable(10))?;
    recorder.record::<PointStamped>(sim_control, &qos::reliable(10))?;
    recorder.record::<StrikeResult>(referee, &qos::results())?;
    recorder.record::<DecisionRequest>(decisions, &qos::commands())?;
    recorder.record::<StrikeResult>(strikes, &qos::results())?;
    recorder.record::<EpisodeResult>(episodes, &qos::results())?;
    recorder.record::<PointStamped>(tracked_target, &qos::reliable(10))?;
    // tf2's QoS: /tf reliable keep-last 100, the latched ones transient local.
    recorder.record::<TFMessage>(tf, &qos::reliable(100))?;
    recorder.record::<TFMessage>(tf_static, &qos::commands())?;
    recorder.record::<StringMsg>(robot_description, &qos::commands())?;
    recorder.record::<MarkerArray>(markers, &qos::reliable(10))?;
    Ok(recorder)
}
