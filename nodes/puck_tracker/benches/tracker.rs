//! Tracker time per 640x480 Kinect frame (`cargo bench -p puck_tracker`).
//!
//! Frames are rendered once by the simulator's camera (default pose, both pucks in view, Kinect
//! noise) and then tracked repeatedly, in both encodings.

use std::time::{Duration, Instant};

use puck_tracker::{DepthImage, Intrinsics, PuckTracker, TrackerConfig};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot_model::camera::default_pose;
use simulator::camera::{CameraScene, DepthCamera};

const RUNS: usize = 200;

fn median(mut samples: Vec<Duration>) -> Duration {
    samples.sort();
    samples[samples.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let camera = DepthCamera::kinect_v1(default_pose());
    let scene = CameraScene {
        puck_radius_m: 0.038,
        puck_height_m: 0.025,
        pucks_xy_m: vec![[0.6, 0.0], [1.8, 0.3]],
        boxes: Vec::new(),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let metres = camera.render_metres(&scene, None, &mut rng);
    let millimetres = simulator::camera::metres_to_millimetres(&metres);
    for (name, image) in [
        ("16UC1 mm", DepthImage::Millimetres(&millimetres)),
        ("32FC1 m", DepthImage::Metres(&metres)),
    ] {
        let mut tracker = PuckTracker::new(
            TrackerConfig::default(),
            Intrinsics::kinect_v1(),
            camera.pose,
        )?;
        let mut samples = Vec::with_capacity(RUNS);
        for k in 0..RUNS {
            let start = Instant::now();
            let output = tracker.update(k as f64 / 30.0, image)?;
            samples.push(start.elapsed());
            assert!(output.target.visible().is_some(), "the target is tracked");
        }
        println!(
            "tracker, 640x480 {name}: median {:?} per frame ({RUNS} frames)",
            median(samples)
        );
    }
    Ok(())
}
