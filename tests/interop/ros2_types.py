"""ROS 2 (Jazzy) message types as Cyclone DDS IDL dataclasses, written independently of the Rust
crate `hockey_msgs` from the `.msg` files (msgs/msg/*.msg and the Jazzy standard packages).

Each class carries the exact DDS type name rmw gives the ROS type (`<pkg>::msg::dds_::<Type>_`),
and its fields are in `.msg` order: CDR is positional, so this is what makes the bytes match.
Plain Cyclone defaults (final extensibility, XCDR1 little endian, encapsulation `00 01 00 00`)
are what rmw_cyclonedds_cpp sends for these types.

The `Junk*` types at the end have the DDS type name of a real type and a different, shorter
layout: a sample of one decodes as garbage (or fails to decode) on the receiving side. They are
for the hostile-input tests only.
"""

from dataclasses import dataclass, field

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, float64, int32, sequence, uint8, uint32, uint64


# --- builtin_interfaces, std_msgs ------------------------------------------------------------

@dataclass
class Time(IdlStruct, typename='builtin_interfaces::msg::dds_::Time_'):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Duration(IdlStruct, typename='builtin_interfaces::msg::dds_::Duration_'):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Header(IdlStruct, typename='std_msgs::msg::dds_::Header_'):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ''


@dataclass
class Bool(IdlStruct, typename='std_msgs::msg::dds_::Bool_'):
    data: bool = False


@dataclass
class String(IdlStruct, typename='std_msgs::msg::dds_::String_'):
    data: str = ''


@dataclass
class Clock(IdlStruct, typename='rosgraph_msgs::msg::dds_::Clock_'):
    clock: Time = field(default_factory=Time)


# --- geometry_msgs ---------------------------------------------------------------------------

@dataclass
class Point(IdlStruct, typename='geometry_msgs::msg::dds_::Point_'):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class PointStamped(IdlStruct, typename='geometry_msgs::msg::dds_::PointStamped_'):
    header: Header = field(default_factory=Header)
    point: Point = field(default_factory=Point)


# --- trajectory_msgs, sensor_msgs ------------------------------------------------------------

@dataclass
class JointTrajectoryPoint(IdlStruct, typename='trajectory_msgs::msg::dds_::JointTrajectoryPoint_'):
    positions: sequence[float64] = field(default_factory=list)
    velocities: sequence[float64] = field(default_factory=list)
    accelerations: sequence[float64] = field(default_factory=list)
    effort: sequence[float64] = field(default_factory=list)
    time_from_start: Duration = field(default_factory=Duration)


@dataclass
class JointTrajectory(IdlStruct, typename='trajectory_msgs::msg::dds_::JointTrajectory_'):
    header: Header = field(default_factory=Header)
    joint_names: sequence[str] = field(default_factory=list)
    points: sequence[JointTrajectoryPoint] = field(default_factory=list)


@dataclass
class JointState(IdlStruct, typename='sensor_msgs::msg::dds_::JointState_'):
    header: Header = field(default_factory=Header)
    name: sequence[str] = field(default_factory=list)
    position: sequence[float64] = field(default_factory=list)
    velocity: sequence[float64] = field(default_factory=list)
    effort: sequence[float64] = field(default_factory=list)


@dataclass
class Image(IdlStruct, typename='sensor_msgs::msg::dds_::Image_'):
    header: Header = field(default_factory=Header)
    height: uint32 = 0
    width: uint32 = 0
    encoding: str = ''
    is_bigendian: uint8 = 0
    step: uint32 = 0
    data: sequence[uint8] = field(default_factory=list)


@dataclass
class RegionOfInterest(IdlStruct, typename='sensor_msgs::msg::dds_::RegionOfInterest_'):
    x_offset: uint32 = 0
    y_offset: uint32 = 0
    height: uint32 = 0
    width: uint32 = 0
    do_rectify: bool = False


@dataclass
class CameraInfo(IdlStruct, typename='sensor_msgs::msg::dds_::CameraInfo_'):
    header: Header = field(default_factory=Header)
    height: uint32 = 0
    width: uint32 = 0
    distortion_model: str = ''
    d: sequence[float64] = field(default_factory=list)
    k: array[float64, 9] = field(default_factory=lambda: [0.0] * 9)
    r: array[float64, 9] = field(default_factory=lambda: [0.0] * 9)
    p: array[float64, 12] = field(default_factory=lambda: [0.0] * 12)
    binning_x: uint32 = 0
    binning_y: uint32 = 0
    roi: RegionOfInterest = field(default_factory=RegionOfInterest)


# --- hockey_msgs -----------------------------------------------------------------------------

@dataclass
class PrimitiveParameters(IdlStruct, typename='hockey_msgs::msg::dds_::PrimitiveParameters_'):
    header: Header = field(default_factory=Header)
    episode: uint64 = 0
    step: uint32 = 0
    option: uint32 = 0
    omega: sequence[float64] = field(default_factory=list)
    joint_names: sequence[str] = field(default_factory=list)
    duration: float64 = 0.0


@dataclass
class DecisionRequest(IdlStruct, typename='hockey_msgs::msg::dds_::DecisionRequest_'):
    header: Header = field(default_factory=Header)
    episode: uint64 = 0
    step: uint32 = 0
    state: sequence[float64] = field(default_factory=list)
    episodes_recorded: uint64 = 0


@dataclass
class StrikeResult(IdlStruct, typename='hockey_msgs::msg::dds_::StrikeResult_'):
    header: Header = field(default_factory=Header)
    episode: uint64 = 0
    step: uint32 = 0
    min_distance: float64 = 0.0
    reward: float64 = 0.0
    target_final: Point = field(default_factory=Point)
    control_final: Point = field(default_factory=Point)
    target_in_play: bool = False
    valid: bool = False
    failure_reason: str = ''


@dataclass
class EpisodeResult(IdlStruct, typename='hockey_msgs::msg::dds_::EpisodeResult_'):
    header: Header = field(default_factory=Header)
    episode: uint64 = 0
    seed: uint64 = 0
    strike_rewards: sequence[float64] = field(default_factory=list)
    zone_reward: float64 = 0.0
    reward: float64 = 0.0
    target_initial: Point = field(default_factory=Point)
    target_final: Point = field(default_factory=Point)
    state_dim: uint32 = 0
    states: sequence[float64] = field(default_factory=list)
    omega_dim: uint32 = 0
    omegas: sequence[float64] = field(default_factory=list)
    options: sequence[uint32] = field(default_factory=list)
    valid: bool = False
    failure_reason: str = ''


@dataclass
class ExecutorStatus(IdlStruct, typename='hockey_msgs::msg::dds_::ExecutorStatus_'):
    header: Header = field(default_factory=Header)
    episode: uint64 = 0
    step: uint32 = 0
    status: uint8 = 0
    reason: str = ''


@dataclass
class LearnerStatus(IdlStruct, typename='hockey_msgs::msg::dds_::LearnerStatus_'):
    header: Header = field(default_factory=Header)
    iteration: uint64 = 0
    episodes_seen: uint64 = 0
    samples: uint32 = 0
    mean_reward: float64 = 0.0
    applied: bool = False
    kl: sequence[float64] = field(default_factory=list)
    entropy: sequence[float64] = field(default_factory=list)
    feature_mismatch: float64 = 0.0
    effective_sample_size: sequence[float64] = field(default_factory=list)
    dual_value: float64 = 0.0
    solver_evaluations: uint32 = 0
    solver_ok: bool = False
    message: str = ''
    kappa: sequence[float64] = field(default_factory=list)
    exploration: sequence[float64] = field(default_factory=list)
    eta: sequence[float64] = field(default_factory=list)
    xi: sequence[float64] = field(default_factory=list)


@dataclass
class ResetPuckRequest(IdlStruct, typename='hockey_msgs::srv::dds_::ResetPuck_Request_'):
    sample: bool = False
    x: float64 = 0.0
    y: float64 = 0.0
    seed: uint64 = 0
    episode: uint64 = 0


@dataclass
class ResetPuckResponse(IdlStruct, typename='hockey_msgs::srv::dds_::ResetPuck_Response_'):
    success: bool = False
    message: str = ''
    position: Point = field(default_factory=Point)
    stamp: Time = field(default_factory=Time)


# --- rmw_dds_common (the `ros_discovery_info` topic; Jazzy: Gid is uint8[16]) ------------------

@dataclass
class Gid(IdlStruct, typename='rmw_dds_common::msg::dds_::Gid_'):
    data: array[uint8, 16] = field(default_factory=lambda: [0] * 16)


@dataclass
class NodeEntitiesInfo(IdlStruct, typename='rmw_dds_common::msg::dds_::NodeEntitiesInfo_'):
    node_namespace: str = ''
    node_name: str = ''
    reader_gid_seq: sequence[Gid] = field(default_factory=list)
    writer_gid_seq: sequence[Gid] = field(default_factory=list)


@dataclass
class ParticipantEntitiesInfo(
    IdlStruct, typename='rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_'
):
    gid: Gid = field(default_factory=Gid)
    node_entities_info_seq: sequence[NodeEntitiesInfo] = field(default_factory=list)


# --- hostile: real type names, wrong layouts --------------------------------------------------

@dataclass
class JunkJointTrajectory(IdlStruct, typename='trajectory_msgs::msg::dds_::JointTrajectory_'):
    """A header, then a sequence length of 2^32 - 1 with nothing behind it."""
    header: Header = field(default_factory=Header)
    claimed_length: uint32 = 0xFFFFFFFF


@dataclass
class JunkPrimitiveParameters(IdlStruct, typename='hockey_msgs::msg::dds_::PrimitiveParameters_'):
    """One byte where a header, counters and sequences are expected."""
    junk: uint8 = 0xFF


@dataclass
class JunkJointState(IdlStruct, typename='sensor_msgs::msg::dds_::JointState_'):
    """A string where a header is expected: the stamp reads the string's length and bytes."""
    junk: str = 'not a joint state'


@dataclass
class JunkDecisionRequest(IdlStruct, typename='hockey_msgs::msg::dds_::DecisionRequest_'):
    """A header, then a u64 and a sequence length claiming 2^32 - 1 doubles."""
    header: Header = field(default_factory=Header)
    episode: uint64 = 0
    step: uint32 = 0
    claimed_length: uint32 = 0xFFFFFFFF


@dataclass
class JunkEpisodeResult(IdlStruct, typename='hockey_msgs::msg::dds_::EpisodeResult_'):
    """Only a header."""
    header: Header = field(default_factory=Header)


@dataclass
class JunkBool(IdlStruct, typename='std_msgs::msg::dds_::Bool_'):
    """A u32 where one byte 0/1 is expected (reads as bool 0xFF... or fails)."""
    data: uint32 = 0xDEADBEEF


@dataclass
class JunkPointStamped(IdlStruct, typename='geometry_msgs::msg::dds_::PointStamped_'):
    """A header with no point behind it."""
    header: Header = field(default_factory=Header)
