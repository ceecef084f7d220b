//! UR3 (CB3) and UR3e kinematics from UR's published DH parameters: forward kinematics, the
//! closed-form inverse with all eight branches, the branch nearest the current joints, and typed
//! singularities (never NaN).
//!
//! Frames: standard DH, UR's base frame (z up through joint 1) to the tool flange. The TCP of a
//! held tool is the flange composed with a tool offset (see [`planar`]).
//!
//! The eight branches are indexed `shoulder · 4 + wrist · 2 + elbow`, each bit choosing the second
//! of the two solutions of joint 1, joint 5 and joint 3.
//!
//! Singularities are where the inverse stops being a function: the wrist centre on joint 1's
//! plane (shoulder, the two joint-1 branches merge), joint 5 at 0 or π (wrist, joints 4 and 6
//! align), joint 3 at 0 or π (elbow, the arm stretched or folded). Within a tolerance of one the
//! nearest branch is refused with [`IkError`] instead of returning joints that jump.

pub mod planar;
mod transform;

pub use transform::{Transform, rotation_from_vector, rotation_to_vector};

use core::f64::consts::{PI, TAU};

use nalgebra::{Matrix3, Vector3};

use crate::math::{abs, acos, asin, atan2, cos, sin, sqrt, wrap_angle};

/// Six joint angles (rad), base to wrist 3.
pub type Joints = [f64; 6];

/// The non-zero DH parameters of a UR arm (m); α = (π/2, 0, 0, π/2, −π/2, 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DhParams {
    /// Base to shoulder height.
    pub d1: f64,
    /// Upper arm (negative in UR's convention).
    pub a2: f64,
    /// Forearm (negative in UR's convention).
    pub a3: f64,
    /// Shoulder offset to wrist 1.
    pub d4: f64,
    /// Wrist 1 to wrist 2.
    pub d5: f64,
    /// Wrist 2 to flange.
    pub d6: f64,
}

/// sin α and cos α of the six joints, exact (no `cos(π/2) = 6e-17`).
const SIN_ALPHA: [f64; 6] = [1.0, 0.0, 0.0, 1.0, -1.0, 0.0];
const COS_ALPHA: [f64; 6] = [0.0, 1.0, 1.0, 0.0, 0.0, 1.0];

/// A UR arm model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UrModel {
    /// UR3 on a CB3 controller.
    Ur3,
    /// UR3e.
    Ur3e,
}

impl UrModel {
    /// UR's published DH parameters.
    pub const fn dh(self) -> DhParams {
        match self {
            UrModel::Ur3 => DhParams {
                d1: 0.1519,
                a2: -0.24365,
                a3: -0.21325,
                d4: 0.11235,
                d5: 0.08535,
                d6: 0.0819,
            },
            UrModel::Ur3e => DhParams {
                d1: 0.15185,
                a2: -0.24355,
                a3: -0.2132,
                d4: 0.13105,
                d5: 0.08535,
                d6: 0.0921,
            },
        }
    }
}

impl DhParams {
    fn d(&self, i: usize) -> f64 {
        [self.d1, 0.0, 0.0, self.d4, self.d5, self.d6][i]
    }
    fn a(&self, i: usize) -> f64 {
        [0.0, self.a2, self.a3, 0.0, 0.0, 0.0][i]
    }

    /// The DH transform of joint `i` (0-based) at angle `theta`.
    pub fn joint_transform(&self, i: usize, theta: f64) -> Transform {
        let (st, ct) = (sin(theta), cos(theta));
        let (sa, ca) = (SIN_ALPHA[i], COS_ALPHA[i]);
        let (a, d) = (self.a(i), self.d(i));
        Transform {
            rot: Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca),
            pos: Vector3::new(a * ct, a * st, d),
        }
    }

    /// Forward kinematics: the flange in the base frame.
    pub fn forward(&self, q: &Joints) -> Transform {
        let mut t = Transform::IDENTITY;
        for (i, &qi) in q.iter().enumerate() {
            t = t.then(&self.joint_transform(i, qi));
        }
        t
    }
}

/// Why no joint solution is returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IkError {
    /// The pose is out of the arm's reach.
    Unreachable,
    /// The wrist centre is (nearly) in the plane of joints 1 and 2.
    ShoulderSingular,
    /// Joint 5 is (nearly) 0 or π: joints 4 and 6 align.
    WristSingular,
    /// Joint 3 is (nearly) 0 or π: the arm is stretched or folded.
    ElbowSingular,
    /// The pose holds NaN or infinity.
    NotFinite,
}

impl core::fmt::Display for IkError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            IkError::Unreachable => "pose out of reach",
            IkError::ShoulderSingular => "shoulder singularity: no safe solution",
            IkError::WristSingular => "wrist singularity: no safe solution",
            IkError::ElbowSingular => "elbow singularity: no safe solution",
            IkError::NotFinite => "pose is not finite",
        })
    }
}

/// How close to a singularity the inverse refuses to answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularityMargins {
    /// Minimum distance (m) of the wrist centre from the shoulder-singular cylinder,
    /// `sqrt(r² − d4²)` with `r` the wrist centre's distance from joint 1's axis.
    pub shoulder: f64,
    /// Minimum `|sin q5|`.
    pub wrist: f64,
    /// Minimum `|sin q3|`.
    pub elbow: f64,
}

impl Default for SingularityMargins {
    /// About 1 cm at the shoulder, 1.7° at the wrist and the elbow: close enough to use the
    /// workspace, far enough that joint speeds near the limit stay bounded.
    fn default() -> Self {
        SingularityMargins {
            shoulder: 0.01,
            wrist: 0.03,
            elbow: 0.03,
        }
    }
}

/// All eight branches of the inverse: joints (each wrapped to (−π, π]) and each branch's status.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolutions {
    /// Joints of each branch (meaningful where the status is `Ok`; finite always).
    pub q: [Joints; 8],
    /// Status of each branch.
    pub status: [Result<(), IkError>; 8],
}

impl DhParams {
    /// Every branch of the inverse for the flange pose `target` (base frame).
    pub fn inverse_all(&self, target: &Transform, margins: &SingularityMargins) -> IkSolutions {
        let mut out = IkSolutions {
            q: [[0.0; 6]; 8],
            status: [Err(IkError::Unreachable); 8],
        };
        let finite =
            target.pos.iter().all(|v| v.is_finite()) && target.rot.iter().all(|v| v.is_finite());
        if !finite {
            out.status = [Err(IkError::NotFinite); 8];
            return out;
        }
        let p = target.pos;
        let (x6, y6, z6) = (
            target.rot.column(0).into_owned(),
            target.rot.column(1).into_owned(),
            target.rot.column(2).into_owned(),
        );
        // Wrist centre (origin of frame 5).
        let p5 = p - z6 * self.d6;
        let r2 = p5.x * p5.x + p5.y * p5.y;
        let d4 = self.d4;
        if r2 < d4 * d4 {
            return out; // inside the shoulder cylinder: unreachable
        }
        let shoulder_margin = sqrt(r2 - d4 * d4);
        let psi = atan2(p5.y, p5.x);
        let phi = asin((d4 / sqrt(r2)).clamp(-1.0, 1.0));
        let q1s = [wrap_angle(psi + phi), wrap_angle(psi + PI - phi)];
        for (si, &q1) in q1s.iter().enumerate() {
            let (s1, c1) = (sin(q1), cos(q1));
            // z1 = (s1, −c1, 0): p·z1 = d4 + d6 cos q5.
            let c5 = (p.x * s1 - p.y * c1 - d4) / self.d6;
            if abs(c5) > 1.0 + 1e-12 {
                continue; // this shoulder branch cannot reach: status stays Unreachable
            }
            let c5 = c5.clamp(-1.0, 1.0);
            let a5 = acos(c5);
            for (wi, q5) in [a5, -a5].into_iter().enumerate() {
                let s5 = sin(q5);
                // x6·z1 = cos q6 sin q5, y6·z1 = −sin q6 sin q5.
                let xz = x6.x * s1 - x6.y * c1;
                let yz = y6.x * s1 - y6.y * c1;
                let q6 = if abs(s5) > 1e-12 {
                    atan2(-yz / s5, xz / s5)
                } else {
                    0.0
                };
                // Frame 4 in frame 1: the planar 3R problem of joints 2, 3, 4.
                let t01 = self.joint_transform(0, q1);
                let t45 = self.joint_transform(4, q5);
                let t56 = self.joint_transform(5, q6);
                let t14 = t01.inverse().then(target).then(&t45.then(&t56).inverse());
                let (px, py) = (t14.pos.x, t14.pos.y);
                let (a2, a3) = (self.a2, self.a3);
                let c3 = (px * px + py * py - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
                let reachable = abs(c3) <= 1.0 + 1e-12;
                let c3 = c3.clamp(-1.0, 1.0);
                let a3ang = acos(c3);
                let q234 = atan2(t14.rot[(1, 0)], t14.rot[(0, 0)]);
                for (ei, q3) in [a3ang, -a3ang].into_iter().enumerate() {
                    let s3 = sin(q3);
                    let q2 = atan2(py, px) - atan2(a3 * s3, a2 + a3 * c3);
                    let q4 = q234 - q2 - q3;
                    let idx = si * 4 + wi * 2 + ei;
                    out.q[idx] = [q1, wrap_angle(q2), q3, wrap_angle(q4), q5, wrap_angle(q6)];
                    out.status[idx] = if !reachable {
                        Err(IkError::Unreachable)
                    } else if shoulder_margin < margins.shoulder {
                        Err(IkError::ShoulderSingular)
                    } else if abs(s5) < margins.wrist {
                        Err(IkError::WristSingular)
                    } else if abs(s3) < margins.elbow {
                        Err(IkError::ElbowSingular)
                    } else {
                        Ok(())
                    };
                }
            }
        }
        out
    }

    /// The solution nearest `current` (joint by joint, each angle moved by whole turns into UR's
    /// ±2π range to be closest). If that nearest branch is singular or unreachable, the error —
    /// never a jump to a distant branch.
    pub fn inverse_nearest(
        &self,
        target: &Transform,
        current: &Joints,
        margins: &SingularityMargins,
    ) -> Result<Joints, IkError> {
        let all = self.inverse_all(target, margins);
        let mut best: Option<(f64, usize, Joints)> = None;
        for (i, q) in all.q.iter().enumerate() {
            if all.status[i] == Err(IkError::Unreachable)
                || all.status[i] == Err(IkError::NotFinite)
            {
                continue;
            }
            let mut near = *q;
            let mut d = 0.0;
            for j in 0..6 {
                near[j] = nearest_turn(q[j], current[j]);
                let e = near[j] - current[j];
                d += e * e;
            }
            if best.is_none_or(|(bd, _, _)| d < bd) {
                best = Some((d, i, near));
            }
        }
        match best {
            None => Err(all.status[0].err().unwrap_or(IkError::Unreachable)),
            Some((_, i, q)) => all.status[i].map(|()| q),
        }
    }
}

/// `angle + 2πk` within [−2π, 2π] closest to `reference`.
fn nearest_turn(angle: f64, reference: f64) -> f64 {
    let mut best = angle;
    for k in [-2.0, -1.0, 1.0, 2.0] {
        let c = angle + k * TAU;
        if abs(c) <= TAU && abs(c - reference) < abs(best - reference) {
            best = c;
        }
    }
    best
}

#[cfg(test)]
mod tests;
