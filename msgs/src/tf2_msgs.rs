//! `tf2_msgs`: [`TFMessage`], what `/tf` and `/tf_static` carry.

use serde::{Deserialize, Serialize};

use crate::geometry_msgs::TransformStamped;
use crate::validate::finite;
use crate::{Validate, ValidationError, ros_message};

/// `tf2_msgs/TFMessage`: a batch of transforms (edges of the tf tree).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TFMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}

impl Validate for TFMessage {
    /// Every transform names both frames and has finite numbers.
    fn validate(&self) -> Result<(), ValidationError> {
        for (i, t) in self.transforms.iter().enumerate() {
            if t.header.frame_id.is_empty() {
                return Err(ValidationError::Empty {
                    field: format!("transforms[{i}].header.frame_id"),
                });
            }
            if t.child_frame_id.is_empty() {
                return Err(ValidationError::Empty {
                    field: format!("transforms[{i}].child_frame_id"),
                });
            }
            let (v, q) = (&t.transform.translation, &t.transform.rotation);
            finite(
                format_args!("transforms[{i}].transform"),
                &[v.x, v.y, v.z, q.x, q.y, q.z, q.w],
            )?;
        }
        Ok(())
    }
}

ros_message!(
    TFMessage,
    "tf2_msgs",
    "msg",
    "TFMessage",
    "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087",
    "geometry_msgs/TransformStamped[] transforms\n",
    [TransformStamped]
);
