//! From the planar tool pose the controllers speak (x, y, yaw on the table, at a height, tool
//! pointing down) to the flange pose the inverse kinematics takes, and back.
//!
//! ```text
//! table ──base mount──▶ UR base ──forward(q)──▶ flange ──tool offset──▶ TCP (grasp point)
//! ```

use nalgebra::{Matrix3, Vector3};

use super::Transform;
use crate::Pose2;
use crate::math::{atan2, cos, sin};

/// Where an arm's base stands in the table frame (on the table surface, z up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmMount {
    /// x, y, yaw of the base in the table frame.
    pub base: Pose2,
}

/// The TCP (the held tool's grasp point) in the flange frame: the gripper's geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToolOffset {
    /// Translation in the flange frame (m); z along the flange normal.
    pub pos: [f64; 3],
    /// Rotation about the flange normal (rad).
    pub yaw: f64,
}

impl ToolOffset {
    /// No offset: the TCP is the flange.
    pub const NONE: ToolOffset = ToolOffset {
        pos: [0.0; 3],
        yaw: 0.0,
    };

    fn transform(&self) -> Transform {
        Transform::from_yaw(
            self.yaw,
            Vector3::new(self.pos[0], self.pos[1], self.pos[2]),
        )
    }
}

impl ArmMount {
    fn transform(&self) -> Transform {
        Transform::from_yaw(self.base.yaw, Vector3::new(self.base.x, self.base.y, 0.0))
    }

    /// The TCP pose in the table frame for a planar pose at `height`, tool pointing down:
    /// x axis at `yaw` in the table plane, z axis straight down.
    pub fn tcp_in_table(pose: &Pose2, height: f64) -> Transform {
        let (s, c) = (sin(pose.yaw), cos(pose.yaw));
        Transform {
            rot: Matrix3::new(c, s, 0.0, s, -c, 0.0, 0.0, 0.0, -1.0),
            pos: Vector3::new(pose.x, pose.y, height),
        }
    }

    /// The flange pose in this arm's base frame that puts the TCP at `pose`, `height`.
    pub fn flange_target(&self, offset: &ToolOffset, pose: &Pose2, height: f64) -> Transform {
        self.transform()
            .inverse()
            .then(&Self::tcp_in_table(pose, height))
            .then(&offset.transform().inverse())
    }

    /// The TCP in the table frame for a flange pose in the base frame.
    pub fn tcp_from_flange(&self, offset: &ToolOffset, flange: &Transform) -> Transform {
        self.transform().then(flange).then(&offset.transform())
    }

    /// The planar pose and height of a TCP (table frame): yaw of its x axis in the table plane.
    pub fn planar(tcp_in_table: &Transform) -> (Pose2, f64) {
        let r = &tcp_in_table.rot;
        (
            Pose2::new(
                tcp_in_table.pos.x,
                tcp_in_table.pos.y,
                atan2(r[(1, 0)], r[(0, 0)]),
            ),
            tcp_in_table.pos.z,
        )
    }
}
