//! Plane geometry in the table frame (x towards the right arm, y away from the robots; metres,
//! radians).

use core::ops::{Add, Sub};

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

    /// Unit vector at angle `a` (rad) from +x.
    pub fn from_angle(a: f64) -> Vec2 {
        Vec2::new(crate::math::cos(a), crate::math::sin(a))
    }

    /// `k · self`
    pub fn scale(self, k: f64) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
    /// Dot product.
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }
    /// z of the cross product (positive when `o` is anticlockwise of `self`).
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }
    /// Length.
    pub fn norm(self) -> f64 {
        crate::math::sqrt(self.dot(self))
    }
    /// Angle from +x (rad).
    pub fn angle(self) -> f64 {
        crate::math::atan2(self.y, self.x)
    }
    /// Unit vector, or `None` for a (near-)zero vector.
    pub fn normalized(self) -> Option<Vec2> {
        let n = self.norm();
        (n > 1e-15).then(|| self.scale(1.0 / n))
    }
    /// Rotated by `a` (rad) anticlockwise.
    pub fn rotated(self, a: f64) -> Vec2 {
        let (s, c) = (crate::math::sin(a), crate::math::cos(a));
        Vec2::new(c * self.x - s * self.y, s * self.x + c * self.y)
    }
    /// Perpendicular, 90° anticlockwise.
    pub fn perp(self) -> Vec2 {
        Vec2::new(-self.y, self.x)
    }
    /// Distance to `o`.
    pub fn distance(self, o: Vec2) -> f64 {
        self.sub(o).norm()
    }
}

impl core::ops::Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}

impl core::ops::Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}

impl core::ops::Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2::new(-self.x, -self.y)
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

    /// A point of this pose's frame, in the parent frame.
    pub fn apply(&self, p: Vec2) -> Vec2 {
        p.rotated(self.yaw).add(self.position())
    }

    /// A direction of this pose's frame, in the parent frame.
    pub fn apply_dir(&self, v: Vec2) -> Vec2 {
        v.rotated(self.yaw)
    }

    /// A point of the parent frame, in this pose's frame.
    pub fn inverse_apply(&self, p: Vec2) -> Vec2 {
        p.sub(self.position()).rotated(-self.yaw)
    }
}
