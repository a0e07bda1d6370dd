//! Render time of the simulated Kinect v1 (`cargo bench -p simulator --bench camera`):
//! a full 640x480 frame and a 64x64 region of interest around a puck, both with Kinect noise.

use std::time::{Duration, Instant};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot_model::camera::default_pose;
use simulator::camera::{CameraScene, DepthCamera, Roi};

const RUNS: usize = 100;

fn median(mut samples: Vec<Duration>) -> Duration {
    samples.sort();
    samples[samples.len() / 2]
}

fn main() {
    let camera = DepthCamera::kinect_v1(default_pose());
    let scene = CameraScene {
        puck_radius_m: 0.038,
        puck_height_m: 0.025,
        pucks_xy_m: vec![[0.6, 0.0], [1.8, 0.3]],
        boxes: Vec::new(),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let [u, v] = camera.project([1.8, 0.3, 0.0]).unwrap_or([320.0, 240.0]);
    let roi = Roi {
        u0: (u as u32).saturating_sub(32),
        v0: (v as u32).saturating_sub(32),
        width: 64,
        height: 64,
    };
    for (name, roi) in [("full 640x480", None), ("ROI 64x64", Some(roi))] {
        let samples: Vec<Duration> = (0..RUNS)
            .map(|_| {
                let start = Instant::now();
                let image = camera.render_millimetres(&scene, roi, &mut rng);
                let elapsed = start.elapsed();
                std::hint::black_box(image);
                elapsed
            })
            .collect();
        println!(
            "render {name} (u16 mm, noisy): median {:?} ({RUNS} runs)",
            median(samples)
        );
    }
}
