//! The node's per-message logic ([`TrackerNode`]) on frames rendered by the simulator's Kinect
//! model, packed into `sensor_msgs/Image` as a Kinect driver would; and bad messages. No DDS.

use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::sensor_msgs::{CameraInfo, Image};
use hockey_msgs::std_msgs::Header;
use puck_tracker::node::{Config, FrameProblem, Topic, TrackerNode, WarnThrottle};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot_model::camera::default_pose;
use simulator::camera::{CameraScene, DepthCamera};

const HOME: [f64; 2] = [0.6, 0.0];
const TARGET: [f64; 2] = [1.9, 0.25];

fn scene(pucks_xy_m: Vec<[f64; 2]>) -> CameraScene {
    CameraScene {
        puck_radius_m: 0.038,
        puck_height_m: 0.025,
        pucks_xy_m,
        boxes: Vec::new(),
    }
}

fn camera_info(camera: &DepthCamera) -> CameraInfo {
    CameraInfo {
        header: Header {
            stamp: Time::default(),
            frame_id: "kinect_camera_optical".into(),
        },
        height: camera.info.height,
        width: camera.info.width,
        distortion_model: "plumb_bob".into(),
        d: camera.info.d.to_vec(),
        k: camera.info.k,
        r: camera.info.r,
        p: camera.info.p,
        ..CameraInfo::default()
    }
}

fn stamp(frame: i32) -> Time {
    Time {
        sec: 100 + frame / 30,
        nanosec: (frame % 30) as u32 * 33_333_333,
    }
}

/// A 16UC1 image as kinect_ros2 publishes it (little endian, no padding).
fn image_16uc1(camera: &DepthCamera, pucks: Vec<[f64; 2]>, frame: i32, seed: u64) -> Image {
    let depth =
        camera.render_millimetres(&scene(pucks), None, &mut ChaCha8Rng::seed_from_u64(seed));
    Image {
        header: Header {
            stamp: stamp(frame),
            frame_id: "kinect_camera_optical".into(),
        },
        height: camera.info.height,
        width: camera.info.width,
        encoding: "16UC1".into(),
        is_bigendian: 0,
        step: camera.info.width * 2,
        data: depth.iter().flat_map(|d| d.to_le_bytes()).collect(),
    }
}

/// A 32FC1 image, big endian, rows padded by 8 bytes.
fn image_32fc1_padded(camera: &DepthCamera, pucks: Vec<[f64; 2]>, frame: i32) -> Image {
    let depth = camera.render_metres(&scene(pucks), None, &mut ChaCha8Rng::seed_from_u64(7));
    let width = camera.info.width as usize;
    let mut data = Vec::new();
    for row in depth.chunks_exact(width) {
        data.extend(row.iter().flat_map(|d| d.to_be_bytes()));
        data.extend([0xAA; 8]);
    }
    Image {
        header: Header {
            stamp: stamp(frame),
            frame_id: "kinect_camera_optical".into(),
        },
        height: camera.info.height,
        width: camera.info.width,
        encoding: "32FC1".into(),
        is_bigendian: 1,
        step: camera.info.width * 4 + 8,
        data,
    }
}

fn ready_node(camera: &DepthCamera) -> TrackerNode {
    let mut node = TrackerNode::new(Config::default()).expect("default config");
    assert_eq!(node.on_camera_info(&camera_info(camera)), Ok(true));
    assert_eq!(
        node.on_camera_info(&camera_info(camera)),
        Ok(false),
        "unchanged"
    );
    node
}

fn distance(point: &hockey_msgs::geometry_msgs::PointStamped, xy: [f64; 2]) -> f64 {
    (point.point.x - xy[0]).hypot(point.point.y - xy[1])
}

fn point(
    output: &puck_tracker::node::FrameOutput,
    topic: Topic,
) -> Option<&hockey_msgs::geometry_msgs::PointStamped> {
    output
        .points
        .iter()
        .find(|(t, _)| *t == topic)
        .map(|(_, p)| p)
}

#[test]
fn default_pose_is_the_camera_models() {
    let node = TrackerNode::new(Config::default()).unwrap();
    let expected = default_pose();
    assert!((node.camera_pose().translation.vector - expected.translation.vector).norm() < 1e-12);
    assert!(node.camera_pose().rotation.angle_to(&expected.rotation) < 1e-12);
}

#[test]
fn both_pucks_from_a_16uc1_frame() {
    let camera = DepthCamera::kinect_v1(default_pose());
    let mut node = ready_node(&camera);
    let output = node
        .on_image(&image_16uc1(&camera, vec![HOME, TARGET], 0, 1))
        .expect("a valid frame");
    assert_eq!(output.points.len(), 2, "{output:?}");
    assert_eq!(output.status, None);
    let target = point(&output, Topic::TargetPuck).expect("target published");
    let control = point(&output, Topic::ControlPuck).expect("control published");
    assert!(distance(target, TARGET) < 0.01, "{target:?}");
    assert!(distance(control, HOME) < 0.01, "{control:?}");
    for p in [target, control] {
        assert_eq!(p.header.frame_id, "base_link");
        assert_eq!(p.header.stamp, stamp(0));
        assert_eq!(p.point.z, 0.0);
    }
}

#[test]
fn padded_big_endian_32fc1_frame() {
    let camera = DepthCamera::kinect_v1(default_pose());
    let mut node = ready_node(&camera);
    let output = node
        .on_image(&image_32fc1_padded(&camera, vec![HOME, TARGET], 0))
        .expect("a valid frame");
    let target = point(&output, Topic::TargetPuck).expect("target published");
    assert!(distance(target, TARGET) < 0.01, "{target:?}");
}

#[test]
fn a_puck_not_visible_is_not_published() {
    let camera = DepthCamera::kinect_v1(default_pose());
    let mut node = ready_node(&camera);
    let output = node
        .on_image(&image_16uc1(&camera, vec![HOME], 0, 2))
        .expect("a valid frame");
    assert!(point(&output, Topic::TargetPuck).is_none(), "{output:?}");
    assert!(point(&output, Topic::ControlPuck).is_some(), "{output:?}");
    let status = output.status.expect("a status line");
    assert!(status.contains("target_puck not visible"), "{status}");
}

#[test]
fn frames_before_camera_info_are_skipped() {
    let camera = DepthCamera::kinect_v1(default_pose());
    let mut node = TrackerNode::new(Config::default()).unwrap();
    let image = image_16uc1(&camera, vec![HOME, TARGET], 0, 1);
    assert_eq!(node.on_image(&image), Err(FrameProblem::NoCameraInfo));
    let mut throttle = WarnThrottle::default();
    assert!(throttle.should_log(&FrameProblem::NoCameraInfo));
    assert!(
        !throttle.should_log(&FrameProblem::NoCameraInfo),
        "warned once only"
    );
    node.on_camera_info(&camera_info(&camera)).unwrap();
    assert!(node.on_image(&image).is_ok());
}

#[test]
fn unusable_camera_info_is_rejected() {
    let camera = DepthCamera::kinect_v1(default_pose());
    let mut node = TrackerNode::new(Config::default()).unwrap();
    let mut info = camera_info(&camera);
    info.k = [0.0; 9];
    assert!(matches!(
        node.on_camera_info(&info),
        Err(FrameProblem::CameraInfo(_))
    ));
    assert!(node.intrinsics().is_none());
}

#[test]
fn bad_frames_are_reported_not_panicked_on() {
    let camera = DepthCamera::kinect_v1(default_pose());
    let mut node = ready_node(&camera);
    let good = image_16uc1(&camera, vec![HOME, TARGET], 5, 1);

    let mut wrong_encoding = good.clone();
    wrong_encoding.encoding = "rgb8".into();
    assert_eq!(
        node.on_image(&wrong_encoding),
        Err(FrameProblem::Encoding("rgb8".into()))
    );

    let mut truncated = good.clone();
    truncated.data.truncate(truncated.data.len() - 3);
    let problem = node.on_image(&truncated).unwrap_err();
    assert!(
        matches!(problem, FrameProblem::DataLength { .. }),
        "{problem}"
    );
    assert!(problem.to_string().contains("614397 bytes"), "{problem}");

    let mut wrong_size = good.clone();
    wrong_size.width = 320;
    wrong_size.step = 640;
    wrong_size.data.truncate(640 * 480);
    assert!(matches!(
        node.on_image(&wrong_size),
        Err(FrameProblem::Size { .. })
    ));

    let mut short_step = good.clone();
    short_step.step = 100;
    assert!(matches!(
        node.on_image(&short_step),
        Err(FrameProblem::Step { .. })
    ));

    let empty = Image {
        encoding: "32FC1".into(),
        ..Image::default()
    };
    assert!(node.on_image(&empty).is_err());

    // None of the bad frames consumed the stamp: the good one still goes through.
    assert!(node.on_image(&good).is_ok());
}

#[test]
fn stamps_must_increase() {
    let camera = DepthCamera::kinect_v1(default_pose());
    let mut node = ready_node(&camera);
    assert!(
        node.on_image(&image_16uc1(&camera, vec![HOME, TARGET], 3, 1))
            .is_ok()
    );
    for frame in [3, 2] {
        let problem = node
            .on_image(&image_16uc1(&camera, vec![HOME, TARGET], frame, 2))
            .unwrap_err();
        assert!(matches!(problem, FrameProblem::Stamp { .. }), "{problem}");
        assert!(problem.to_string().contains("is not after"), "{problem}");
    }
    assert!(
        node.on_image(&image_16uc1(&camera, vec![HOME, TARGET], 4, 3))
            .is_ok()
    );
}

#[test]
fn parameters_from_a_params_file() {
    let yaml = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../params/kinect.yaml"
    ))
    .unwrap();
    let file = ros_common::ParamFile::parse("params/kinect.yaml", &yaml).unwrap();
    let params = ros_common::NodeParams::resolve("/puck_tracker", &[file], &[]);
    let config: Config = params.deserialize().unwrap_or_else(|e| panic!("{e}"));
    // The example spells out the defaults.
    let defaults = Config::default();
    assert_eq!(config.tracker_config(), defaults.tracker_config());
    assert_eq!(config.base_frame_id, defaults.base_frame_id);
    assert_eq!(config.publish_status, defaults.publish_status);
    assert_eq!(
        config.camera.pose().unwrap(),
        defaults.camera.pose().unwrap()
    );

    let rpy = ros_common::ParamFile::parse(
        "rpy.yaml",
        "puck_tracker:\n  ros__parameters:\n    base_frame_id: world\n    camera:\n      rpy_rad: [3.141592653589793, 0.0, 0.0]\n",
    )
    .unwrap();
    let config: Config = ros_common::NodeParams::resolve("/puck_tracker", &[rpy], &[])
        .deserialize()
        .unwrap();
    assert_eq!(config.base_frame_id, "world");
    let node = TrackerNode::new(config).unwrap();
    assert!(
        node.camera_pose()
            .rotation
            .angle_to(&default_pose().rotation)
            < 1e-9
    );

    let typo = ros_common::ParamFile::parse(
        "typo.yaml",
        "puck_tracker:\n  ros__parameters:\n    tracker:\n      gate: 0.1\n",
    )
    .unwrap();
    let e = ros_common::NodeParams::resolve("/puck_tracker", &[typo], &[])
        .deserialize::<Config>()
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown parameter 'tracker.gate'"), "{e}");

    let mut both = Config::default();
    both.camera.rpy_rad = Some([0.0; 3]);
    both.camera.orientation_xyzw = Some([0.0, 0.0, 0.0, 1.0]);
    assert!(
        TrackerNode::new(both)
            .unwrap_err()
            .to_string()
            .contains("not both")
    );
}
