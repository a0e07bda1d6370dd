//! Per-frame puck detection: floor fit, height segmentation, clustering, centre estimation.

use nalgebra::{Isometry3, Matrix3, Point3, SymmetricEigen, Vector3};

use crate::error::TrackerError;

/// Pinhole intrinsics of the depth image (no distortion).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Image width, px.
    pub width: usize,
    /// Image height, px.
    pub height: usize,
    /// Focal length along x, px.
    pub fx: f64,
    /// Focal length along y, px.
    pub fy: f64,
    /// Principal point x, px.
    pub cx: f64,
    /// Principal point y, px.
    pub cy: f64,
}

impl Intrinsics {
    /// The Kinect v1 depth camera of `robot_model::camera::CameraIntrinsics::kinect_v1`: 640x480,
    /// fx = fy = 580 px, cx = 319.5, cy = 239.5 px.
    pub fn kinect_v1() -> Self {
        let info = robot_model::CameraIntrinsics::kinect_v1();
        Self {
            width: info.width as usize,
            height: info.height as usize,
            fx: info.fx(),
            fy: info.fy(),
            cx: info.cx(),
            cy: info.cy(),
        }
    }

    fn validate(&self) -> Result<(), TrackerError> {
        for (key, value) in [("intrinsics.fx", self.fx), ("intrinsics.fy", self.fy)] {
            positive(key, value)?;
        }
        for (key, value) in [("intrinsics.cx", self.cx), ("intrinsics.cy", self.cy)] {
            if !value.is_finite() {
                return Err(config_error(key, value, "must be finite"));
            }
        }
        if self.width < 3 || self.height < 3 || self.width.checked_mul(self.height).is_none() {
            return Err(config_error(
                "intrinsics.width x height",
                (self.width.min(self.height)) as f64,
                "must be at least 3 x 3 and addressable",
            ));
        }
        Ok(())
    }
}

/// A depth image, row-major, width x height (see [`Intrinsics`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DepthImage<'a> {
    /// 16UC1: millimetres, 0 = invalid.
    Millimetres(&'a [u16]),
    /// 32FC1: metres, NaN (or any non-positive or non-finite value) = invalid.
    Metres(&'a [f32]),
}

impl DepthImage<'_> {
    fn len(&self) -> usize {
        match self {
            Self::Millimetres(data) => data.len(),
            Self::Metres(data) => data.len(),
        }
    }

    /// Writes the depth of every pixel in metres (NaN if invalid) into `out`.
    fn metres_into(&self, out: &mut Vec<f32>) {
        out.clear();
        match self {
            Self::Millimetres(data) => out.extend(data.iter().map(|&mm| {
                if mm == 0 {
                    f32::NAN
                } else {
                    f32::from(mm) * 0.001
                }
            })),
            Self::Metres(data) => out.extend(data.iter().map(|&z| {
                if z.is_finite() && z > 0.0 {
                    z
                } else {
                    f32::NAN
                }
            })),
        }
    }
}

/// Parameters of the per-frame detection.
#[derive(Debug, Clone, PartialEq)]
pub struct DetectorConfig {
    /// Puck radius, m.
    pub puck_radius_m: f64,
    /// Puck height, m.
    pub puck_height_m: f64,
    /// Lowest smoothed height above the floor that counts as puck, m (half the puck height:
    /// the smoothed top-disc edge crosses it where the true edge is).
    pub min_height_m: f64,
    /// Highest smoothed height above the floor that counts as puck, m (taller things are not
    /// pucks).
    pub max_height_m: f64,
    /// Half size of the box filter applied to heights before thresholding, px (2 = 5x5).
    pub smoothing_radius_px: usize,
    /// Floor fit: pixel stride of the points sampled for RANSAC, px.
    pub floor_stride_px: usize,
    /// Floor fit: RANSAC iterations.
    pub floor_iterations: usize,
    /// Floor fit: largest angle between the fitted and the expected floor normal, rad.
    pub floor_max_tilt_rad: f64,
    /// Floor fit: largest distance between the fitted floor and the expected floor (z = 0 in
    /// the base frame) along the normal, at the camera, m.
    pub floor_max_offset_m: f64,
    /// A cluster is a puck if its pixel count is within this factor (either way) of the count
    /// expected for a puck at its range.
    pub area_tolerance: f64,
}

impl Default for DetectorConfig {
    fn default() -> Self {
        Self {
            puck_radius_m: 0.038,
            puck_height_m: 0.025,
            min_height_m: 0.0125,
            max_height_m: 0.040,
            smoothing_radius_px: 2,
            floor_stride_px: 16,
            floor_iterations: 60,
            floor_max_tilt_rad: 10f64.to_radians(),
            floor_max_offset_m: 0.2,
            area_tolerance: 1.7,
        }
    }
}

impl DetectorConfig {
    fn validate(&self) -> Result<(), TrackerError> {
        positive("puck_radius_m", self.puck_radius_m)?;
        positive("puck_height_m", self.puck_height_m)?;
        positive("min_height_m", self.min_height_m)?;
        positive("floor_max_tilt_rad", self.floor_max_tilt_rad)?;
        positive("floor_max_offset_m", self.floor_max_offset_m)?;
        if !(self.max_height_m > self.min_height_m && self.max_height_m.is_finite()) {
            return Err(config_error(
                "max_height_m",
                self.max_height_m,
                "must be finite and above min_height_m",
            ));
        }
        if !(self.area_tolerance >= 1.0 && self.area_tolerance.is_finite()) {
            return Err(config_error(
                "area_tolerance",
                self.area_tolerance,
                "must be finite and at least 1",
            ));
        }
        if self.floor_stride_px == 0 || self.floor_iterations == 0 {
            return Err(config_error(
                "floor_stride_px / floor_iterations",
                0.0,
                "must be positive",
            ));
        }
        Ok(())
    }
}

/// The floor as fitted in one frame, in the camera's optical frame: height of a point p above
/// the floor = normal . p + offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloorPlane {
    /// Unit normal pointing from the floor toward the camera.
    pub normal: Vector3<f64>,
    /// Height of the camera above the floor, m.
    pub offset_m: f64,
    /// Number of RANSAC sample points that agree with the plane.
    pub inliers: usize,
}

/// A puck found in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// Centre of the puck on the floor, base frame, m.
    pub xy_m: [f64; 2],
    /// Pixels of its cluster.
    pub pixels: usize,
}

/// What one frame shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// The fitted floor, `None` if no floor was found (then there are no detections).
    pub floor: Option<FloorPlane>,
    /// The pucks found, in no particular order.
    pub detections: Vec<Detection>,
}

/// Finds pucks in depth images of a camera at a known pose. Keeps its buffers between frames.
#[derive(Debug, Clone)]
pub struct Detector {
    config: DetectorConfig,
    intrinsics: Intrinsics,
    camera_pose: Isometry3<f64>,
    depth: Vec<f32>,
    heights: Vec<f32>,
    row_sums: Vec<f32>,
    row_counts: Vec<f32>,
    labels: Vec<u32>,
}

/// Pixel bookkeeping of one connected component.
struct Cluster {
    pixels: Vec<usize>,
    /// Near the image edge: the puck may be cut by it.
    touches_border: bool,
    /// Next to something taller than a puck (stick, arm): the puck may be partly hidden.
    touches_taller: bool,
}

impl Detector {
    /// A detector for images with `intrinsics` from a camera whose optical frame (z forward, x
    /// right, y down) has `camera_pose` in the base frame (z up, floor z = 0 expected).
    pub fn new(
        config: DetectorConfig,
        intrinsics: Intrinsics,
        camera_pose: Isometry3<f64>,
    ) -> Result<Self, TrackerError> {
        config.validate()?;
        intrinsics.validate()?;
        let height_above_floor = camera_pose.translation.z;
        positive("camera height above the floor", height_above_floor)?;
        Ok(Self {
            config,
            intrinsics,
            camera_pose,
            depth: Vec::new(),
            heights: Vec::new(),
            row_sums: Vec::new(),
            row_counts: Vec::new(),
            labels: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &DetectorConfig {
        &self.config
    }

    /// Finds the floor and the pucks in one image.
    pub fn detect(&mut self, image: DepthImage<'_>) -> Result<Frame, TrackerError> {
        let (w, h) = (self.intrinsics.width, self.intrinsics.height);
        if image.len() != w * h {
            return Err(TrackerError::ImageSize {
                expected: w * h,
                actual: image.len(),
            });
        }
        let mut depth = std::mem::take(&mut self.depth);
        image.metres_into(&mut depth);
        let floor = self.fit_floor(&depth);
        let detections = match floor {
            Some(floor) => self.find_pucks(&depth, &floor),
            None => Vec::new(),
        };
        self.depth = depth;
        Ok(Frame { floor, detections })
    }

    /// Optical-frame ray through pixel (u, v) with unit z.
    fn ray(&self, u: usize, v: usize) -> Vector3<f64> {
        Vector3::new(
            (u as f64 - self.intrinsics.cx) / self.intrinsics.fx,
            (v as f64 - self.intrinsics.cy) / self.intrinsics.fy,
            1.0,
        )
    }

    /// The floor expected from the camera pose (z = 0 in the base frame), optical frame.
    fn prior_floor(&self) -> (Vector3<f64>, f64) {
        let normal = self.camera_pose.rotation.inverse() * Vector3::z();
        (normal, self.camera_pose.translation.z)
    }

    /// RANSAC on a grid of points, constrained by the prior, refined by least squares.
    fn fit_floor(&self, depth: &[f32]) -> Option<FloorPlane> {
        let (w, h) = (self.intrinsics.width, self.intrinsics.height);
        let stride = self.config.floor_stride_px;
        let points: Vec<Vector3<f64>> = (stride / 2..h)
            .step_by(stride)
            .flat_map(|v| (stride / 2..w).step_by(stride).map(move |u| (u, v)))
            .filter_map(|(u, v)| {
                let z = f64::from(depth[v * w + u]);
                z.is_finite().then(|| self.ray(u, v) * z)
            })
            .collect();
        if points.len() < 10 {
            return None;
        }
        let (prior_normal, prior_offset) = self.prior_floor();
        let plausible = |normal: &Vector3<f64>, offset: f64| {
            normal.dot(&prior_normal) >= self.config.floor_max_tilt_rad.cos()
                && (offset - prior_offset).abs() <= self.config.floor_max_offset_m
        };
        // Inlier band: about 3 sigma of the Kinect axial noise plus half a quantisation step.
        let tolerance = |z: f64| 0.004 + 0.0075 * z * z;
        let count_inliers = |normal: &Vector3<f64>, offset: f64| {
            points
                .iter()
                .filter(|p| (normal.dot(p) + offset).abs() <= tolerance(p.z))
                .count()
        };
        let mut best = (
            count_inliers(&prior_normal, prior_offset),
            prior_normal,
            prior_offset,
        );
        let mut rng = SplitMix(0x5eed_f100_u64);
        for _ in 0..self.config.floor_iterations {
            let a = points[rng.below(points.len())];
            let b = points[rng.below(points.len())];
            let c = points[rng.below(points.len())];
            let Some(mut normal) = (b - a).cross(&(c - a)).try_normalize(1e-9) else {
                continue;
            };
            let mut offset = -normal.dot(&a);
            if offset < 0.0 {
                normal = -normal;
                offset = -offset;
            }
            if !plausible(&normal, offset) {
                continue;
            }
            let inliers = count_inliers(&normal, offset);
            if inliers > best.0 {
                best = (inliers, normal, offset);
            }
        }
        let (_, normal, offset) = best;
        let inliers: Vec<&Vector3<f64>> = points
            .iter()
            .filter(|p| (normal.dot(p) + offset).abs() <= tolerance(p.z))
            .collect();
        if inliers.len() < 10 {
            return None;
        }
        let n = inliers.len() as f64;
        let centroid = inliers.iter().fold(Vector3::zeros(), |s, p| s + *p) / n;
        let covariance = inliers.iter().fold(Matrix3::zeros(), |s, p| {
            let d = *p - centroid;
            s + d * d.transpose()
        }) / n;
        let eigen = SymmetricEigen::new(covariance);
        let smallest = eigen.eigenvalues.imin();
        let mut normal = eigen.eigenvectors.column(smallest).into_owned();
        if normal.dot(&prior_normal) < 0.0 {
            normal = -normal;
        }
        let offset = -normal.dot(&centroid);
        (plausible(&normal, offset) && normal.iter().all(|c| c.is_finite())).then_some(FloorPlane {
            normal,
            offset_m: offset,
            inliers: inliers.len(),
        })
    }

    fn find_pucks(&mut self, depth: &[f32], floor: &FloorPlane) -> Vec<Detection> {
        let (w, h) = (self.intrinsics.width, self.intrinsics.height);
        let n = floor.normal;
        // Height above the fitted floor of every valid pixel (NaN stays NaN), in f32: the
        // floor term per column and per row, then one multiply-add per pixel.
        let columns: Vec<f32> = (0..w)
            .map(|u| (n.x * (u as f64 - self.intrinsics.cx) / self.intrinsics.fx) as f32)
            .collect();
        let offset = floor.offset_m as f32;
        self.heights.clear();
        self.heights.resize(w * h, f32::NAN);
        for (v, (out, row_depth)) in self
            .heights
            .chunks_exact_mut(w)
            .zip(depth.chunks_exact(w))
            .enumerate()
        {
            let row = (n.y * (v as f64 - self.intrinsics.cy) / self.intrinsics.fy + n.z) as f32;
            for ((height, &z), &column) in out.iter_mut().zip(row_depth).zip(&columns) {
                *height = z * (column + row) + offset;
            }
        }
        self.smooth_heights();
        let clusters = self.label_clusters();
        let mut detections = Vec::new();
        for cluster in clusters
            .iter()
            .filter(|c| !c.touches_border && !c.touches_taller)
        {
            self.puck_centres(cluster, floor, &mut detections);
        }
        detections
    }

    /// Replaces `heights` by its box-filtered mean over the valid pixels of the window (NaN
    /// where under half of a full window is valid): separable running sums, rows then columns.
    fn smooth_heights(&mut self) {
        let (w, h) = (self.intrinsics.width, self.intrinsics.height);
        let r = self.config.smoothing_radius_px;
        // Window bounds of each column, as indices into a row's prefix sums.
        let bounds: Vec<(usize, usize)> = (0..w)
            .map(|u| (u.saturating_sub(r), (u + r + 1).min(w)))
            .collect();
        self.row_sums.clear();
        self.row_counts.clear();
        let mut prefix = vec![0.0f32; w + 1];
        let mut prefix_count = vec![0.0f32; w + 1];
        for row in self.heights.chunks_exact(w) {
            let (mut sum, mut count) = (0.0f32, 0.0f32);
            for (u, &z) in row.iter().enumerate() {
                let valid = z.is_finite();
                sum += if valid { z } else { 0.0 };
                count += if valid { 1.0 } else { 0.0 };
                prefix[u + 1] = sum;
                prefix_count[u + 1] = count;
            }
            for &(lo, hi) in &bounds {
                self.row_sums.push(prefix[hi] - prefix[lo]);
                self.row_counts.push(prefix_count[hi] - prefix_count[lo]);
            }
        }
        let half_window = ((2 * r + 1) * (2 * r + 1)) as f32 * 0.5;
        let mut sums = vec![0.0f32; w];
        let mut counts = vec![0.0f32; w];
        for v in 0..h {
            let (lo, hi) = (v.saturating_sub(r), (v + r + 1).min(h));
            sums.fill(0.0);
            counts.fill(0.0);
            for k in lo..hi {
                let row = &self.row_sums[k * w..(k + 1) * w];
                let row_counts = &self.row_counts[k * w..(k + 1) * w];
                for ((s, c), (&rs, &rc)) in sums
                    .iter_mut()
                    .zip(counts.iter_mut())
                    .zip(row.iter().zip(row_counts))
                {
                    *s += rs;
                    *c += rc;
                }
            }
            let out = &mut self.heights[v * w..(v + 1) * w];
            for ((o, &s), &c) in out.iter_mut().zip(&sums).zip(&counts) {
                *o = if c >= half_window { s / c } else { f32::NAN };
            }
        }
    }

    /// 4-connected components of the pixels whose smoothed height is in the puck band, with
    /// whether they touch the image edge or something taller than the band.
    fn label_clusters(&mut self) -> Vec<Cluster> {
        let (w, h) = (self.intrinsics.width, self.intrinsics.height);
        let (lo, hi) = (
            self.config.min_height_m as f32,
            self.config.max_height_m as f32,
        );
        self.labels.clear();
        self.labels.extend(
            self.heights
                .iter()
                .map(|&z| u32::from((lo..=hi).contains(&z))),
        );
        // Smoothing leaves the outermost rows and columns invalid: a cluster within them may
        // be cut by the image edge.
        let margin = self.config.smoothing_radius_px + 1;
        let mut clusters = Vec::new();
        let mut stack = Vec::new();
        for start in 0..w * h {
            if self.labels[start] != 1 {
                continue;
            }
            self.labels[start] = 2;
            stack.push(start);
            let mut cluster = Cluster {
                pixels: Vec::new(),
                touches_border: false,
                touches_taller: false,
            };
            while let Some(i) = stack.pop() {
                cluster.pixels.push(i);
                let (u, v) = (i % w, i / w);
                if u < margin || v < margin || u + margin >= w || v + margin >= h {
                    cluster.touches_border = true;
                }
                let neighbours = [
                    (u > 0).then(|| i - 1),
                    (u + 1 < w).then(|| i + 1),
                    (v > 0).then(|| i - w),
                    (v + 1 < h).then(|| i + w),
                ];
                for j in neighbours.into_iter().flatten() {
                    if self.labels[j] == 1 {
                        self.labels[j] = 2;
                        stack.push(j);
                    } else if self.heights[j] > hi {
                        cluster.touches_taller = true;
                    }
                }
            }
            clusters.push(cluster);
        }
        clusters
    }

    /// The puck centres of a cluster: one if it has a puck's size, two if it has two pucks'
    /// size (pucks in contact merge into one cluster; it is split by 2-means), else none.
    ///
    /// Each pixel's ray is cut with the top plane (floor + puck height); the cut points cover
    /// the top disc plus the side wall seen down to `min_height_m`, which the top-plane cut
    /// stretches toward the camera's nadir into a stadium of length
    /// d = (height - min_height) tan(theta). Its centroid lies d/2 from the axis, which is
    /// added back.
    fn puck_centres(&self, cluster: &Cluster, floor: &FloorPlane, out: &mut Vec<Detection>) {
        let w = self.intrinsics.width;
        let n = floor.normal;
        let top = self.config.puck_height_m;
        let mut points = Vec::with_capacity(cluster.pixels.len());
        for &i in &cluster.pixels {
            let ray = self.ray(i % w, i / w);
            let along = n.dot(&ray);
            if along.is_nan() || along >= 0.0 {
                return;
            }
            points.push(ray * ((top - floor.offset_m) / along));
        }
        let all = Blob::of(&points);
        let single = self.expected_pixels(&all, floor);
        let tol = self.config.area_tolerance;
        let fits = |ratio: f64| ratio >= 1.0 / tol && ratio <= tol;
        let count = points.len() as f64;
        if fits(count / single) {
            out.extend(self.centre(&all, floor, points.len()));
        } else if fits(count / (2.0 * single)) {
            // 2-means, seeded at the extremes along the blob's longest axis.
            let covariance = points.iter().fold(Matrix3::zeros(), |s, p| {
                let d = p - all.centroid;
                s + d * d.transpose()
            });
            let eigen = SymmetricEigen::new(covariance);
            let axis = eigen
                .eigenvectors
                .column(eigen.eigenvalues.imax())
                .into_owned();
            let spread = (eigen.eigenvalues.max() / count).max(0.0).sqrt();
            let mut seeds = [all.centroid - axis * spread, all.centroid + axis * spread];
            let mut halves = [Vec::new(), Vec::new()];
            for _ in 0..5 {
                halves.iter_mut().for_each(Vec::clear);
                for p in &points {
                    let nearer =
                        usize::from((p - seeds[1]).norm_squared() < (p - seeds[0]).norm_squared());
                    halves[nearer].push(*p);
                }
                if halves.iter().any(Vec::is_empty) {
                    return;
                }
                seeds = [Blob::of(&halves[0]).centroid, Blob::of(&halves[1]).centroid];
            }
            for half in &halves {
                out.extend(self.centre(&Blob::of(half), floor, half.len()));
            }
        }
    }

    /// Pixels a single puck covers at the blob's range and direction.
    fn expected_pixels(&self, blob: &Blob, floor: &FloorPlane) -> f64 {
        let (_, stretch) = self.stretch(blob, floor);
        let r = self.config.puck_radius_m;
        (std::f64::consts::PI * r * r + 2.0 * r * stretch) * self.intrinsics.fx * self.intrinsics.fy
            / (blob.centroid.z * blob.centroid.z)
    }

    /// The horizontal direction from the camera's nadir to the blob (unit, or zero under the
    /// camera) and the stadium length d of the module docs.
    fn stretch(&self, blob: &Blob, floor: &FloorPlane) -> (Vector3<f64>, f64) {
        let n = floor.normal;
        let top = self.config.puck_height_m;
        let camera_height = floor.offset_m - top;
        let nadir = -n * camera_height;
        let outward = blob.centroid - nadir;
        let outward = outward - n * n.dot(&outward);
        let horizontal = outward.norm();
        let direction = if horizontal > 1e-9 {
            outward / horizontal
        } else {
            Vector3::zeros()
        };
        (
            direction,
            (top - self.config.min_height_m) * horizontal / camera_height,
        )
    }

    /// The base-frame centre of a one-puck blob.
    fn centre(&self, blob: &Blob, floor: &FloorPlane, pixels: usize) -> Option<Detection> {
        let (direction, stretch) = self.stretch(blob, floor);
        let centre = self
            .camera_pose
            .transform_point(&Point3::from(blob.centroid + direction * (0.5 * stretch)));
        (centre.x.is_finite() && centre.y.is_finite()).then_some(Detection {
            xy_m: [centre.x, centre.y],
            pixels,
        })
    }
}

/// Centroid of top-plane points (optical frame; its z is their mean optical depth).
struct Blob {
    centroid: Vector3<f64>,
}

impl Blob {
    fn of(points: &[Vector3<f64>]) -> Self {
        let n = points.len().max(1) as f64;
        Self {
            centroid: points.iter().fold(Vector3::zeros(), |s, p| s + p) / n,
        }
    }
}

fn positive(key: &'static str, value: f64) -> Result<(), TrackerError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(config_error(key, value, "must be positive and finite"))
    }
}

fn config_error(key: &'static str, value: f64, reason: &'static str) -> TrackerError {
    TrackerError::Config { key, value, reason }
}

/// A tiny deterministic generator for RANSAC samples (SplitMix64).
struct SplitMix(u64);

impl SplitMix {
    fn below(&mut self, n: usize) -> usize {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z % n as u64) as usize
    }
}
