//! The tracker on depth rendered by the simulator's Kinect v1 model (default pose, full noise):
//! accuracy over the play area, identities through a hit, "not visible", both encodings and
//! bad inputs.

use puck_tracker::{
    DepthImage, Intrinsics, PuckObservation, PuckTracker, TrackerConfig, TrackerError,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot_model::camera::default_pose;
use simulator::camera::{CameraScene, DepthCamera, metres_to_millimetres};

const HOME: [f64; 2] = [0.6, 0.0];
const FRAME_S: f64 = 1.0 / 30.0;

fn camera() -> DepthCamera {
    DepthCamera::kinect_v1(default_pose())
}

fn scene(pucks_xy_m: Vec<[f64; 2]>) -> CameraScene {
    CameraScene {
        puck_radius_m: 0.038,
        puck_height_m: 0.025,
        pucks_xy_m,
        boxes: Vec::new(),
    }
}

fn tracker(camera: &DepthCamera) -> PuckTracker {
    PuckTracker::new(
        TrackerConfig::default(),
        Intrinsics::kinect_v1(),
        camera.pose,
    )
    .expect("valid tracker config")
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn position(observation: &PuckObservation) -> [f64; 2] {
    observation.visible().expect("the puck is visible").xy_m
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// Target on a grid 1.0-2.8 m ahead, -0.6..0.6 m lateral, the control puck at home: one noisy
/// frame each, millimetre encoding; every estimate of both pucks enters the statistics.
#[test]
fn position_error_over_the_play_area() {
    let camera = camera();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut errors = Vec::new();
    for i in 0..10 {
        for j in 0..5 {
            let target = [1.0 + 0.2 * f64::from(i), -0.6 + 0.3 * f64::from(j)];
            let scene = scene(vec![HOME, target]);
            let mut tracker = tracker(&camera);
            let depth = camera.render_millimetres(&scene, None, &mut rng);
            let out = tracker
                .update(0.0, DepthImage::Millimetres(&depth))
                .expect("a valid frame");
            errors.push(distance(position(&out.target), target));
            errors.push(distance(position(&out.control), HOME));
        }
    }
    errors.sort_by(f64::total_cmp);
    let median = percentile(&errors, 0.5);
    let p99 = percentile(&errors, 0.99);
    println!(
        "position error over {} estimates: median {:.1} mm, p99 {:.1} mm, max {:.1} mm",
        errors.len(),
        median * 1e3,
        p99 * 1e3,
        errors[errors.len() - 1] * 1e3
    );
    assert!(median <= 0.01, "median error {median} m");
    assert!(p99 <= 0.03, "p99 error {p99} m");
}

/// The control puck leaves home along y = 0 at 2 m/s, hits the target resting at (1.2, 0.02)
/// and stops short while the target slides on at 1.5 m/s, decelerating; identities must hold
/// in every frame in which a puck is reported, and both pucks end at rest.
#[test]
fn identities_survive_a_hit() {
    let camera = camera();
    let mut tracker = tracker(&camera);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let target_start = [1.2, 0.02];
    let contact_x = target_start[0] - 0.076;
    let hit_s = (contact_x - HOME[0]) / 2.0;
    let mut reported = [0, 0];
    let mut last = None;
    for k in 0..60 {
        let t = f64::from(k) * FRAME_S;
        let (control, target) = if t < hit_s {
            ([HOME[0] + 2.0 * t, 0.0], target_start)
        } else {
            let after = t - hit_s;
            // Control: 0.4 m/s, decelerating at 2.5 m/s^2; target: 1.5 m/s at 2.5 m/s^2.
            let slide = |v: f64| {
                let stop = v / 2.5;
                let s = after.min(stop);
                v * s - 1.25 * s * s
            };
            (
                [contact_x + slide(0.4), 0.0],
                [
                    target_start[0] + slide(1.5),
                    target_start[1] + 0.2 * slide(1.5),
                ],
            )
        };
        let depth = camera.render_metres(&scene(vec![control, target]), None, &mut rng);
        let out = tracker
            .update(t, DepthImage::Metres(&depth))
            .expect("a valid frame");
        if let Some(c) = out.control.visible() {
            assert!(
                distance(c.xy_m, control) < 0.03,
                "frame {k}: control {c:?} vs {control:?}"
            );
            reported[0] += 1;
        }
        if let Some(g) = out.target.visible() {
            assert!(
                distance(g.xy_m, target) < 0.03,
                "frame {k}: target {g:?} vs {target:?}"
            );
            reported[1] += 1;
        }
        last = Some(out);
    }
    println!("frames with control / target reported: {reported:?} of 60");
    assert!(reported[0] >= 59 && reported[1] >= 59, "{reported:?}");
    let last = last.expect("frames ran");
    assert!(last.control.visible().is_some_and(|c| c.at_rest));
    assert!(last.target.visible().is_some_and(|g| g.at_rest));
}

/// A moving puck is not at rest and its velocity is measured.
#[test]
fn velocity_of_a_sliding_puck() {
    let camera = camera();
    let mut tracker = tracker(&camera);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut last = None;
    for k in 0..8 {
        let t = f64::from(k) * FRAME_S;
        let target = [1.5 + 1.0 * t, 0.2 - 0.5 * t];
        let depth = camera.render_millimetres(&scene(vec![HOME, target]), None, &mut rng);
        last = Some(
            tracker
                .update(t, DepthImage::Millimetres(&depth))
                .expect("valid"),
        );
    }
    let last = last.expect("frames ran");
    let target = last.target.visible().expect("visible");
    let [vx, vy] = target.velocity_m_per_s.expect("velocity after 8 frames");
    println!("velocity estimate ({vx:.3}, {vy:.3}) m/s, true (1.0, -0.5)");
    assert!((vx - 1.0).abs() < 0.15 && (vy + 0.5).abs() < 0.15);
    assert!(!target.at_rest);
    let control = last.control.visible().expect("visible");
    assert!(control.at_rest, "the control puck rests at home");
}

/// A puck outside the image, or partly outside it, is not visible; the other one still is.
#[test]
fn pucks_out_of_view_are_not_visible() {
    let camera = camera();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for target in [[3.3, 0.0], [1.8, 1.2], [2.9, 0.0], [1.8, -0.9]] {
        let mut tracker = tracker(&camera);
        let depth = camera.render_millimetres(&scene(vec![HOME, target]), None, &mut rng);
        let out = tracker
            .update(0.0, DepthImage::Millimetres(&depth))
            .expect("valid");
        assert_eq!(
            out.target,
            PuckObservation::NotVisible,
            "target at {target:?}"
        );
        assert!(distance(position(&out.control), HOME) < 0.01);
    }
    // A tracked target that leaves the view is reported not visible, not extrapolated.
    let mut tracker = tracker(&camera);
    for (k, target) in [[2.6, 0.0], [2.75, 0.0], [3.3, 0.0]]
        .into_iter()
        .enumerate()
    {
        let depth = camera.render_metres(&scene(vec![HOME, target]), None, &mut rng);
        let out = tracker
            .update(k as f64 * FRAME_S, DepthImage::Metres(&depth))
            .expect("valid");
        if k < 2 {
            assert!(distance(position(&out.target), target) < 0.02);
        } else {
            assert_eq!(out.target, PuckObservation::NotVisible);
        }
    }
}

/// Both encodings of the same frame give the same estimates within a millimetre.
#[test]
fn both_encodings_track() {
    let camera = camera();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let target = [2.2, -0.4];
    let metres = camera.render_metres(&scene(vec![HOME, target]), None, &mut rng);
    let millimetres = metres_to_millimetres(&metres);
    let from_m = tracker(&camera)
        .update(0.0, DepthImage::Metres(&metres))
        .expect("valid");
    let from_mm = tracker(&camera)
        .update(0.0, DepthImage::Millimetres(&millimetres))
        .expect("valid");
    let (a, b) = (position(&from_m.target), position(&from_mm.target));
    assert!(
        distance(a, target) < 0.015 && distance(a, b) < 0.001,
        "{a:?} {b:?}"
    );
    let floor = from_mm.floor.expect("floor found");
    assert!(
        (floor.offset_m - 2.2).abs() < 0.005,
        "camera height {}",
        floor.offset_m
    );
}

/// Bad inputs are errors or "not visible", never panics.
#[test]
fn bad_inputs_do_not_panic() {
    let camera = camera();
    let mut tracker = tracker(&camera);
    let short = vec![1000u16; 100];
    assert!(matches!(
        tracker.update(0.0, DepthImage::Millimetres(&short)),
        Err(TrackerError::ImageSize { .. })
    ));
    let zeros = vec![0u16; 640 * 480];
    let out = tracker
        .update(0.0, DepthImage::Millimetres(&zeros))
        .expect("valid size");
    assert_eq!(
        (out.control, out.target, out.floor),
        (
            PuckObservation::NotVisible,
            PuckObservation::NotVisible,
            None
        )
    );
    let nans = vec![f32::NAN; 640 * 480];
    let out = tracker
        .update(0.1, DepthImage::Metres(&nans))
        .expect("valid size");
    assert_eq!(out.target, PuckObservation::NotVisible);
    let junk: Vec<f32> = (0..640 * 480)
        .map(|i| match i % 5 {
            0 => f32::INFINITY,
            1 => -1.0,
            2 => 1e30,
            3 => (i % 977) as f32 * 0.01,
            _ => f32::NAN,
        })
        .collect();
    assert!(tracker.update(0.2, DepthImage::Metres(&junk)).is_ok());
    assert!(matches!(
        tracker.update(0.2, DepthImage::Metres(&nans)),
        Err(TrackerError::Time { .. })
    ));
    assert!(matches!(
        tracker.update(f64::NAN, DepthImage::Metres(&nans)),
        Err(TrackerError::Time { .. })
    ));
    let bad = TrackerConfig {
        gate_m: -1.0,
        ..TrackerConfig::default()
    };
    assert!(PuckTracker::new(bad, Intrinsics::kinect_v1(), camera.pose).is_err());
}

/// The simulator's demonstration strike (rapier physics, path sampled at 30 Hz): the control
/// puck is hit from home into the target puck at its mean start. Every frame of the path is
/// rendered (pucks only, the stick is not rendered) and tracked; identities hold throughout.
#[test]
fn identities_through_the_demonstration_strike() {
    use robot_model::kinematics::DEFAULT_STICK_LINK;
    use robot_model::{Demonstration, RobotModel};
    use simulator::{HockeyWorld, SimulatorConfig};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let config = SimulatorConfig::from_file(&root.join("params/simulator.yaml")).expect("config");
    let robot =
        RobotModel::from_urdf_file(&root.join("urdf/lwr4plus_hockey.urdf"), DEFAULT_STICK_LINK)
            .expect("urdf");
    let demonstration =
        Demonstration::from_csv_file(&root.join("params/demonstration.csv")).expect("demo");
    let mut world = HockeyWorld::new(config.clone(), robot).expect("world");
    world.reset_episode(config.scene.target_start_mean_xy_m);
    let result = world.strike(demonstration.trajectory()).expect("strike");

    let camera = camera();
    let mut tracker = tracker(&camera);
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let mut reported = 0;
    let mut worst = 0.0f64;
    for sample in &result.path {
        let pucks = scene(vec![sample.control_xy_m, sample.target_xy_m]);
        let depth = camera.render_millimetres(&pucks, None, &mut rng);
        let out = tracker
            .update(sample.time_s, DepthImage::Millimetres(&depth))
            .expect("a valid frame");
        for (observation, truth) in [
            (out.control, sample.control_xy_m),
            (out.target, sample.target_xy_m),
        ] {
            if let Some(state) = observation.visible() {
                let error = distance(state.xy_m, truth);
                assert!(
                    error < 0.03,
                    "t = {} s: {state:?} vs {truth:?}",
                    sample.time_s
                );
                worst = worst.max(error);
                reported += 1;
            }
        }
    }
    let frames = result.path.len();
    println!(
        "demonstration strike: {reported} of {} puck estimates reported, worst error {:.1} mm",
        2 * frames,
        worst * 1e3
    );
    assert!(reported as f64 >= 0.95 * 2.0 * frames as f64);
}

/// A puck under the stick's blade (a box 40-60 mm above the floor), fully or partly covered, is
/// not visible; a blade elsewhere on the floor is not taken for a puck.
#[test]
fn pucks_under_the_stick_are_not_visible() {
    use nalgebra::{Isometry3, Vector3};
    use simulator::camera::SceneBox;
    let camera = camera();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let target = [1.6, -0.2];
    let blade = |x: f64, y: f64, z: f64, half_width: f64| SceneBox {
        pose: Isometry3::new(Vector3::new(x, y, z), Vector3::z() * 0.3),
        half_extents_m: [0.15, half_width, 0.01],
    };
    for (name, stick) in [
        ("covering", blade(target[0], target[1], 0.05, 0.06)),
        ("half over", blade(target[0], target[1] + 0.03, 0.05, 0.03)),
    ] {
        let mut pucks = scene(vec![HOME, target]);
        pucks.boxes.push(stick);
        let depth = camera.render_millimetres(&pucks, None, &mut rng);
        let out = tracker(&camera)
            .update(0.0, DepthImage::Millimetres(&depth))
            .expect("valid");
        assert_eq!(out.target, PuckObservation::NotVisible, "blade {name}");
        assert!(distance(position(&out.control), HOME) < 0.01);
    }
    let mut pucks = scene(vec![HOME, target]);
    pucks.boxes.push(blade(2.2, 0.4, 0.011, 0.03));
    let depth = camera.render_millimetres(&pucks, None, &mut rng);
    let out = tracker(&camera)
        .update(0.0, DepthImage::Millimetres(&depth))
        .expect("valid");
    assert_eq!(out.detections, 2);
    assert!(distance(position(&out.target), target) < 0.01);
}

/// Two pucks in contact form one cluster of twice a puck's size; it is split into both.
#[test]
fn touching_pucks_are_split() {
    let camera = camera();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for (a, b) in [([1.4, 0.3], [1.476, 0.3]), ([2.5, -0.5], [2.55, -0.443])] {
        let depth = camera.render_millimetres(&scene(vec![HOME, a, b]), None, &mut rng);
        let out = tracker(&camera)
            .update(0.0, DepthImage::Millimetres(&depth))
            .expect("valid");
        assert_eq!(out.detections, 3, "pucks at {a:?} and {b:?}");
        let target = position(&out.target);
        assert!(
            distance(target, a).min(distance(target, b)) < 0.01,
            "{target:?}"
        );
    }
}
