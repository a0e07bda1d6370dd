//! A simulated Kinect v1 depth camera looking at the hockey floor (pure, no DDS).
//!
//! [`DepthCamera`] ray-casts a pinhole camera (640x480, f = 580 px: the camera model of
//! `robot_model::camera`, whose `default_pose` says where the camera is and why) against a
//! [`CameraScene`]: the floor plane z = 0, upright puck cylinders (analytic ray-cylinder
//! intersection) and optional boxes ([`SceneBox`], e.g. the stick's blade; the arm itself is
//! not modelled). Depth is the optical-axis distance z (as the Kinect reports it), in the
//! optical frame convention z forward, x right, y down (`robot_model::camera::OPTICAL_FRAME_ID`).
//!
//! # Noise ([`NoiseModel::kinect_v1`])
//!
//! Per pixel, drawn from the caller's RNG (same seed, same image): a dropout with a small
//! probability, axial noise sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 m (Nguyen et al. 2012), then
//! quantisation of the disparity f b / z in 1/8 px steps (b = 0.075 m, f = 580 px), so the
//! depth step is about z^2 / 348 m. Depths outside 0.8-4.0 m are invalid (0 mm, NaN m).
//!
//! # Cost
//!
//! A full 640x480 frame with noise takes about 18 ms in release on one core (`cargo bench -p
//! simulator --bench camera`); [`DepthCamera::render_metres`] takes a [`Roi`] to render only
//! the pixels around the pucks (64x64: about 0.35 ms, much of it filling the full-size image).

use nalgebra::{Isometry3, Point3, Vector3};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use robot_model::camera::{CameraIntrinsics, KINECT_FOCAL_PX};

use crate::config::PuckConfig;

/// The Kinect v1 depth error model; see the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseModel {
    /// Whether to add axial noise and quantise; `false` renders exact depth (still range-gated).
    pub enabled: bool,
    /// Projector-camera baseline b, m.
    pub baseline_m: f64,
    /// Focal length f used for disparity, px.
    pub focal_px: f64,
    /// Disparity quantisation step, px (1/8 on the Kinect v1).
    pub disparity_step_px: f64,
    /// Axial noise sigma(z) = a + b (z - z0)^2: the constant a, m.
    pub sigma_constant_m: f64,
    /// Axial noise: the quadratic coefficient b, 1/m.
    pub sigma_quadratic_per_m: f64,
    /// Axial noise: the offset z0, m.
    pub sigma_offset_m: f64,
    /// Nearest valid depth, m.
    pub min_depth_m: f64,
    /// Farthest valid depth, m.
    pub max_depth_m: f64,
    /// Probability that a pixel is invalid regardless of the scene.
    pub dropout_rate: f64,
}

impl NoiseModel {
    /// The Kinect v1 figures: b = 0.075 m, f = 580 px, 1/8 px disparity, sigma(z) = 0.0012 +
    /// 0.0019 (z - 0.4)^2 m, valid 0.8-4.0 m, 0.5 % dropout.
    pub fn kinect_v1() -> Self {
        Self {
            enabled: true,
            baseline_m: 0.075,
            focal_px: KINECT_FOCAL_PX,
            disparity_step_px: 0.125,
            sigma_constant_m: 0.0012,
            sigma_quadratic_per_m: 0.0019,
            sigma_offset_m: 0.4,
            min_depth_m: 0.8,
            max_depth_m: 4.0,
            dropout_rate: 0.005,
        }
    }

    /// Exact depth: no noise, no quantisation, no dropout (range gate kept).
    pub fn exact() -> Self {
        Self {
            enabled: false,
            dropout_rate: 0.0,
            ..Self::kinect_v1()
        }
    }

    /// Axial noise standard deviation at depth z, m.
    pub fn axial_sigma_m(&self, z_m: f64) -> f64 {
        let dz = z_m - self.sigma_offset_m;
        self.sigma_constant_m + self.sigma_quadratic_per_m * dz * dz
    }

    /// Depth quantisation step at depth z, m: z^2 step / (f b).
    pub fn quantisation_step_m(&self, z_m: f64) -> f64 {
        z_m * z_m * self.disparity_step_px / (self.focal_px * self.baseline_m)
    }

    /// The measured depth for the true depth `z_m`, or NaN if invalid.
    fn measure<R: Rng + ?Sized>(&self, z_m: f64, rng: &mut R) -> f32 {
        let dropped = self.dropout_rate > 0.0 && rng.random::<f64>() < self.dropout_rate;
        let z = if self.enabled {
            let unit: f64 = StandardNormal.sample(rng);
            let noisy = z_m + self.axial_sigma_m(z_m) * unit;
            let fb = self.focal_px * self.baseline_m;
            let disparity = (fb / noisy / self.disparity_step_px).round() * self.disparity_step_px;
            fb / disparity
        } else {
            z_m
        };
        if dropped || !(self.min_depth_m..=self.max_depth_m).contains(&z) {
            f32::NAN
        } else {
            z as f32
        }
    }
}

/// What the camera sees: upright puck cylinders standing on the floor z = 0, and boxes (for
/// example the stick's blade) that can hide them.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraScene {
    /// Puck radius, m.
    pub puck_radius_m: f64,
    /// Puck height, m.
    pub puck_height_m: f64,
    /// Centres of the pucks on the floor, base frame, m.
    pub pucks_xy_m: Vec<[f64; 2]>,
    /// Other solid boxes in view.
    pub boxes: Vec<SceneBox>,
}

/// A solid box: its centre pose in the base frame and its half extents along its own axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneBox {
    /// Pose of the box centre, base frame.
    pub pose: Isometry3<f64>,
    /// Half extents along the box's x, y, z axes, m.
    pub half_extents_m: [f64; 3],
}

impl SceneBox {
    /// The entry ray parameter of the ray `origin + t ray` (base frame), if it hits the box.
    fn intersect(&self, origin: Vector3<f64>, ray: Vector3<f64>) -> Option<f64> {
        let o = self.pose.inverse_transform_point(&Point3::from(origin));
        let d = self.pose.inverse_transform_vector(&ray);
        let (mut near, mut far) = (f64::NEG_INFINITY, f64::INFINITY);
        for axis in 0..3 {
            let half = self.half_extents_m[axis];
            if d[axis] == 0.0 {
                if o[axis].abs() > half {
                    return None;
                }
                continue;
            }
            let (a, b) = ((-half - o[axis]) / d[axis], (half - o[axis]) / d[axis]);
            near = near.max(a.min(b));
            far = far.min(a.max(b));
        }
        (near <= far && near > 0.0).then_some(near)
    }
}

impl CameraScene {
    /// Pucks of the configured size at the given centres.
    pub fn new(puck: &PuckConfig, pucks_xy_m: Vec<[f64; 2]>) -> Self {
        Self {
            puck_radius_m: puck.radius_m,
            puck_height_m: puck.height_m,
            pucks_xy_m,
            boxes: Vec::new(),
        }
    }
}

/// A rectangle of pixels: columns `u0..u0 + width`, rows `v0..v0 + height` (clipped to the image).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Roi {
    /// First column, px.
    pub u0: u32,
    /// First row, px.
    pub v0: u32,
    /// Number of columns, px.
    pub width: u32,
    /// Number of rows, px.
    pub height: u32,
}

/// A simulated depth camera: pose of its optical frame in the base frame, intrinsics, noise.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthCamera {
    /// Pose of the optical frame (z forward, x right, y down) in the base frame.
    pub pose: Isometry3<f64>,
    /// Intrinsics and image size.
    pub info: CameraIntrinsics,
    /// Depth error model.
    pub noise: NoiseModel,
}

impl DepthCamera {
    /// A Kinect v1 at `pose` with its noise model.
    pub fn kinect_v1(pose: Isometry3<f64>) -> Self {
        Self {
            pose,
            info: CameraIntrinsics::kinect_v1(),
            noise: NoiseModel::kinect_v1(),
        }
    }

    /// Pixel coordinates (u, v) of a base-frame point, if it lies in front of the camera.
    pub fn project(&self, point_m: [f64; 3]) -> Option<[f64; 2]> {
        let p = self
            .pose
            .inverse_transform_point(&Point3::new(point_m[0], point_m[1], point_m[2]));
        (p.z > 0.0).then(|| {
            [
                self.info.fx() * p.x / p.z + self.info.cx(),
                self.info.fy() * p.y / p.z + self.info.cy(),
            ]
        })
    }

    /// The exact depth (optical z) seen through pixel (u, v), m, before the noise model and
    /// range gate; `None` if the ray misses the floor.
    pub fn true_depth_m(&self, scene: &CameraScene, u: f64, v: f64) -> Option<f64> {
        let ray = self.ray(u, v);
        cast(self.pose.translation.vector, ray, scene)
    }

    /// Renders depth in metres (32FC1, NaN = invalid), row-major, width x height. Only the pixels
    /// inside `roi` are rendered (all if `None`); the rest are NaN.
    pub fn render_metres<R: Rng + ?Sized>(
        &self,
        scene: &CameraScene,
        roi: Option<Roi>,
        rng: &mut R,
    ) -> Vec<f32> {
        self.render(scene, roi, rng, f32::NAN, |z| z)
    }

    /// Renders depth in millimetres (16UC1, 0 = invalid), as the Kinect driver publishes it;
    /// otherwise as [`Self::render_metres`] (the same RNG draws give the same depths).
    pub fn render_millimetres<R: Rng + ?Sized>(
        &self,
        scene: &CameraScene,
        roi: Option<Roi>,
        rng: &mut R,
    ) -> Vec<u16> {
        self.render(scene, roi, rng, 0, metre_to_millimetre)
    }

    /// Ray-casts the pixels of `roi`, encoding each measured depth (NaN if invalid).
    fn render<R: Rng + ?Sized, T: Copy>(
        &self,
        scene: &CameraScene,
        roi: Option<Roi>,
        rng: &mut R,
        outside: T,
        encode: impl Fn(f32) -> T,
    ) -> Vec<T> {
        let (w, h) = (self.info.width, self.info.height);
        let mut depth = vec![outside; self.info.pixel_count()];
        let roi = roi.unwrap_or(Roi {
            u0: 0,
            v0: 0,
            width: w,
            height: h,
        });
        let u_end = roi.u0.saturating_add(roi.width).min(w);
        let v_end = roi.v0.saturating_add(roi.height).min(h);
        let origin = self.pose.translation.vector;
        for v in roi.v0.min(v_end)..v_end {
            for u in roi.u0.min(u_end)..u_end {
                let ray = self.ray(f64::from(u), f64::from(v));
                if let Some(z) = cast(origin, ray, scene) {
                    depth[v as usize * w as usize + u as usize] =
                        encode(self.noise.measure(z, rng));
                }
            }
        }
        depth
    }

    /// The base-frame direction of the ray through pixel (u, v), scaled so that its optical z
    /// component is 1 (the ray parameter is then the optical depth).
    fn ray(&self, u: f64, v: f64) -> Vector3<f64> {
        let optical = Vector3::new(
            (u - self.info.cx()) / self.info.fx(),
            (v - self.info.cy()) / self.info.fy(),
            1.0,
        );
        self.pose.rotation * optical
    }
}

/// Converts 32FC1 metres (NaN invalid) to 16UC1 millimetres (0 invalid), rounding.
pub fn metres_to_millimetres(depth_m: &[f32]) -> Vec<u16> {
    depth_m.iter().copied().map(metre_to_millimetre).collect()
}

/// One depth in metres as millimetres, 0 if invalid or out of the u16 range.
fn metre_to_millimetre(z: f32) -> u16 {
    let mm = (f64::from(z) * 1000.0).round();
    if mm.is_finite() && (1.0..=f64::from(u16::MAX)).contains(&mm) {
        mm as u16
    } else {
        0
    }
}

/// The smallest positive ray parameter at which the ray hits the floor, a box or a puck.
fn cast(origin: Vector3<f64>, ray: Vector3<f64>, scene: &CameraScene) -> Option<f64> {
    let mut best = (ray.z < 0.0)
        .then(|| -origin.z / ray.z)
        .filter(|t| *t > 0.0);
    for scene_box in &scene.boxes {
        if let Some(t) = scene_box.intersect(origin, ray)
            && best.is_none_or(|b| t < b)
        {
            best = Some(t);
        }
    }
    let (r, height) = (scene.puck_radius_m, scene.puck_height_m);
    for &[px, py] in &scene.pucks_xy_m {
        let (ox, oy) = (origin.x - px, origin.y - py);
        let mut consider = |t: f64| {
            if t > 0.0 && best.is_none_or(|b| t < b) {
                best = Some(t);
            }
        };
        if ray.z < 0.0 {
            let t = (height - origin.z) / ray.z;
            let (x, y) = (ox + t * ray.x, oy + t * ray.y);
            if x * x + y * y <= r * r {
                consider(t);
            }
        }
        let a = ray.x * ray.x + ray.y * ray.y;
        if a > 0.0 {
            let b = 2.0 * (ox * ray.x + oy * ray.y);
            let c = ox * ox + oy * oy - r * r;
            let disc = b * b - 4.0 * a * c;
            if disc >= 0.0 {
                let t = (-b - disc.sqrt()) / (2.0 * a);
                let z = origin.z + t * ray.z;
                if (0.0..=height).contains(&z) {
                    consider(t);
                }
            }
        }
    }
    best
}
