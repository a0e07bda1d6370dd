//! `sensor_msgs`: [`JointState`], [`Image`], [`CameraInfo`], [`RegionOfInterest`] and
//! [`CompressedImage`] (a part of `visualization_msgs/Marker`).

use serde::{Deserialize, Serialize};

use crate::std_msgs::Header;
use crate::validate::{empty_or_length, finite, length, names};
use crate::{Validate, ValidationError, ros_message};

/// `sensor_msgs/JointState`: the arm's measured joint values (`/joint_states`); each array holds
/// one value per name, or is empty when not measured.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointState {
    /// Time of the measurement.
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Joint positions (rad).
    pub position: Vec<f64>,
    /// Joint velocities (rad/s).
    pub velocity: Vec<f64>,
    /// Joint efforts (N m).
    pub effort: Vec<f64>,
}

/// `sensor_msgs/Image`: an uncompressed image; the depth path uses encoding `16UC1`
/// (millimetres, 0 = no reading).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Image {
    /// Acquisition time; `frame_id` is the camera's optical frame.
    pub header: Header,
    /// Rows.
    pub height: u32,
    /// Columns.
    pub width: u32,
    /// Pixel encoding, e.g. `16UC1`, `mono8`, `rgb8`.
    pub encoding: String,
    /// 1 if multi-byte pixel values are big endian, else 0.
    pub is_bigendian: u8,
    /// Bytes per row, padding included.
    pub step: u32,
    /// `step * height` bytes, row by row.
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}

impl Image {
    /// Bytes per pixel of the common encodings (`None` for others, e.g. Bayer or YUV).
    pub fn bytes_per_pixel(&self) -> Option<u32> {
        Some(match self.encoding.as_str() {
            "mono8" | "8UC1" | "8SC1" => 1,
            "mono16" | "16UC1" | "16SC1" => 2,
            "rgb8" | "bgr8" | "8UC3" => 3,
            "rgba8" | "bgra8" | "8UC4" | "32FC1" | "32SC1" => 4,
            "rgb16" | "bgr16" | "16UC3" => 6,
            "rgba16" | "bgra16" | "16UC4" | "64FC1" => 8,
            _ => return None,
        })
    }
}

/// `sensor_msgs/CompressedImage`: an encoded image (`format` e.g. `png`, `jpeg`); here only as
/// the (empty) texture of a `visualization_msgs/Marker`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompressedImage {
    /// Acquisition time and the camera's frame.
    pub header: Header,
    /// The encoding of `data`.
    pub format: String,
    /// The encoded image.
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}

/// `sensor_msgs/RegionOfInterest`: a rectangle of an image; all zero means the full image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionOfInterest {
    /// Leftmost column.
    pub x_offset: u32,
    /// Topmost row.
    pub y_offset: u32,
    /// Rows.
    pub height: u32,
    /// Columns.
    pub width: u32,
    /// Whether a rectified image of this region is wanted.
    pub do_rectify: bool,
}

/// `sensor_msgs/CameraInfo`: the calibration of a camera (`depth/camera_info`). `k`, `r` and `p`
/// are fixed-size arrays, serialised without a length.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraInfo {
    /// Time of the image this describes; `frame_id` is the camera's optical frame.
    pub header: Header,
    /// Image rows at calibration.
    pub height: u32,
    /// Image columns at calibration.
    pub width: u32,
    /// Distortion model, e.g. `plumb_bob` (5 coefficients in `d`).
    pub distortion_model: String,
    /// Distortion coefficients.
    pub d: Vec<f64>,
    /// Intrinsic matrix, row-major 3x3: `[fx 0 cx; 0 fy cy; 0 0 1]`, pixels.
    pub k: [f64; 9],
    /// Rectification rotation, row-major 3x3.
    pub r: [f64; 9],
    /// Projection matrix, row-major 3x4: `[fx' 0 cx' Tx; 0 fy' cy' Ty; 0 0 1 0]`.
    pub p: [f64; 12],
    /// Horizontal binning (0 or 1: none).
    pub binning_x: u32,
    /// Vertical binning (0 or 1: none).
    pub binning_y: u32,
    /// Region of the full image this data covers.
    pub roi: RegionOfInterest,
}

impl Validate for JointState {
    /// Distinct, non-empty names; positions, velocities and efforts either empty or one per
    /// name, all finite.
    fn validate(&self) -> Result<(), ValidationError> {
        names("name", &self.name)?;
        for (field, values) in [
            ("position", &self.position),
            ("velocity", &self.velocity),
            ("effort", &self.effort),
        ] {
            empty_or_length(field, self.name.len(), values.len())?;
            finite(field, values)?;
        }
        Ok(())
    }
}

impl Validate for Image {
    /// A named encoding, `is_bigendian` 0 or 1, `data` of `step * height` bytes, and for the
    /// encodings [`Image::bytes_per_pixel`] knows, rows of at least `width` pixels.
    fn validate(&self) -> Result<(), ValidationError> {
        if self.encoding.is_empty() {
            return Err(ValidationError::Empty {
                field: "encoding".into(),
            });
        }
        if self.is_bigendian > 1 {
            return Err(ValidationError::OutOfRange {
                field: "is_bigendian".into(),
                value: self.is_bigendian.to_string(),
                expected: "0 or 1",
            });
        }
        if let Some(bytes) = self.bytes_per_pixel()
            && u64::from(self.step) < u64::from(self.width) * u64::from(bytes)
        {
            return Err(ValidationError::OutOfRange {
                field: "step".into(),
                value: self.step.to_string(),
                expected: "at least width * bytes per pixel",
            });
        }
        let expected = u64::from(self.step) * u64::from(self.height);
        match usize::try_from(expected) {
            Ok(expected) => length("data", expected, self.data.len()),
            Err(_) => Err(ValidationError::Length {
                field: "data".into(),
                expected: expected.to_string(),
                actual: self.data.len(),
            }),
        }
    }
}

impl Validate for CameraInfo {
    /// Finite `d`, `k`, `r`, `p`; as many distortion coefficients as `plumb_bob` (5),
    /// `rational_polynomial` (8) or `equidistant` (4) take; a region of interest inside the
    /// image.
    fn validate(&self) -> Result<(), ValidationError> {
        let coefficients = match self.distortion_model.as_str() {
            "plumb_bob" => Some(5),
            "rational_polynomial" => Some(8),
            "equidistant" => Some(4),
            _ => None,
        };
        if let Some(coefficients) = coefficients {
            length("d", coefficients, self.d.len())?;
        }
        finite("d", &self.d)?;
        finite("k", &self.k)?;
        finite("r", &self.r)?;
        finite("p", &self.p)?;
        let roi = &self.roi;
        let right = u64::from(roi.x_offset) + u64::from(roi.width);
        let bottom = u64::from(roi.y_offset) + u64::from(roi.height);
        if right > u64::from(self.width) || bottom > u64::from(self.height) {
            return Err(ValidationError::OutOfRange {
                field: "roi".into(),
                value: format!(
                    "{}x{} at ({}, {})",
                    roi.width, roi.height, roi.x_offset, roi.y_offset
                ),
                expected: "inside the width x height image",
            });
        }
        Ok(())
    }
}

ros_message!(
    JointState,
    "sensor_msgs",
    "msg",
    "JointState",
    "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e",
    "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
    [Header]
);
ros_message!(
    Image,
    "sensor_msgs",
    "msg",
    "Image",
    "RIHS01_d31d41a9a4c4bc8eae9be757b0beed306564f7526c88ea6a4588fb9582527d47",
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\nuint8[] data\n",
    [Header]
);
ros_message!(
    CompressedImage,
    "sensor_msgs",
    "msg",
    "CompressedImage",
    "RIHS01_15640771531571185e2efc8a100baf923961a4d15d5569652e6cb6691e8e371a",
    "std_msgs/Header header\nstring format\nuint8[] data\n",
    [Header]
);
ros_message!(
    RegionOfInterest,
    "sensor_msgs",
    "msg",
    "RegionOfInterest",
    "RIHS01_ad16bcba5f9131dcdba6fbded19f726f5440e3c513b4fb586dd3027eeed8abb1",
    "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n",
    []
);
ros_message!(
    CameraInfo,
    "sensor_msgs",
    "msg",
    "CameraInfo",
    "RIHS01_b3dfd68ff46c9d56c80fd3bd4ed22c7a4ddce8c8348f2f59c299e73118e7e275",
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\nfloat64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\nsensor_msgs/RegionOfInterest roi\n",
    [Header, RegionOfInterest]
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_size_must_match_step_and_height() {
        let mut image = Image {
            height: 2,
            width: 3,
            encoding: "16UC1".into(),
            step: 6,
            data: vec![0; 12],
            ..Image::default()
        };
        assert_eq!(image.validate(), Ok(()));
        image.step = 5;
        image.data.truncate(10);
        assert!(matches!(
            image.validate(),
            Err(ValidationError::OutOfRange { .. })
        ));
        image.step = 6;
        assert!(matches!(
            image.validate(),
            Err(ValidationError::Length { .. })
        ));
    }

    #[test]
    fn camera_info_checks_distortion_and_roi() {
        let mut info = CameraInfo {
            height: 480,
            width: 640,
            distortion_model: "plumb_bob".into(),
            d: vec![0.0; 5],
            ..CameraInfo::default()
        };
        assert_eq!(info.validate(), Ok(()));
        info.roi.x_offset = 600;
        info.roi.width = 41;
        assert!(matches!(
            info.validate(),
            Err(ValidationError::OutOfRange { .. })
        ));
        info.roi = RegionOfInterest::default();
        info.k[4] = f64::NAN;
        assert!(matches!(
            info.validate(),
            Err(ValidationError::NotFinite { .. })
        ));
        info.d.pop();
        assert!(matches!(
            info.validate(),
            Err(ValidationError::Length { .. })
        ));
    }

    #[test]
    fn joint_state_arrays_are_empty_or_full() {
        let mut state = JointState {
            name: vec!["a".into(), "b".into()],
            position: vec![0.0, 1.0],
            ..JointState::default()
        };
        assert_eq!(state.validate(), Ok(()));
        state.velocity = vec![0.0];
        assert!(matches!(
            state.validate(),
            Err(ValidationError::Length { .. })
        ));
    }
}
