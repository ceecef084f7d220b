//! Rigid transforms (rotation matrix + translation) and UR's rotation-vector pose form.

use nalgebra::{Matrix3, Vector3};

use crate::math::{acos, atan2, cos, sin, sqrt};

/// A rigid transform: `x_parent = rot · x_child + pos`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Rotation (orthonormal, det +1).
    pub rot: Matrix3<f64>,
    /// Translation (m).
    pub pos: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// The identity.
    pub const IDENTITY: Transform = Transform {
        rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        pos: Vector3::new(0.0, 0.0, 0.0),
    };

    /// `self ∘ other` (apply `other` first).
    pub fn then(&self, other: &Transform) -> Transform {
        Transform {
            rot: self.rot * other.rot,
            pos: self.rot * other.pos + self.pos,
        }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Transform {
        let rt = self.rot.transpose();
        Transform {
            rot: rt,
            pos: -(rt * self.pos),
        }
    }

    /// A rotation about z by `yaw` with translation `pos`.
    pub fn from_yaw(yaw: f64, pos: Vector3<f64>) -> Transform {
        let (s, c) = (sin(yaw), cos(yaw));
        Transform {
            rot: Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
            pos,
        }
    }

    /// From UR's pose form: position and rotation vector (axis × angle, rad).
    pub fn from_pose(pose: &[f64; 6]) -> Transform {
        Transform {
            rot: rotation_from_vector(Vector3::new(pose[3], pose[4], pose[5])),
            pos: Vector3::new(pose[0], pose[1], pose[2]),
        }
    }

    /// To UR's pose form: position and rotation vector, angle in `[0, π]`.
    pub fn to_pose(&self) -> [f64; 6] {
        let rv = rotation_to_vector(&self.rot);
        [self.pos.x, self.pos.y, self.pos.z, rv.x, rv.y, rv.z]
    }

    /// Largest absolute difference of position (m) and of rotation-matrix entries.
    pub fn distance(&self, other: &Transform) -> (f64, f64) {
        let dp = (self.pos - other.pos).amax();
        let dr = (self.rot - other.rot).amax();
        (dp, dr)
    }
}

/// Rodrigues' formula.
pub fn rotation_from_vector(v: Vector3<f64>) -> Matrix3<f64> {
    let theta = sqrt(v.dot(&v));
    if theta < 1e-12 {
        // First order: exact to rounding for such small angles.
        return Matrix3::new(1.0, -v.z, v.y, v.z, 1.0, -v.x, -v.y, v.x, 1.0);
    }
    let a = v / theta;
    let (s, c) = (sin(theta), cos(theta));
    let k = Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0);
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}

/// The rotation vector of a rotation matrix, robust near 0 and near π.
pub fn rotation_to_vector(r: &Matrix3<f64>) -> Vector3<f64> {
    let c = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    // sin θ · axis, from the skew-symmetric part.
    let s_axis = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    let s = sqrt(s_axis.dot(&s_axis));
    let theta = atan2(s, c);
    if s > 1e-6 {
        return s_axis * (theta / s);
    }
    if c > 0.0 {
        return s_axis; // θ ≈ 0: θ / sin θ ≈ 1
    }
    // θ ≈ π: a aᵀ = ((R + Rᵀ)/2 − cos θ I) / (1 − cos θ).
    let sym = (r + r.transpose()) * 0.5;
    let aat = (sym - Matrix3::identity() * c) / (1.0 - c);
    let i = (0..3)
        .max_by(|&i, &j| aat[(i, i)].total_cmp(&aat[(j, j)]))
        .unwrap_or(0);
    let ai = sqrt(aat[(i, i)].max(0.0));
    let mut a = Vector3::new(aat[(i, 0)], aat[(i, 1)], aat[(i, 2)]) / ai;
    if a.dot(&s_axis) < 0.0 {
        a = -a;
    }
    let theta = if s == 0.0 { acos(c) } else { theta };
    a * theta
}
