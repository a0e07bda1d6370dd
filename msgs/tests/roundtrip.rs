//! Properties of every type, 256 proptest cases each (proptest's default, set explicitly):
//!
//! - encode -> decode -> encode gives the same bytes (so decode inverts encode bit for bit, NaN
//!   payloads included) and decoding consumes the whole payload;
//! - arbitrary bytes, with or without a valid encapsulation header, never panic the decoder,
//!   and whatever decodes re-encodes to something that decodes again;
//! - valid payloads with bytes overwritten or cut off never panic the decoder.

use std::fmt::Debug;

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
use hockey_msgs::srv::{ResetPuckRequest, ResetPuckResponse};
use hockey_msgs::std_msgs::{self, ColorRGBA, Header};
use hockey_msgs::std_srvs::{SetBoolRequest, SetBoolResponse, TriggerRequest, TriggerResponse};
use hockey_msgs::tf2_msgs::TFMessage;
use hockey_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use hockey_msgs::visualization_msgs::{Marker, MarkerArray, MeshFile, UVCoordinate};
use hockey_msgs::{RosMessage, cdr};
use proptest::array::{uniform9, uniform12};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

const CASES: u32 = 256;

fn config() -> ProptestConfig {
    ProptestConfig::with_cases(CASES)
}

// ---- properties --------------------------------------------------------------------------

fn round_trip<T: RosMessage + Debug>(message: &T) -> Result<(), TestCaseError> {
    let bytes = cdr::encode(message).unwrap();
    let decoded: T = cdr::decode(&bytes).map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert_eq!(cdr::encode(&decoded).unwrap(), bytes);
    Ok(())
}

fn no_panic<T: RosMessage>(bytes: &[u8]) -> Result<(), TestCaseError> {
    if let Ok(message) = cdr::decode::<T>(bytes) {
        let again = cdr::encode(&message).unwrap();
        prop_assert!(cdr::decode::<T>(&again).is_ok());
    }
    Ok(())
}

fn corrupted<T: RosMessage>(
    message: &T,
    edits: &[(usize, u8)],
    cut: usize,
) -> Result<(), TestCaseError> {
    let mut bytes = cdr::encode(message).unwrap();
    let len = bytes.len();
    for &(at, value) in edits {
        bytes[at % len] = value;
    }
    // The result does not matter: only that there is one.
    let _ = cdr::decode::<T>(&bytes);
    let _ = cdr::decode::<T>(&bytes[..cut % (len + 1)]);
    Ok(())
}

fn payload() -> impl Strategy<Value = Vec<u8>> {
    let body = vec(any::<u8>(), 0..192);
    prop_oneof![
        vec(any::<u8>(), 0..64),
        body.clone()
            .prop_map(|b| [cdr::ENCAPSULATION_CDR_LE.to_vec(), b].concat()),
        body.prop_map(|b| [vec![0, 0, 0, 0], b].concat()),
    ]
}

fn edits() -> impl Strategy<Value = Vec<(usize, u8)>> {
    vec((any::<usize>(), any::<u8>()), 1..4)
}

// ---- strategies --------------------------------------------------------------------------

fn float() -> impl Strategy<Value = f64> {
    any::<f64>()
}

fn floats() -> impl Strategy<Value = Vec<f64>> {
    vec(float(), 0..9)
}

fn text() -> impl Strategy<Value = String> {
    ".{0,11}"
}

fn texts() -> impl Strategy<Value = Vec<String>> {
    vec(text(), 0..5)
}

fn time() -> impl Strategy<Value = Time> {
    (any::<i32>(), any::<u32>()).prop_map(|(sec, nanosec)| Time { sec, nanosec })
}

fn duration() -> impl Strategy<Value = Duration> {
    (any::<i32>(), any::<u32>()).prop_map(|(sec, nanosec)| Duration { sec, nanosec })
}

fn header() -> impl Strategy<Value = Header> {
    (time(), text()).prop_map(|(stamp, frame_id)| Header { stamp, frame_id })
}

fn string() -> impl Strategy<Value = std_msgs::String> {
    text().prop_map(|data| std_msgs::String { data })
}

fn point() -> impl Strategy<Value = Point> {
    (float(), float(), float()).prop_map(|(x, y, z)| Point { x, y, z })
}

fn point_stamped() -> impl Strategy<Value = PointStamped> {
    (header(), point()).prop_map(|(header, point)| PointStamped { header, point })
}

fn quaternion() -> impl Strategy<Value = Quaternion> {
    (float(), float(), float(), float()).prop_map(|(x, y, z, w)| Quaternion { x, y, z, w })
}

fn pose() -> impl Strategy<Value = Pose> {
    (point(), quaternion()).prop_map(|(position, orientation)| Pose {
        position,
        orientation,
    })
}

fn vector3() -> impl Strategy<Value = Vector3> {
    (float(), float(), float()).prop_map(|(x, y, z)| Vector3 { x, y, z })
}

fn trajectory_point() -> impl Strategy<Value = JointTrajectoryPoint> {
    (floats(), floats(), floats(), floats(), duration()).prop_map(
        |(positions, velocities, accelerations, effort, time_from_start)| JointTrajectoryPoint {
            positions,
            velocities,
            accelerations,
            effort,
            time_from_start,
        },
    )
}

fn trajectory() -> impl Strategy<Value = JointTrajectory> {
    (header(), texts(), vec(trajectory_point(), 0..4)).prop_map(|(header, joint_names, points)| {
        JointTrajectory {
            header,
            joint_names,
            points,
        }
    })
}

fn joint_state() -> impl Strategy<Value = JointState> {
    (header(), texts(), floats(), floats(), floats()).prop_map(
        |(header, name, position, velocity, effort)| JointState {
            header,
            name,
            position,
            velocity,
            effort,
        },
    )
}

fn image() -> impl Strategy<Value = Image> {
    let sizes = (any::<u32>(), any::<u32>(), any::<u8>(), any::<u32>());
    (header(), sizes, text(), vec(any::<u8>(), 0..64)).prop_map(
        |(header, (height, width, is_bigendian, step), encoding, data)| Image {
            header,
            height,
            width,
            encoding,
            is_bigendian,
            step,
            data,
        },
    )
}

fn region_of_interest() -> impl Strategy<Value = RegionOfInterest> {
    let offsets = (any::<u32>(), any::<u32>(), any::<u32>(), any::<u32>());
    (offsets, any::<bool>()).prop_map(|((x_offset, y_offset, height, width), do_rectify)| {
        RegionOfInterest {
            x_offset,
            y_offset,
            height,
            width,
            do_rectify,
        }
    })
}

fn camera_info() -> impl Strategy<Value = CameraInfo> {
    let matrices = (uniform9(float()), uniform9(float()), uniform12(float()));
    let sizes = (any::<u32>(), any::<u32>(), any::<u32>(), any::<u32>());
    (
        header(),
        sizes,
        text(),
        floats(),
        matrices,
        region_of_interest(),
    )
        .prop_map(
            |(
                header,
                (height, width, binning_x, binning_y),
                distortion_model,
                d,
                (k, r, p),
                roi,
            )| {
                CameraInfo {
                    header,
                    height,
                    width,
                    distortion_model,
                    d,
                    k,
                    r,
                    p,
                    binning_x,
                    binning_y,
                    roi,
                }
            },
        )
}

fn clock() -> impl Strategy<Value = Clock> {
    time().prop_map(|clock| Clock { clock })
}

fn trigger_request() -> impl Strategy<Value = TriggerRequest> {
    any::<u8>().prop_map(|member| TriggerRequest {
        structure_needs_at_least_one_member: member,
    })
}

fn trigger_response() -> impl Strategy<Value = TriggerResponse> {
    (any::<bool>(), text()).prop_map(|(success, message)| TriggerResponse { success, message })
}

fn set_bool_request() -> impl Strategy<Value = SetBoolRequest> {
    any::<bool>().prop_map(|data| SetBoolRequest { data })
}

fn set_bool_response() -> impl Strategy<Value = SetBoolResponse> {
    (any::<bool>(), text()).prop_map(|(success, message)| SetBoolResponse { success, message })
}

fn primitive_parameters() -> impl Strategy<Value = PrimitiveParameters> {
    let ids = (any::<u64>(), any::<u32>(), any::<u32>());
    (header(), ids, floats(), texts(), float()).prop_map(
        |(header, (episode, step, option), omega, joint_names, duration)| PrimitiveParameters {
            header,
            episode,
            step,
            option,
            omega,
            joint_names,
            duration,
        },
    )
}

fn strike_result() -> impl Strategy<Value = StrikeResult> {
    let ids = (any::<u64>(), any::<u32>());
    let outcome = (any::<bool>(), any::<bool>(), text());
    (header(), ids, float(), float(), point(), point(), outcome).prop_map(
        |(header, (episode, step), min_distance, reward, target_final, control_final, outcome)| {
            StrikeResult {
                header,
                episode,
                step,
                min_distance,
                reward,
                target_final,
                control_final,
                target_in_play: outcome.0,
                valid: outcome.1,
                failure_reason: outcome.2,
            }
        },
    )
}

fn episode_result() -> impl Strategy<Value = EpisodeResult> {
    let ids = (any::<u64>(), any::<u64>());
    let rewards = (floats(), float(), float());
    let targets = (point(), point());
    let arrays = (
        any::<u32>(),
        floats(),
        any::<u32>(),
        floats(),
        vec(any::<u32>(), 0..5),
    );
    let outcome = (any::<bool>(), text());
    (header(), ids, rewards, targets, arrays, outcome).prop_map(
        |(header, (episode, seed), rewards, targets, arrays, outcome)| EpisodeResult {
            header,
            episode,
            seed,
            strike_rewards: rewards.0,
            zone_reward: rewards.1,
            reward: rewards.2,
            target_initial: targets.0,
            target_final: targets.1,
            state_dim: arrays.0,
            states: arrays.1,
            omega_dim: arrays.2,
            omegas: arrays.3,
            options: arrays.4,
            valid: outcome.0,
            failure_reason: outcome.1,
        },
    )
}

fn learner_status() -> impl Strategy<Value = LearnerStatus> {
    let counts = (
        any::<u64>(),
        any::<u64>(),
        any::<u32>(),
        float(),
        any::<bool>(),
    );
    let health = (floats(), floats(), float(), floats(), float());
    let solver = (any::<u32>(), any::<bool>(), text());
    let multipliers = (floats(), floats(), floats(), floats());
    (header(), counts, health, solver, multipliers).prop_map(
        |(header, counts, health, solver, multipliers)| LearnerStatus {
            header,
            iteration: counts.0,
            episodes_seen: counts.1,
            samples: counts.2,
            mean_reward: counts.3,
            applied: counts.4,
            kl: health.0,
            entropy: health.1,
            feature_mismatch: health.2,
            effective_sample_size: health.3,
            dual_value: health.4,
            solver_evaluations: solver.0,
            solver_ok: solver.1,
            message: solver.2,
            kappa: multipliers.0,
            exploration: multipliers.1,
            eta: multipliers.2,
            xi: multipliers.3,
        },
    )
}

fn executor_status() -> impl Strategy<Value = ExecutorStatus> {
    (header(), any::<u64>(), any::<u32>(), any::<u8>(), text()).prop_map(
        |(header, episode, step, status, reason)| ExecutorStatus {
            header,
            episode,
            step,
            status,
            reason,
        },
    )
}

fn decision_request() -> impl Strategy<Value = DecisionRequest> {
    (header(), any::<u64>(), any::<u32>(), floats(), any::<u64>()).prop_map(
        |(header, episode, step, state, episodes_recorded)| DecisionRequest {
            header,
            episode,
            step,
            state,
            episodes_recorded,
        },
    )
}

fn reset_puck_request() -> impl Strategy<Value = ResetPuckRequest> {
    (any::<bool>(), float(), float(), any::<u64>(), any::<u64>()).prop_map(
        |(sample, x, y, seed, episode)| ResetPuckRequest {
            sample,
            x,
            y,
            seed,
            episode,
        },
    )
}

fn reset_puck_response() -> impl Strategy<Value = ResetPuckResponse> {
    (any::<bool>(), text(), point(), time()).prop_map(|(success, message, position, stamp)| {
        ResetPuckResponse {
            success,
            message,
            position,
            stamp,
        }
    })
}

fn color() -> impl Strategy<Value = ColorRGBA> {
    (any::<f32>(), any::<f32>(), any::<f32>(), any::<f32>()).prop_map(|(r, g, b, a)| ColorRGBA {
        r,
        g,
        b,
        a,
    })
}

fn transform() -> impl Strategy<Value = Transform> {
    (vector3(), quaternion()).prop_map(|(translation, rotation)| Transform {
        translation,
        rotation,
    })
}

fn transform_stamped() -> impl Strategy<Value = TransformStamped> {
    (header(), text(), transform()).prop_map(|(header, child_frame_id, transform)| {
        TransformStamped {
            header,
            child_frame_id,
            transform,
        }
    })
}

fn tf_message() -> impl Strategy<Value = TFMessage> {
    vec(transform_stamped(), 0..4).prop_map(|transforms| TFMessage { transforms })
}

fn compressed_image() -> impl Strategy<Value = CompressedImage> {
    (header(), text(), vec(any::<u8>(), 0..16)).prop_map(|(header, format, data)| CompressedImage {
        header,
        format,
        data,
    })
}

fn uv_coordinate() -> impl Strategy<Value = UVCoordinate> {
    (any::<f32>(), any::<f32>()).prop_map(|(u, v)| UVCoordinate { u, v })
}

fn mesh_file() -> impl Strategy<Value = MeshFile> {
    (text(), vec(any::<u8>(), 0..16)).prop_map(|(filename, data)| MeshFile { filename, data })
}

fn marker() -> impl Strategy<Value = Marker> {
    let identity = (header(), text(), any::<i32>(), any::<i32>(), any::<i32>());
    let shape = (pose(), vector3(), color(), duration(), any::<bool>());
    let vertices = (vec(point(), 0..4), vec(color(), 0..3));
    let texture = (text(), compressed_image(), vec(uv_coordinate(), 0..3));
    let rest = (text(), text(), mesh_file(), any::<bool>());
    (identity, shape, vertices, texture, rest).prop_map(
        |(identity, shape, vertices, texture, rest)| Marker {
            header: identity.0,
            ns: identity.1,
            id: identity.2,
            type_: identity.3,
            action: identity.4,
            pose: shape.0,
            scale: shape.1,
            color: shape.2,
            lifetime: shape.3,
            frame_locked: shape.4,
            points: vertices.0,
            colors: vertices.1,
            texture_resource: texture.0,
            texture: texture.1,
            uv_coordinates: texture.2,
            text: rest.0,
            mesh_resource: rest.1,
            mesh_file: rest.2,
            mesh_use_embedded_materials: rest.3,
        },
    )
}

fn marker_array() -> impl Strategy<Value = MarkerArray> {
    vec(marker(), 0..3).prop_map(|markers| MarkerArray { markers })
}

// ---- one module of three properties per type ---------------------------------------------

macro_rules! properties {
    ($($module:ident: $ty:ty = $strategy:expr;)*) => {$(
        mod $module {
            use super::*;

            proptest! {
                #![proptest_config(config())]

                #[test]
                fn encode_decode_round_trips(message in $strategy) {
                    round_trip::<$ty>(&message)?;
                }

                #[test]
                fn arbitrary_bytes_do_not_panic(bytes in payload()) {
                    no_panic::<$ty>(&bytes)?;
                }

                #[test]
                fn corrupted_payloads_do_not_panic(
                    message in $strategy,
                    edits in edits(),
                    cut in any::<usize>(),
                ) {
                    corrupted::<$ty>(&message, &edits, cut)?;
                }
            }
        }
    )*};
}

properties! {
    time: Time = time();
    duration: Duration = duration();
    header: Header = header();
    string: std_msgs::String = string();
    point: Point = point();
    point_stamped: PointStamped = point_stamped();
    quaternion: Quaternion = quaternion();
    pose: Pose = pose();
    vector3: Vector3 = vector3();
    joint_trajectory_point: JointTrajectoryPoint = trajectory_point();
    joint_trajectory: JointTrajectory = trajectory();
    joint_state: JointState = joint_state();
    image: Image = image();
    region_of_interest: RegionOfInterest = region_of_interest();
    camera_info: CameraInfo = camera_info();
    clock: Clock = clock();
    trigger_request: TriggerRequest = trigger_request();
    trigger_response: TriggerResponse = trigger_response();
    set_bool_request: SetBoolRequest = set_bool_request();
    set_bool_response: SetBoolResponse = set_bool_response();
    primitive_parameters: PrimitiveParameters = primitive_parameters();
    strike_result: StrikeResult = strike_result();
    decision_request: DecisionRequest = decision_request();
    episode_result: EpisodeResult = episode_result();
    learner_status: LearnerStatus = learner_status();
    executor_status: ExecutorStatus = executor_status();
    reset_puck_request: ResetPuckRequest = reset_puck_request();
    reset_puck_response: ResetPuckResponse = reset_puck_response();
    color_rgba: ColorRGBA = color();
    transform: Transform = transform();
    transform_stamped: TransformStamped = transform_stamped();
    tf_message: TFMessage = tf_message();
    compressed_image: CompressedImage = compressed_image();
    uv_coordinate: UVCoordinate = uv_coordinate();
    mesh_file: MeshFile = mesh_file();
    marker: Marker = marker();
    marker_array: MarkerArray = marker_array();
}
