//! End to end over DDS: the tracker runner on one RosNode, a fake Kinect driver on another
//! (rendered 16UC1 frames + camera_info on `/kinect/depth/...`, best effort), and a listener
//! for `/puck_tracker/target_puck`.
//!
//! DDS discovery multicasts, so this test is `#[ignore]`d and refuses to run unless this
//! process's network namespace has only `lo` (the project's network rule). Run it with
//! `unshare -n sh -c 'ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4
//! dev lo; exec cargo test -p puck_tracker --offline -- --include-ignored'`.
#![cfg(feature = "ros")]

use std::time::Duration;

use futures::StreamExt;
use hockey_msgs::builtin_interfaces::Time;
use hockey_msgs::geometry_msgs::PointStamped;
use hockey_msgs::sensor_msgs::{CameraInfo, Image};
use hockey_msgs::std_msgs::Header;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot_model::camera::default_pose;
use ros_common::{RosArgs, RosNode, qos};
use simulator::camera::{CameraScene, DepthCamera};

/// An unusual domain, so that even a mistake could not disturb a real ROS graph.
const DOMAIN: u16 = 88;
const HOME: [f64; 2] = [0.6, 0.0];
const TARGET: [f64; 2] = [2.1, -0.3];

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "opens DDS participants: run only in a loopback-only netns (see the file docs)"]
async fn target_puck_from_a_rendered_kinect_frame() -> anyhow::Result<()> {
    ros_common::assert_loopback_only_network();
    let (args, _) = RosArgs::parse([
        "--ros-args",
        "-r",
        "depth/image_raw:=/kinect/depth/image_raw",
        "-r",
        "depth/camera_info:=/kinect/depth/camera_info",
    ])?;
    let mut tracker = puck_tracker::ros::builder(args)?
        .domain_id(DOMAIN)
        .build()?;
    let running = puck_tracker::ros::start(&mut tracker)?;

    let mut driver = RosNode::builder("kinect")
        .namespace("/kinect")
        .domain_id(DOMAIN)
        .build()?;
    let images = driver.create_publisher::<Image>("depth/image_raw", &qos::sensor_data())?;
    let infos = driver.create_publisher::<CameraInfo>("depth/camera_info", &qos::sensor_data())?;
    let mut listener = RosNode::builder("listener").domain_id(DOMAIN).build()?;
    let targets = listener
        .create_subscription::<PointStamped>("/puck_tracker/target_puck", &qos::reliable(10))?;

    let camera = DepthCamera::kinect_v1(default_pose());
    let scene = CameraScene {
        puck_radius_m: 0.038,
        puck_height_m: 0.025,
        pucks_xy_m: vec![HOME, TARGET],
        boxes: Vec::new(),
    };
    let depth = camera.render_millimetres(&scene, None, &mut ChaCha8Rng::seed_from_u64(3));
    let header = Header {
        stamp: Time::default(),
        frame_id: "kinect_camera_optical".into(),
    };
    let info = CameraInfo {
        header: header.clone(),
        height: camera.info.height,
        width: camera.info.width,
        distortion_model: "plumb_bob".into(),
        d: camera.info.d.to_vec(),
        k: camera.info.k,
        r: camera.info.r,
        p: camera.info.p,
        ..CameraInfo::default()
    };
    let image = Image {
        header,
        height: camera.info.height,
        width: camera.info.width,
        encoding: "16UC1".into(),
        is_bigendian: 0,
        step: camera.info.width * 2,
        data: depth.iter().flat_map(|d| d.to_le_bytes()).collect(),
    };
    // Best effort and discovery take a moment: publish at 10 Hz, each frame a new stamp.
    let publishing = tokio::spawn(async move {
        for frame in 1_i64.. {
            let stamp = Time::from_nanos(frame * 100_000_000).expect("in range");
            let mut info = info.clone();
            info.header.stamp = stamp;
            let mut image = image.clone();
            image.header.stamp = stamp;
            if let Err(e) = infos.publish(info) {
                eprintln!("camera_info: {e:?}");
            }
            if let Err(e) = images.publish(image) {
                eprintln!("image: {e:?}");
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    });
    let received = {
        let stream = targets.async_stream();
        futures::pin_mut!(stream);
        tokio::time::timeout(Duration::from_secs(20), stream.next()).await
    };
    publishing.abort();
    let _ = publishing.await;
    running.abort();
    let _ = running.await;
    drop(targets);
    let (point, _) = received
        .map_err(|_| anyhow::anyhow!("no target PointStamped within 20 s"))?
        .ok_or_else(|| anyhow::anyhow!("subscription stream ended"))?
        .map_err(|e| anyhow::anyhow!("read: {e:?}"))?;
    let error = (point.point.x - TARGET[0]).hypot(point.point.y - TARGET[1]);
    assert!(error < 0.01, "target at {:?}, error {error} m", point.point);
    assert_eq!(point.point.z, 0.0);
    assert_eq!(point.header.frame_id, "base_link");
    assert!(point.header.stamp > Time::default());
    listener.shutdown().await;
    driver.shutdown().await;
    tracker.shutdown().await;
    Ok(())
}
