//! The affordance model (method sections 2 and 5): tools' active affordances and the passive
//! affordances of walls.
//!
//! * A tool segment has two affordance vectors at its midpoint: its unit normals scaled by half
//!   its length. To push the block along `v`, the tool uses the face whose affordance vector is
//!   closest in angle to `v` (`a*`, on segment `s*`), at the tool orientation considered.
//! * A wall segment's passive affordance is its normal at its midpoint, pointing into the
//!   constrained area, scaled by half its length; `v_exit` is their sum — the direction out of a
//!   pocket, its length the least travel that leaves it.

use core::ops::{Add, Sub};

use crate::capacity::MAX_WALL_POINTS;
use crate::math::{abs, atan2};
use crate::{CapacityError, FixedVec, Pose2, Segment, ToolModel, Vec2};

/// One side of a segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Left of `a → b`.
    Left,
    /// Right of `a → b`.
    Right,
}

impl Side {
    /// Wire code (0 left, 1 right), as in [`crate::KeyPoint::side`].
    pub fn code(self) -> u8 {
        match self {
            Side::Left => 0,
            Side::Right => 1,
        }
    }
}

/// A segment's midpoint and the affordance vector of one side, tool frame.
pub fn affordance(seg: &Segment, side: Side) -> (Vec2, Vec2) {
    let mid = seg.a.add(seg.b).scale(0.5);
    let v = match side {
        Side::Left => seg.affordance_left,
        Side::Right => seg.affordance_right,
    };
    (mid, v)
}

/// A segment with its affordance vectors computed from its ends.
pub fn segment(a: Vec2, b: Vec2) -> Segment {
    let d = b.sub(a);
    let half = d.scale(0.5);
    let left = half.perp(); // length |d|/2, 90° anticlockwise
    Segment {
        a,
        b,
        affordance_left: left,
        affordance_right: left.scale(-1.0),
    }
}

/// The optimal affordance for pushing along `v` (table frame) with the tool at `tool_pose`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Choice {
    /// Index of the segment `s*`.
    pub segment: usize,
    /// Its side.
    pub side: Side,
    /// The similarity angle θ (rad) between `a*` and `v`.
    pub angle: f64,
    /// The point `a*` points at (the midpoint plus the vector), tool frame.
    pub tip: Vec2,
}

/// `a*`/`s*`: the affordance vector with the smallest angle to `v`. `None` for a zero `v` or a
/// model without segments.
pub fn select(model: &ToolModel, tool_pose: &Pose2, v: Vec2) -> Option<Choice> {
    let v = v.normalized()?;
    let mut best: Option<Choice> = None;
    for (i, seg) in model.segments.iter().enumerate() {
        for side in [Side::Left, Side::Right] {
            let (mid, a) = affordance(seg, side);
            let Some(aw) = tool_pose.apply_dir(a).normalized() else {
                continue;
            };
            // atan2 of |cross| and dot: exact near 0 and π, where acos(dot) loses half the digits.
            let angle = atan2(abs(aw.cross(v)), aw.dot(v));
            if best.is_none_or(|b| angle < b.angle - 1e-12) {
                best = Some(Choice {
                    segment: i,
                    side,
                    angle,
                    tip: mid.add(a),
                });
            }
        }
    }
    best
}

/// Why walls have no exit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WallError {
    /// Fewer than two points, or too many.
    BadPolyline,
    /// The polyline is straight: it encloses nothing.
    Straight,
}

/// The passive affordance of each inner face of a pocket polyline (table frame): midpoint and
/// vector into the constrained area. The constrained side is the inside of the polyline closed by
/// its chord (the side its turns bend toward).
pub fn wall_affordances(
    polyline: &[Vec2],
) -> Result<FixedVec<(Vec2, Vec2), MAX_WALL_POINTS>, WallError> {
    if polyline.len() < 2 || polyline.len() > MAX_WALL_POINTS {
        return Err(WallError::BadPolyline);
    }
    // Signed area of the polyline closed by its chord: > 0 anticlockwise (inside on the left).
    let n = polyline.len();
    let mut area2 = 0.0;
    for i in 0..n {
        let (p, q) = (polyline[i], polyline[(i + 1) % n]);
        area2 += p.cross(q);
    }
    if area2.abs() < 1e-12 {
        return Err(WallError::Straight);
    }
    let inside_left = area2 > 0.0;
    let mut out = FixedVec::new();
    for w in polyline.windows(2) {
        let s = segment(w[0], w[1]);
        let v = if inside_left {
            s.affordance_left
        } else {
            s.affordance_right
        };
        out.push((w[0].add(w[1]).scale(0.5), v))
            .map_err(|_: CapacityError<_>| WallError::BadPolyline)?;
    }
    Ok(out)
}

/// `v_exit`: the sum of the passive affordances. The faces' inward normals point away from the
/// walls, so their sum points out through the opening; for the cell's 90° pocket its length is
/// the pocket's depth. (The paper writes `+ p_obj`: read as the exit direction applied at the
/// block.)
pub fn exit_vector(polyline: &[Vec2]) -> Result<Vec2, WallError> {
    let mut sum = Vec2::ZERO;
    for (_, v) in wall_affordances(polyline)?.iter() {
        sum = sum.add(*v);
    }
    Ok(sum)
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::{FRAC_PI_2, PI};

    fn model(segs: &[(Vec2, Vec2)]) -> ToolModel {
        let mut m = ToolModel::default();
        for &(a, b) in segs {
            m.segments.push(segment(a, b)).unwrap();
        }
        m
    }

    #[test]
    fn affordance_vectors_are_half_length_normals() {
        let s = segment(Vec2::new(0.0, 0.0), Vec2::new(0.28, 0.0));
        assert_eq!(s.affordance_left, Vec2::new(0.0, 0.14));
        assert_eq!(s.affordance_right, Vec2::new(0.0, -0.14));
    }

    #[test]
    fn a_star_of_a_stick_an_l_hook_and_a_y_hook() {
        let stick = model(&[(Vec2::new(0.0, 0.0), Vec2::new(0.28, 0.0))]);
        let hook = model(&[
            (Vec2::new(0.0, 0.0), Vec2::new(0.24, 0.0)),
            (Vec2::new(0.24, 0.0), Vec2::new(0.24, 0.09)),
        ]);
        let y = model(&[
            (Vec2::new(0.0, 0.0), Vec2::new(0.18, 0.0)),
            (Vec2::new(0.18, 0.0), Vec2::new(0.24, 0.05)),
            (Vec2::new(0.18, 0.0), Vec2::new(0.24, -0.05)),
        ]);
        let at = Pose2::IDENTITY;
        // A stick pushes sideways with either face, never along its length.
        let c = select(&stick, &at, Vec2::new(0.0, 1.0)).unwrap();
        assert_eq!((c.segment, c.side), (0, Side::Left));
        assert!(c.angle < 1e-12);
        let c = select(&stick, &at, Vec2::new(0.0, -1.0)).unwrap();
        assert_eq!(c.side, Side::Right);
        let c = select(&stick, &at, Vec2::new(1.0, 0.0)).unwrap();
        assert!(
            (c.angle - FRAC_PI_2).abs() < 1e-12,
            "no face points along the stick"
        );
        // Turned by 90°, the stick's left face points along −x.
        let turned = Pose2::new(0.0, 0.0, FRAC_PI_2);
        let c = select(&stick, &turned, Vec2::new(-1.0, 0.0)).unwrap();
        assert_eq!(c.side, Side::Left);
        // The L-hook drags toward its handle with the inside of its tip segment.
        let c = select(&hook, &at, Vec2::new(-1.0, 0.0)).unwrap();
        assert_eq!((c.segment, c.side), (1, Side::Left));
        assert!(c.angle < 1e-12);
        // … and pushes away with the outside of the tip.
        let c = select(&hook, &at, Vec2::new(1.0, 0.0)).unwrap();
        assert_eq!((c.segment, c.side), (1, Side::Right));
        // The Y-hook's branches serve the diagonals.
        let d = Vec2::new(-0.05, 0.06); // left normal of the upper branch
        let c = select(&y, &at, d).unwrap();
        assert_eq!((c.segment, c.side), (1, Side::Left));
        let c = select(&y, &at, Vec2::new(-0.05, -0.06)).unwrap();
        assert_eq!((c.segment, c.side), (2, Side::Right));
        assert!(select(&stick, &at, Vec2::ZERO).is_none());
        assert!(c.angle < PI);
    }

    #[test]
    fn v_exit_points_out_of_90_and_65_degree_pockets_and_a_u() {
        // The cell's 90° pocket, opening toward the robots (−y), 6 cm deep.
        let p90 = [
            Vec2::new(0.30, 0.20),
            Vec2::new(0.36, 0.26),
            Vec2::new(0.42, 0.20),
        ];
        let e = exit_vector(&p90).unwrap();
        assert!(e.x.abs() < 1e-12 && e.y < 0.0, "{e:?}");
        assert!(
            (e.norm() - 0.06).abs() < 1e-12,
            "its length is the depth: {}",
            e.norm()
        );
        // Reversed order: the same exit.
        let mut rev = p90;
        rev.reverse();
        assert!(exit_vector(&rev).unwrap().distance(e) < 1e-12);
        // A 65° pocket opening toward +x.
        let half = 65f64.to_radians() / 2.0;
        let l = 0.08;
        let apex = Vec2::new(0.0, 0.0);
        let p65 = [
            apex.add(Vec2::from_angle(half).scale(l)),
            apex,
            apex.add(Vec2::from_angle(-half).scale(l)),
        ];
        let e = exit_vector(&p65).unwrap();
        assert!(e.y.abs() < 1e-12 && e.x > 0.0, "{e:?}");
        // A U: out through the open side.
        let u = [
            Vec2::new(0.0, 0.1),
            Vec2::new(0.0, 0.0),
            Vec2::new(0.1, 0.0),
            Vec2::new(0.1, 0.1),
        ];
        let e = exit_vector(&u).unwrap();
        assert!(e.x.abs() < 1e-12 && e.y > 0.0, "{e:?}");
        assert_eq!(
            exit_vector(&[Vec2::ZERO, Vec2::new(1.0, 0.0)]),
            Err(WallError::Straight)
        );
        assert_eq!(exit_vector(&[Vec2::ZERO]), Err(WallError::BadPolyline));
    }
}
