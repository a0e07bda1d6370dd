//! Golden bytes from an independent serialiser: every type against the fixtures that
//! `fixtures/generate.py` made with rosbags' ROS 2 Jazzy typestore (see `fixtures/README.md`).
//!
//! Per type: the RIHS01 hash and the `ros2msg` definition equal rosbags' (definitions compared
//! without comments and blank lines), and every case in `fixtures/types.json` builds into the
//! Rust struct (field names must match the `.msg`: unknown or missing keys fail), encodes to
//! exactly the bytes of `fixtures/cdr/<Type>.<case>.cdr` and decodes back to an equal struct.

use std::collections::BTreeSet;
use std::fmt::Debug;
use std::path::PathBuf;
use std::sync::OnceLock;

use hockey_msgs::builtin_interfaces::{Duration, Time};
use hockey_msgs::geometry_msgs::{
    Point, PointStamped, Pose, Quaternion, Transform, TransformStamped, Vector3,
};
use hockey_msgs::msg::{
    DecisionRequest, EpisodeResult, ExecutorStatus, LearnerStatus, PrimitiveParameters,
    StrikeResult,
};
use hockey_msgs::rosgraph_msgs::Clock;
use hockey_msgs::sensor_msgs::{CameraInfo, CompressedImage, Image, JointState, RegionOfInterest};
use hockey_msgs::srv::{ResetPuck, ResetPuckRequest, ResetPuckResponse};
use hockey_msgs::std_msgs::{self, ColorRGBA, Header};
use hockey_msgs::std_srvs::{
    SetBool, SetBoolRequest, SetBoolResponse, Trigger, TriggerRequest, TriggerResponse,
};
use hockey_msgs::tf2_msgs::TFMessage;
use hockey_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use hockey_msgs::visualization_msgs::{Marker, MarkerArray, MeshFile, UVCoordinate};
use hockey_msgs::{RosMessage, RosService, Validate, cdr};
use serde_json::{Map, Value};

fn fixtures_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures")
}

/// `fixtures/types.json`: ROS type -> { rihs01, definition, cases: { name: value } }.
fn fixtures() -> &'static Map<String, Value> {
    static TYPES: OnceLock<Map<String, Value>> = OnceLock::new();
    TYPES.get_or_init(|| {
        let text = std::fs::read_to_string(fixtures_dir().join("types.json")).unwrap();
        serde_json::from_str(&text).unwrap()
    })
}

fn entry(ros_type: &str) -> &'static Value {
    fixtures()
        .get(ros_type)
        .unwrap_or_else(|| panic!("{ros_type} has no fixtures: add it to generate.py"))
}

/// The lines that matter to a parser: comments and trailing blanks cut, empty lines dropped.
fn significant_lines(definition: &str) -> Vec<&str> {
    definition
        .lines()
        .map(|line| line.split('#').next().unwrap_or_default().trim_end())
        .filter(|line| !line.is_empty())
        .collect()
}

/// The cases of `T` as (name, value, golden bytes).
fn cases<T: RosMessage>() -> Vec<(String, T, Vec<u8>)> {
    let cases = entry(T::ROS_TYPE)["cases"].as_object().unwrap();
    assert!(!cases.is_empty(), "{}: no cases", T::ROS_TYPE);
    cases
        .iter()
        .map(|(case, value)| {
            let message = serde_json::from_value(value.clone())
                .unwrap_or_else(|e| panic!("{} {case}: {e}", T::ROS_TYPE));
            let path = fixtures_dir()
                .join("cdr")
                .join(format!("{}.{case}.cdr", T::NAME));
            let golden = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            (case.clone(), message, golden)
        })
        .collect()
}

/// Where `a` and `b` first differ, if they do.
fn first_difference(a: &[u8], b: &[u8]) -> Option<usize> {
    let common = a.iter().zip(b).position(|(x, y)| x != y);
    common.or((a.len() != b.len()).then(|| a.len().min(b.len())))
}

fn check<T: RosMessage + PartialEq + Debug>() {
    let entry = entry(T::ROS_TYPE);
    assert_eq!(
        T::TYPE_HASH,
        entry["rihs01"],
        "{}: the RIHS01 literal is stale",
        T::ROS_TYPE
    );
    assert!(T::MSG_TEXT.is_empty() || T::MSG_TEXT.ends_with('\n'));
    let expected = entry["definition"].as_str().unwrap();
    assert_eq!(
        significant_lines(&T::definition()),
        significant_lines(expected),
        "{}: definition",
        T::ROS_TYPE
    );
    for (case, message, golden) in cases::<T>() {
        let encoded = cdr::encode(&message).unwrap();
        if let Some(offset) = first_difference(&encoded, &golden) {
            panic!(
                "{} {case}: encoded bytes differ from offset {offset} (lengths {} and {})",
                T::ROS_TYPE,
                encoded.len(),
                golden.len()
            );
        }
        let decoded: T = cdr::decode(&golden).unwrap();
        assert_eq!(decoded, message, "{} {case}: decoded value", T::ROS_TYPE);
    }
}

macro_rules! golden {
    ($($test:ident: $ty:ty,)*) => {
        $(
            #[test]
            fn $test() {
                check::<$ty>();
            }
        )*

        #[test]
        fn every_fixture_type_is_checked() {
            let checked: BTreeSet<&str> = [$(<$ty as RosMessage>::ROS_TYPE),*].into();
            let fixtures: BTreeSet<&str> = fixtures().keys().map(String::as_str).collect();
            assert_eq!(checked, fixtures);
        }
    };
}

golden! {
    time: Time,
    duration: Duration,
    header: Header,
    string: std_msgs::String,
    point: Point,
    point_stamped: PointStamped,
    quaternion: Quaternion,
    pose: Pose,
    vector3: Vector3,
    joint_trajectory_point: JointTrajectoryPoint,
    joint_trajectory: JointTrajectory,
    joint_state: JointState,
    image: Image,
    region_of_interest: RegionOfInterest,
    camera_info: CameraInfo,
    clock: Clock,
    trigger_request: TriggerRequest,
    trigger_response: TriggerResponse,
    set_bool_request: SetBoolRequest,
    set_bool_response: SetBoolResponse,
    primitive_parameters: PrimitiveParameters,
    strike_result: StrikeResult,
    decision_request: DecisionRequest,
    episode_result: EpisodeResult,
    learner_status: LearnerStatus,
    executor_status: ExecutorStatus,
    reset_puck_request: ResetPuckRequest,
    reset_puck_response: ResetPuckResponse,
    color_rgba: ColorRGBA,
    transform: Transform,
    transform_stamped: TransformStamped,
    tf_message: TFMessage,
    compressed_image: CompressedImage,
    uv_coordinate: UVCoordinate,
    mesh_file: MeshFile,
    marker: Marker,
    marker_array: MarkerArray,
}

#[test]
fn every_cdr_file_is_a_case() {
    let expected: BTreeSet<String> = fixtures()
        .iter()
        .flat_map(|(ros_type, entry)| {
            let name = ros_type.rsplit('/').next().unwrap().to_owned();
            let cases = entry["cases"].as_object().unwrap().keys();
            cases.map(move |case| format!("{name}.{case}.cdr"))
        })
        .collect();
    let found: BTreeSet<String> = std::fs::read_dir(fixtures_dir().join("cdr"))
        .unwrap()
        .map(|file| file.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(found, expected);
}

#[test]
fn names_follow_the_ros_and_dds_conventions() {
    assert_eq!(JointTrajectory::PACKAGE, "trajectory_msgs");
    assert_eq!(JointTrajectory::NAME, "JointTrajectory");
    assert_eq!(
        JointTrajectory::ROS_TYPE,
        "trajectory_msgs/msg/JointTrajectory"
    );
    assert_eq!(
        JointTrajectory::DDS_TYPE,
        "trajectory_msgs::msg::dds_::JointTrajectory_"
    );
    assert_eq!(TriggerRequest::NAME, "Trigger_Request");
    assert_eq!(
        TriggerRequest::DDS_TYPE,
        "std_srvs::srv::dds_::Trigger_Request_"
    );
    assert_eq!(
        ResetPuckResponse::DDS_TYPE,
        "hockey_msgs::srv::dds_::ResetPuck_Response_"
    );
    assert_eq!(
        (Trigger::PACKAGE, Trigger::NAME, Trigger::ROS_TYPE),
        ("std_srvs", "Trigger", "std_srvs/srv/Trigger")
    );
    assert_eq!(SetBool::ROS_TYPE, "std_srvs/srv/SetBool");
    assert_eq!(ResetPuck::ROS_TYPE, "hockey_msgs/srv/ResetPuck");
    assert_eq!(
        <ResetPuck as RosService>::Request::ROS_TYPE,
        "hockey_msgs/srv/ResetPuck_Request"
    );
}

#[test]
fn custom_definitions_are_the_msg_files_verbatim() {
    let text = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("msg/PrimitiveParameters.msg"),
    )
    .unwrap();
    let definition = PrimitiveParameters::definition();
    assert!(
        definition.starts_with(&text),
        "comments kept, as rosbag2 records"
    );
    assert!(definition.contains("\nMSG: std_msgs/Header\n"));
}

fn validity<T: RosMessage + Validate>() -> Vec<(String, bool)> {
    cases::<T>()
        .into_iter()
        .map(|(case, message, _)| (case, message.validate().is_ok()))
        .collect()
}

#[test]
fn fixtures_of_validated_types_pass_validation() {
    let all_valid = |cases: Vec<(String, bool)>| cases.iter().all(|(_, ok)| *ok);
    assert!(all_valid(validity::<PointStamped>()));
    assert!(all_valid(validity::<JointState>()));
    assert!(all_valid(validity::<Image>()));
    assert!(all_valid(validity::<CameraInfo>()));
    assert!(all_valid(validity::<PrimitiveParameters>()));
    assert!(all_valid(validity::<StrikeResult>()));
    assert!(all_valid(validity::<EpisodeResult>()));
    assert!(all_valid(validity::<ExecutorStatus>()));
    assert!(all_valid(validity::<ResetPuckRequest>()));
    assert!(all_valid(validity::<TFMessage>()));
    // The empty trajectory has no joint names.
    assert_eq!(
        validity::<JointTrajectory>(),
        [("empty".to_owned(), false), ("typical".to_owned(), true)]
    );
}
