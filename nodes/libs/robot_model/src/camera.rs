//! The Kinect v1 depth camera as the project models it: its intrinsics ([`CameraIntrinsics`]) and
//! its default pose above the hockey floor ([`default_pose`]), without any rendering (the
//! simulator crate's `camera` module renders depth images with this model; the puck tracker
//! reads them with it).
//!
//! Poses are of the optical frame (z forward, x right, y down, [`OPTICAL_FRAME_ID`]) in the
//! robot base frame.
//!
//! # Default pose ([`default_pose`])
//!
//! 2.2 m above (1.7, 0) m, looking straight down, image x along the base +x axis. The floor
//! seen spans x = 0.49..2.91 m and y = -0.91..0.91 m: the control puck's home (0.6, 0), the
//! target's start and all zones (1.4-2.6 m) are in view. The height is as low as that coverage
//! allows because depth resolution falls with z^2: at 2.2 m the step is 14 mm and sigma 7 mm,
//! so the 25 mm puck is about two steps tall; from 3 m it would be one step (26 mm) under 14 mm
//! of noise. (With the simulator's independent per-pixel noise the `puck_tracker` crate still
//! measured a median error of 1.8 mm and a p99 of 4.5 mm from 3 m, against 0.7 / 1.6 mm from
//! 2.2 m; the real sensor's noise is correlated over neighbouring pixels, so less of it
//! averages out, and the margin of the lower pose matters more there.)

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};

/// Image width of the Kinect v1 depth stream, px.
pub const KINECT_WIDTH: u32 = 640;
/// Image height of the Kinect v1 depth stream, px.
pub const KINECT_HEIGHT: u32 = 480;
/// Focal length of the Kinect v1 depth camera, px.
pub const KINECT_FOCAL_PX: f64 = 580.0;
/// Frame id of the depth images, as the kinect_ros2 driver publishes it.
pub const OPTICAL_FRAME_ID: &str = "kinect_camera_optical";

/// Default camera position in the base frame, m: 2.2 m above (1.7, 0) (see the module docs).
pub const DEFAULT_CAMERA_POSITION_M: [f64; 3] = [1.7, 0.0, 2.2];
/// Default camera orientation (optical frame in the base frame) as quaternion x, y, z, w: looking
/// straight down with image x along base +x, i.e. a half turn about base x (roll = pi). The
/// rotation of [`looking_down`], so of [`default_pose`] (a test checks it to the bit).
pub const DEFAULT_CAMERA_ORIENTATION_XYZW: [f64; 4] = [1.0, 0.0, 0.0, 0.0];

/// Camera intrinsics in the layout of ROS `sensor_msgs/CameraInfo` (plumb-bob, no distortion).
#[derive(Debug, Clone, PartialEq)]
pub struct CameraIntrinsics {
    /// Image width, px.
    pub width: u32,
    /// Image height, px.
    pub height: u32,
    /// Intrinsic matrix K, row-major: [fx 0 cx; 0 fy cy; 0 0 1].
    pub k: [f64; 9],
    /// Distortion coefficients D (plumb-bob k1 k2 t1 t2 k3), all zero.
    pub d: [f64; 5],
    /// Rectification rotation R, row-major, the identity.
    pub r: [f64; 9],
    /// Projection matrix P, row-major: [fx 0 cx 0; 0 fy cy 0; 0 0 1 0].
    pub p: [f64; 12],
    /// Frame of the images: [`OPTICAL_FRAME_ID`].
    pub frame_id: String,
}

impl CameraIntrinsics {
    /// Pinhole intrinsics without distortion.
    pub fn pinhole(width: u32, height: u32, fx: f64, fy: f64, cx: f64, cy: f64) -> Self {
        Self {
            width,
            height,
            k: [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
            d: [0.0; 5],
            r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            p: [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
            frame_id: OPTICAL_FRAME_ID.to_owned(),
        }
    }

    /// The Kinect v1 depth camera: 640x480, fx = fy = 580 px, cx = 319.5, cy = 239.5 px.
    pub fn kinect_v1() -> Self {
        Self::pinhole(
            KINECT_WIDTH,
            KINECT_HEIGHT,
            KINECT_FOCAL_PX,
            KINECT_FOCAL_PX,
            319.5,
            239.5,
        )
    }

    /// Focal length along x, px.
    pub fn fx(&self) -> f64 {
        self.k[0]
    }

    /// Focal length along y, px.
    pub fn fy(&self) -> f64 {
        self.k[4]
    }

    /// Principal point x, px.
    pub fn cx(&self) -> f64 {
        self.k[2]
    }

    /// Principal point y, px.
    pub fn cy(&self) -> f64 {
        self.k[5]
    }

    /// Number of pixels, width x height.
    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }
}

/// The default pose: 2.2 m above (1.7, 0) m looking straight down, image x along base +x
/// (why: see the module docs).
pub fn default_pose() -> Isometry3<f64> {
    looking_down(DEFAULT_CAMERA_POSITION_M)
}

/// A pose at `position_m` (base frame) looking straight down (optical z = base -z), with the
/// image x axis along base +x and the image y axis along base -y.
pub fn looking_down(position_m: [f64; 3]) -> Isometry3<f64> {
    let axes = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(axes));
    let [x, y, z] = position_m;
    Isometry3::from_parts(Translation3::new(x, y, z), rotation)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_info_is_the_kinect_v1() {
        let info = CameraIntrinsics::kinect_v1();
        assert_eq!((info.width, info.height), (640, 480));
        assert_eq!(
            info.k,
            [580.0, 0.0, 319.5, 0.0, 580.0, 239.5, 0.0, 0.0, 1.0]
        );
        assert_eq!(info.p[0..4], [580.0, 0.0, 319.5, 0.0]);
        assert_eq!(info.d, [0.0; 5]);
        assert_eq!(info.frame_id, OPTICAL_FRAME_ID);
        assert_eq!(info.pixel_count(), 640 * 480);
    }

    /// The constants and the pose agree to the bit, so a tracker configured from the constants
    /// and a simulator rendering from the pose use the very same numbers.
    #[test]
    fn default_pose_is_the_default_constants() {
        let pose = default_pose();
        let bits = |values: &[f64]| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        let q = pose.rotation.quaternion();
        assert_eq!(
            bits(&[q.i, q.j, q.k, q.w]),
            bits(&DEFAULT_CAMERA_ORIENTATION_XYZW)
        );
        assert_eq!(
            bits(pose.translation.vector.as_slice()),
            bits(&DEFAULT_CAMERA_POSITION_M)
        );
    }
}
