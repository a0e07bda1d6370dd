//! Conversions between the hockey world's types and the ROS 2 messages the `simulator` node
//! exchanges (pure, no DDS): `trajectory_msgs/JointTrajectory` in; `sensor_msgs/JointState`,
//! `geometry_msgs/PointStamped`, `hockey_msgs/StrikeResult` and the depth camera's
//! `sensor_msgs/Image` + `CameraInfo` out. Every position is in [`WORLD_FRAME_ID`].
//!
//! Times: a trajectory's `time_from_start` becomes seconds through [`time_from_start_s`] only,
//! so the in-process path (which rounds its times to whole nanoseconds as the wire does) gets
//! bit-identical trajectories; simulation time is kept in whole nanoseconds ([`stamp`]).

use hockey_msgs::Validate;
use hockey_msgs::builtin_interfaces::{Duration, Time};
use hockey_msgs::geometry_msgs::{Point, PointStamped};
use hockey_msgs::msg::StrikeResult;
use hockey_msgs::sensor_msgs::{CameraInfo, Image, JointState};
use hockey_msgs::std_msgs::Header;
use hockey_msgs::trajectory_msgs::JointTrajectory;
use robot_model::CameraIntrinsics;
use robot_model::kinematics::{JointVector, RobotModel};
use robot_model::reward::strike_reward;
use robot_model::trajectory::ArmTrajectory;

use crate::config::PuckConfig;
use crate::error::SimError;
use crate::world::SimulatedStrike;

/// Frame of every position the simulator publishes: z up, the robot base at the origin.
pub const WORLD_FRAME_ID: &str = "world";

/// The one conversion of a `time_from_start` to seconds, `sec + nanosec * 1e-9` in f64
/// ([`Duration::as_secs_f64`]). Any path that must reproduce a DDS strike bit for bit converts
/// with this function.
pub fn time_from_start_s(time: Duration) -> f64 {
    time.as_secs_f64()
}

/// Simulation time (ns since the simulator started) as a ROS time; saturates at the largest
/// `Time` (after 68 years of simulated time) instead of wrapping.
pub fn stamp(nanos: u64) -> Time {
    i64::try_from(nanos)
        .ok()
        .and_then(Time::from_nanos)
        .unwrap_or(Time {
            sec: i32::MAX,
            nanosec: 999_999_999,
        })
}

fn header(stamp: Time) -> Header {
    Header {
        stamp,
        frame_id: WORLD_FRAME_ID.to_owned(),
    }
}

/// Validates a received trajectory and brings it into the robot's joint order.
///
/// `joint_names` may list the joints in any order but must name all of the robot's joints and
/// no others. Velocities are used when every point gives them (then the motion is cubic Hermite
/// between points), ignored when none does; accelerations and efforts are ignored. The header
/// stamp is ignored: a trajectory starts when it is executed. An empty trajectory (ros2_control's
/// "stop") is an error here, since the simulator runs each trajectory as one strike.
pub fn trajectory_from_msg(
    msg: &JointTrajectory,
    robot: &RobotModel,
) -> Result<ArmTrajectory, SimError> {
    msg.validate()?;
    let unknown: Vec<String> = msg
        .joint_names
        .iter()
        .filter(|name| !robot.joint_names().any(|joint| joint == name.as_str()))
        .cloned()
        .collect();
    if !unknown.is_empty() {
        return Err(SimError::UnknownJoints {
            names: unknown,
            known: robot.joint_names().map(str::to_owned).collect(),
        });
    }
    // Validation made the names distinct, so every robot joint found has one column.
    let columns: Vec<Option<usize>> = robot
        .joint_names()
        .map(|name| msg.joint_names.iter().position(|given| given == name))
        .collect();
    if columns.contains(&None) {
        let missing = robot
            .joint_names()
            .zip(&columns)
            .filter(|(_, column)| column.is_none())
            .map(|(name, _)| name.to_owned())
            .collect();
        return Err(SimError::MissingJoints {
            names: missing,
            expected: columns.len(),
        });
    }
    let columns: Vec<usize> = columns.into_iter().flatten().collect();
    // The robot has JOINT_COUNT joints, each named once, so every point has a value per column.
    let reorder = |values: &[f64]| -> JointVector { std::array::from_fn(|j| values[columns[j]]) };

    let with_velocities = msg.points.iter().position(|p| !p.velocities.is_empty());
    let velocities = match with_velocities {
        None => None,
        Some(first) => {
            if let Some(point) = msg.points.iter().position(|p| p.velocities.is_empty()) {
                return Err(SimError::PartialVelocities { point, first });
            }
            Some(
                msg.points
                    .iter()
                    .map(|p| reorder(&p.velocities))
                    .collect::<Vec<_>>(),
            )
        }
    };
    let times = msg
        .points
        .iter()
        .map(|p| time_from_start_s(p.time_from_start))
        .collect();
    let positions: Vec<JointVector> = msg.points.iter().map(|p| reorder(&p.positions)).collect();
    ArmTrajectory::from_joint_vectors(times, &positions, velocities.as_deref())
        .map_err(SimError::from)
}

/// A trajectory as the arm topic carries it, joints in URDF order, each time rounded to the
/// nearest nanosecond as a DMP executor sends it: robot_model's one conversion
/// ([`ArmTrajectory::to_msg`]). Every time of a [`ArmTrajectory`] fits the message: its
/// constructor applies the one rule for times ([`robot_model::trajectory::time_from_start`]).
pub fn trajectory_to_msg(trajectory: &ArmTrajectory, robot: &RobotModel) -> JointTrajectory {
    trajectory.to_msg(robot.joint_names().map(str::to_owned).collect())
}

/// The arm's joint state (URDF joint order), positions in rad and velocities in rad/s.
pub fn joint_state(
    robot: &RobotModel,
    stamp: Time,
    positions: &JointVector,
    velocities: &JointVector,
) -> JointState {
    JointState {
        header: Header {
            stamp,
            frame_id: String::new(),
        },
        name: robot.joint_names().map(str::to_owned).collect(),
        position: positions.to_vec(),
        velocity: velocities.to_vec(),
        effort: Vec::new(),
    }
}

/// A puck's centre: on the floor at `xy_m`, z = half the puck's height.
pub fn puck_point(xy_m: [f64; 2], puck: &PuckConfig) -> Point {
    Point {
        x: xy_m[0],
        y: xy_m[1],
        z: puck.height_m / 2.0,
    }
}

/// A puck's centre, stamped, in [`WORLD_FRAME_ID`].
pub fn puck_stamped(stamp: Time, xy_m: [f64; 2], puck: &PuckConfig) -> PointStamped {
    PointStamped {
        header: header(stamp),
        point: puck_point(xy_m, puck),
    }
}

/// Which strike a result belongs to: the episode of the last reset and the strike's 0-based
/// index since it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StrikeLabel {
    /// Episode counter of the last `ResetPuck`.
    pub episode: u64,
    /// Strikes since that reset, before this one.
    pub step: u32,
}

/// The message of a strike that ran: `min_distance` is the smallest surface gap, `reward`
/// [`strike_reward`] of it; `target_in_play` is the world's after the strike.
pub fn strike_result_msg(
    result: &SimulatedStrike,
    label: StrikeLabel,
    stamp: Time,
    target_in_play: bool,
    puck: &PuckConfig,
) -> StrikeResult {
    StrikeResult {
        header: header(stamp),
        episode: label.episode,
        step: label.step,
        min_distance: result.min_distance_m,
        reward: strike_reward(result.min_distance_m),
        target_final: puck_point(result.target_final_xy_m, puck),
        control_final: puck_point(result.control_final_xy_m, puck),
        target_in_play,
        valid: true,
        failure_reason: String::new(),
    }
}

/// Where the pucks are when a failed strike is reported (nothing moved).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PucksAtRest {
    /// Target puck centre, m.
    pub target_xy_m: [f64; 2],
    /// Control puck centre, m.
    pub control_xy_m: [f64; 2],
    /// Whether the target puck is in play.
    pub target_in_play: bool,
}

/// The message of a strike that did not run: `valid` false with the reason; distances and
/// reward 0, the pucks where they rest.
pub fn failed_strike_msg(
    reason: &SimError,
    label: StrikeLabel,
    stamp: Time,
    pucks: PucksAtRest,
    puck: &PuckConfig,
) -> StrikeResult {
    StrikeResult {
        header: header(stamp),
        episode: label.episode,
        step: label.step,
        min_distance: 0.0,
        reward: 0.0,
        target_final: puck_point(pucks.target_xy_m, puck),
        control_final: puck_point(pucks.control_xy_m, puck),
        target_in_play: pucks.target_in_play,
        valid: false,
        failure_reason: reason.to_string(),
    }
}

/// The depth camera's calibration as `sensor_msgs/CameraInfo` (plumb-bob, no distortion).
pub fn camera_info_msg(info: &CameraIntrinsics, stamp: Time) -> CameraInfo {
    CameraInfo {
        header: Header {
            stamp,
            frame_id: info.frame_id.clone(),
        },
        height: info.height,
        width: info.width,
        distortion_model: "plumb_bob".to_owned(),
        d: info.d.to_vec(),
        k: info.k,
        r: info.r,
        p: info.p,
        ..CameraInfo::default()
    }
}

/// A 16UC1 depth frame (millimetres, 0 = no reading, little endian) as the Kinect driver
/// publishes it.
pub fn depth_image_msg(info: &CameraIntrinsics, millimetres: &[u16], stamp: Time) -> Image {
    Image {
        header: Header {
            stamp,
            frame_id: info.frame_id.clone(),
        },
        height: info.height,
        width: info.width,
        encoding: "16UC1".to_owned(),
        is_bigendian: 0,
        step: info.width * 2,
        data: millimetres.iter().flat_map(|d| d.to_le_bytes()).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use robot_model::Demonstration;
    use robot_model::ModelError;
    use robot_model::assets::{DEMONSTRATION, URDF};
    use robot_model::camera::OPTICAL_FRAME_ID;
    use robot_model::kinematics::{DEFAULT_STICK_LINK, JOINT_COUNT};

    use crate::assets::SIMULATOR_PARAMS;
    use crate::config::SimulatorConfig;
    use crate::world::{PuckEnd, PuckSample, StrikeEnd};

    fn robot() -> RobotModel {
        RobotModel::from_urdf_str(URDF, DEFAULT_STICK_LINK).expect("the URDF loads")
    }

    fn puck() -> PuckConfig {
        SimulatorConfig::from_ros_yaml(SIMULATOR_PARAMS)
            .expect("the params parse")
            .puck
    }

    fn demonstration_msg() -> JointTrajectory {
        let demonstration =
            Demonstration::from_csv_str(DEMONSTRATION).expect("the demonstration parses");
        trajectory_to_msg(demonstration.trajectory(), &robot())
    }

    #[test]
    fn a_demonstration_round_trips_to_the_nanosecond() {
        let demonstration = Demonstration::from_csv_str(DEMONSTRATION).unwrap();
        let msg = demonstration_msg();
        let back = trajectory_from_msg(&msg, &robot()).unwrap();
        assert_eq!(back.positions(), demonstration.trajectory().positions());
        assert!(back.velocities().is_none());
        for (a, b) in back.times().iter().zip(demonstration.trajectory().times()) {
            assert!((a - b).abs() <= 0.5e-9, "{a} vs {b}");
        }
        // The time conversion is the documented formula, bit for bit.
        let time = Duration {
            sec: 2,
            nanosec: 123_456_789,
        };
        assert_eq!(time_from_start_s(time), 2.0 + 123_456_789.0 * 1e-9);
    }

    #[test]
    fn joints_may_come_in_any_order() {
        let msg = demonstration_msg();
        let expected = trajectory_from_msg(&msg, &robot()).unwrap();
        let mut shuffled = msg.clone();
        shuffled.joint_names.reverse();
        for point in &mut shuffled.points {
            point.positions.reverse();
            point.velocities = vec![0.5; JOINT_COUNT];
            point.velocities[0] = 0.25; // the last joint's, after the reversal
        }
        let back = trajectory_from_msg(&shuffled, &robot()).unwrap();
        assert_eq!(back.positions(), expected.positions());
        let velocities = back.velocities().expect("velocities given");
        assert_eq!(velocities[0][JOINT_COUNT - 1], 0.25);
        assert_eq!(velocities[0][0], 0.5);
    }

    #[test]
    fn bad_messages_are_errors_that_name_the_problem() {
        let robot = robot();
        let good = demonstration_msg();
        let error = |msg: &JointTrajectory| trajectory_from_msg(msg, &robot).unwrap_err();

        let mut unknown = good.clone();
        unknown.joint_names[2] = "elbow".into();
        let e = error(&unknown);
        assert!(matches!(&e, SimError::UnknownJoints { names, .. } if names == &["elbow"]));
        assert!(e.to_string().contains("elbow"), "{e}");

        let mut missing = good.clone();
        missing.joint_names.pop();
        for point in &mut missing.points {
            point.positions.pop();
        }
        let e = error(&missing);
        assert!(
            matches!(&e, SimError::MissingJoints { names, .. } if names == &["lwr_joint_7"]),
            "{e}"
        );

        let mut nan = good.clone();
        nan.points[3].positions[1] = f64::NAN;
        assert!(
            error(&nan)
                .to_string()
                .contains("points[3].positions[1] is not finite"),
        );

        let mut short = good.clone();
        short.points[2].velocities = vec![0.0; 3];
        assert!(error(&short).to_string().contains("points[2].velocities"));

        let mut backwards = good.clone();
        backwards.points[5].time_from_start = backwards.points[4].time_from_start;
        assert!(
            error(&backwards)
                .to_string()
                .contains("points[5].time_from_start is not later")
        );

        let mut unnormalised = good.clone();
        unnormalised.points[0].time_from_start.nanosec = 1_000_000_000;
        assert!(
            error(&unnormalised)
                .to_string()
                .contains("points[0].time_from_start")
        );

        let mut partial = good.clone();
        partial.points[1].velocities = vec![0.0; JOINT_COUNT];
        assert!(matches!(
            error(&partial),
            SimError::PartialVelocities { point: 0, first: 1 }
        ));

        let empty = JointTrajectory {
            points: Vec::new(),
            ..good
        };
        assert!(matches!(
            error(&empty),
            SimError::Model(ModelError::EmptyTrajectory)
        ));
    }

    #[test]
    fn outgoing_messages_carry_frame_stamp_and_half_height() {
        let puck = puck();
        let t = stamp(1_500_000_000);
        assert_eq!(
            t,
            Time {
                sec: 1,
                nanosec: 500_000_000
            }
        );
        assert_eq!(stamp(u64::MAX).sec, i32::MAX);
        let point = puck_stamped(t, [1.2, -0.1], &puck);
        assert_eq!(point.header.frame_id, WORLD_FRAME_ID);
        assert_eq!(point.header.stamp, t);
        assert_eq!(
            point.point,
            Point {
                x: 1.2,
                y: -0.1,
                z: puck.height_m / 2.0
            }
        );

        let robot = robot();
        let state = joint_state(&robot, t, &[0.1; JOINT_COUNT], &[0.0; JOINT_COUNT]);
        assert_eq!(state.name[0], "lwr_joint_1");
        assert_eq!(state.position, vec![0.1; JOINT_COUNT]);
        assert_eq!(state.velocity, vec![0.0; JOINT_COUNT]);
        assert_eq!(state.validate(), Ok(()));

        let info = CameraIntrinsics::kinect_v1();
        let info_msg = camera_info_msg(&info, t);
        assert_eq!(info_msg.validate(), Ok(()));
        assert_eq!(info_msg.header.frame_id, OPTICAL_FRAME_ID);
        let image = depth_image_msg(&info, &vec![1000; info.pixel_count()], t);
        assert_eq!(image.validate(), Ok(()));
        assert_eq!(&image.data[..2], &1000u16.to_le_bytes());
    }

    #[test]
    fn strike_results_carry_gap_reward_and_labels() {
        let puck = puck();
        let result = SimulatedStrike {
            path: vec![PuckSample {
                time_s: 0.0,
                control_xy_m: [0.6, 0.0],
                target_xy_m: [1.2, 0.0],
            }],
            min_distance_m: 0.25,
            control_final_xy_m: [0.9, 0.1],
            target_final_xy_m: [1.8, -0.2],
            control_end: PuckEnd::AtRest,
            target_end: PuckEnd::AtRest,
            end: StrikeEnd::Settled,
            duration_s: 3.0,
            floor_stop_s: None,
            peak_stick_speed_m_per_s: 2.0,
        };
        let label = StrikeLabel {
            episode: 4,
            step: 2,
        };
        let msg = strike_result_msg(&result, label, stamp(7), true, &puck);
        assert_eq!(msg.validate(), Ok(()));
        assert_eq!((msg.episode, msg.step), (4, 2));
        assert_eq!(msg.min_distance, 0.25);
        assert_eq!(msg.reward, strike_reward(0.25));
        assert_eq!(msg.target_final.x, 1.8);
        assert_eq!(msg.control_final.y, 0.1);
        assert!(msg.valid && msg.target_in_play);

        let pucks = PucksAtRest {
            target_xy_m: [1.2, 0.0],
            control_xy_m: [0.6, 0.0],
            target_in_play: false,
        };
        let failed = failed_strike_msg(
            &ModelError::EmptyTrajectory.into(),
            label,
            stamp(7),
            pucks,
            &puck,
        );
        assert_eq!(failed.validate(), Ok(()));
        assert!(!failed.valid && !failed.target_in_play);
        assert_eq!(failed.failure_reason, "the trajectory has no points");
    }
}
