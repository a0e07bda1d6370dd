//! The simulated Kinect v1: geometry, noise statistics, range gate, ROI and determinism.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot_model::camera::{default_pose, looking_down};
use simulator::camera::{CameraScene, DepthCamera, NoiseModel, Roi, metres_to_millimetres};

fn scene(pucks_xy_m: Vec<[f64; 2]>) -> CameraScene {
    CameraScene {
        puck_radius_m: 0.038,
        puck_height_m: 0.025,
        pucks_xy_m,
        boxes: Vec::new(),
    }
}

fn exact_camera() -> DepthCamera {
    DepthCamera {
        noise: NoiseModel::exact(),
        ..DepthCamera::kinect_v1(default_pose())
    }
}

/// (The intrinsics are `robot_model::camera`'s, tested there.)
#[test]
fn noise_model_is_the_kinect_v1() {
    let noise = NoiseModel::kinect_v1();
    assert!((noise.quantisation_step_m(2.0) - 0.0115).abs() < 0.0002);
    assert!((noise.axial_sigma_m(2.5) - (0.0012 + 0.0019 * 2.1 * 2.1)).abs() < 1e-12);
}

/// Exact depth: the floor at 2.2 m, the puck top 25 mm nearer, the side wall in between, and
/// the default view covering the control home and x = 0.5..2.9 m.
#[test]
fn exact_geometry() {
    let camera = exact_camera();
    let pucks = scene(vec![[0.6, 0.0], [2.0, 0.5]]);
    let [u, v] = camera.project([2.0, 0.5, 0.025]).expect("in front");
    let top = camera.true_depth_m(&pucks, u, v).expect("hit");
    assert!((top - 2.175).abs() < 1e-9, "{top}");
    let floor = camera.true_depth_m(&pucks, 100.0, 100.0).expect("hit");
    assert!((floor - 2.2).abs() < 1e-9);
    // Image x along base +x, image y along base -y.
    let [u2, v2] = camera.project([2.1, 0.4, 0.0]).expect("in front");
    assert!(u2 > u && v2 > v);
    for corner in [[0.5, 0.9], [2.9, -0.9]] {
        let [u, v] = camera
            .project([corner[0], corner[1], 0.0])
            .expect("in front");
        assert!(
            (0.0..640.0).contains(&u) && (0.0..480.0).contains(&v),
            "{corner:?}"
        );
    }
    let image = camera.render_metres(&pucks, None, &mut ChaCha8Rng::seed_from_u64(0));
    let puck_pixels = image.iter().filter(|&&z| z < 2.199).count();
    // Two pucks of 76 mm at about 2.2 m: 2 x pi (0.038 * 580 / 2.18)^2 ~ 640 px plus side walls.
    assert!((600..800).contains(&puck_pixels), "{puck_pixels}");
}

/// Noisy depth of the floor: mean unbiased, spread = axial noise and quantisation, the values
/// on the disparity grid, the dropout rate as configured.
#[test]
fn noise_statistics() {
    let camera = DepthCamera::kinect_v1(default_pose());
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let image = camera.render_metres(&scene(vec![]), None, &mut rng);
    let valid: Vec<f64> = image
        .iter()
        .filter(|z| z.is_finite())
        .map(|&z| f64::from(z))
        .collect();
    let dropout = 1.0 - valid.len() as f64 / image.len() as f64;
    assert!((0.004..0.006).contains(&dropout), "dropout {dropout}");
    let mean = valid.iter().sum::<f64>() / valid.len() as f64;
    let std = (valid.iter().map(|z| (z - mean).powi(2)).sum::<f64>() / valid.len() as f64).sqrt();
    let noise = camera.noise;
    let expected =
        (noise.axial_sigma_m(2.2).powi(2) + noise.quantisation_step_m(2.2).powi(2) / 12.0).sqrt();
    println!(
        "floor at 2.2 m: mean {mean:.4} m, std {:.2} mm (expected {:.2})",
        std * 1e3,
        expected * 1e3
    );
    assert!((mean - 2.2).abs() < 0.001, "{mean}");
    assert!((std / expected - 1.0).abs() < 0.1, "{std} vs {expected}");
    // Every value is f b / (k / 8) for an integer k.
    let fb = 580.0 * 0.075;
    for &z in valid.iter().step_by(997) {
        let k = fb / z * 8.0;
        assert!(
            (k - k.round()).abs() < 1e-3,
            "{z} is off the disparity grid"
        );
    }
}

#[test]
fn depth_outside_the_range_is_invalid() {
    for height in [0.7, 4.2] {
        let camera = DepthCamera::kinect_v1(looking_down([1.7, 0.0, height]));
        let mm = camera.render_millimetres(&scene(vec![]), None, &mut ChaCha8Rng::seed_from_u64(2));
        let valid = mm.iter().filter(|&&d| d != 0).count();
        assert!(valid < 2000, "{valid} valid pixels at {height} m");
    }
}

#[test]
fn roi_renders_only_its_pixels_and_matches_the_full_frame() {
    let camera = exact_camera();
    let pucks = scene(vec![[1.8, 0.2]]);
    let roi = Roi {
        u0: 300,
        v0: 200,
        width: 50,
        height: 40,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let full = camera.render_millimetres(&pucks, None, &mut rng);
    let part = camera.render_millimetres(&pucks, Some(roi), &mut rng);
    for (i, (&f, &p)) in full.iter().zip(&part).enumerate() {
        let (u, v) = ((i % 640) as u32, (i / 640) as u32);
        let inside = (300..350).contains(&u) && (200..240).contains(&v);
        assert_eq!(p, if inside { f } else { 0 }, "pixel ({u}, {v})");
    }
    // An ROI reaching past the image is clipped, not a panic.
    let past = Roi {
        u0: 630,
        v0: 470,
        width: 100,
        height: 100,
    };
    let clipped = camera.render_millimetres(&pucks, Some(past), &mut rng);
    assert_eq!(clipped.iter().filter(|&&d| d != 0).count(), 100);
}

#[test]
fn same_seed_same_image() {
    let camera = DepthCamera::kinect_v1(default_pose());
    let pucks = scene(vec![[0.6, 0.0], [1.3, -0.1]]);
    let a = camera.render_millimetres(&pucks, None, &mut ChaCha8Rng::seed_from_u64(9));
    let b = camera.render_millimetres(&pucks, None, &mut ChaCha8Rng::seed_from_u64(9));
    let c = camera.render_millimetres(&pucks, None, &mut ChaCha8Rng::seed_from_u64(10));
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_eq!(
        metres_to_millimetres(&[f32::NAN, 2.2, -1.0, 70.0]),
        [0, 2200, 0, 0]
    );
}

/// A box renders at its top face and hides what is under it.
#[test]
fn boxes_hide_pucks() {
    use nalgebra::{Isometry3, Vector3};
    use simulator::camera::SceneBox;
    let camera = exact_camera();
    let mut pucks = scene(vec![[1.5, 0.1]]);
    pucks.boxes.push(SceneBox {
        pose: Isometry3::new(Vector3::new(1.5, 0.1, 0.06), Vector3::z() * 0.5),
        half_extents_m: [0.1, 0.05, 0.01],
    });
    let [u, v] = camera.project([1.5, 0.1, 0.0]).expect("in front");
    let depth = camera.true_depth_m(&pucks, u, v).expect("hit");
    assert!((depth - (2.2 - 0.07)).abs() < 1e-9, "{depth}");
}
