//! Plane geometry in the table frame (x towards the right arm, y away from the robots; metres,
//! radians).

/// A point or a vector in the plane.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Vec2 {
    /// x (m)
    pub x: f64,
    /// y (m)
    pub y: f64,
}

// SAFETY: `#[repr(C)]` of two f64, valid for every bit pattern.
unsafe impl crate::Plain for Vec2 {}

impl Vec2 {
    /// The origin.
    pub const ZERO: Vec2 = Vec2 { x: 0.0, y: 0.0 };

    /// A vector from its components.
    pub const fn new(x: f64, y: f64) -> Vec2 {
        Vec2 { x, y }
    }
}

/// A planar pose: position and heading (yaw about +z, counter-clockwise from +x).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Pose2 {
    /// x (m)
    pub x: f64,
    /// y (m)
    pub y: f64,
    /// heading (rad)
    pub yaw: f64,
}

// SAFETY: `#[repr(C)]` of three f64, valid for every bit pattern.
unsafe impl crate::Plain for Pose2 {}

impl Pose2 {
    /// The identity pose.
    pub const IDENTITY: Pose2 = Pose2 {
        x: 0.0,
        y: 0.0,
        yaw: 0.0,
    };

    /// A pose from position and heading.
    pub const fn new(x: f64, y: f64, yaw: f64) -> Pose2 {
        Pose2 { x, y, yaw }
    }

    /// The position part.
    pub const fn position(&self) -> Vec2 {
        Vec2 {
            x: self.x,
            y: self.y,
        }
    }
}
