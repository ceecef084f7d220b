//! The tool model of the paper's affordance and manoeuvrability analysis (method sections 2–3).
//!
//! `vision-in` computes it once per tool from the tool's image; the hard loop only reads it to pick
//! the optimal affordance `a*` and contact point `p*` every cycle. All coordinates are in the tool
//! frame: origin at the grasp point, metres.

use core::ops::{Add, Sub};

use crate::capacity::{MAX_KEY_POINTS, MAX_SEGMENTS};
use crate::{FixedVec, Plain, Vec2};

/// One straight segment of the tool's centre line, with its two affordance vectors.
///
/// The affordance vectors sit at the segment's midpoint: the two unit normals scaled by half the
/// segment's length (method section 2). `normal_left` is the normal 90° anticlockwise of `a → b`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Segment {
    /// Start of the segment.
    pub a: Vec2,
    /// End of the segment.
    pub b: Vec2,
    /// Affordance vector on the left of `a → b` (length: half the segment).
    pub affordance_left: Vec2,
    /// Affordance vector on the right of `a → b` (length: half the segment).
    pub affordance_right: Vec2,
}

// SAFETY: `#[repr(C)]` of plain `Vec2`s.
unsafe impl Plain for Segment {}

/// A manoeuvrability key point of `P◇`: a candidate contact point for the block's centre.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct KeyPoint {
    /// Block-centre position when touching the tool here (on the contour expanded by the block's
    /// radius), tool frame.
    pub point: Vec2,
    /// Manoeuvrability `M[p]` in `[0, 1]`.
    pub manoeuvrability: f64,
    /// Index of the segment whose affordance area holds it.
    pub segment: u8,
    /// 0: left side of the segment, 1: right side.
    pub side: u8,
    /// Explicit padding: keeps the layout free of implicit padding bytes.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub pad: [u8; 6],
}

// SAFETY: `#[repr(C)]` of plain fields with explicit padding; every bit pattern is valid.
unsafe impl Plain for KeyPoint {}

/// The analysed tool: segments with affordances, key points with manoeuvrability, grasp and tip.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ToolModel {
    /// Segments of the centre line (stick 1, L-hook 2, Y-hook 3).
    pub segments: FixedVec<Segment, MAX_SEGMENTS>,
    /// The non-redundant key points `P◇`.
    pub key_points: FixedVec<KeyPoint, MAX_KEY_POINTS>,
    /// Grasp point (the tool frame's origin when built from a cell file; measured from images).
    pub grasp: Vec2,
    /// Width of the bar (m).
    pub width: f64,
    /// Length of the tool along its centre line (m): the scale of the `p*` distance term.
    pub length: f64,
    /// Block radius the contour was expanded by (m).
    pub block_radius: f64,
    /// Index of the tip segment `s_tip` (the one that enters a pocket).
    pub tip_segment: u8,
    /// Explicit padding.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub pad: [u8; 7],
}

// SAFETY: `#[repr(C)]` of plain fields with explicit padding.
unsafe impl Plain for ToolModel {}

/// Why a tool model cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ToolModelError {
    /// A polyline with fewer than two points, or a zero-length segment.
    BadPolyline,
    /// More segments or key points than the fixed capacities.
    TooLarge,
    /// Width or block radius not positive.
    BadSize,
}

impl core::fmt::Display for ToolModelError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            ToolModelError::BadPolyline => "tool polyline needs ≥ 2 distinct points per part",
            ToolModelError::TooLarge => "tool exceeds the fixed segment or key-point capacity",
            ToolModelError::BadSize => "tool width and block radius must be positive",
        })
    }
}

/// Distance from `p` to the segment `a–b`.
fn distance_to_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let d = b.sub(a);
    let t = (p.sub(a).dot(d) / d.dot(d)).clamp(0.0, 1.0);
    p.distance(a.add(d.scale(t)))
}

impl ToolModel {
    /// A tool model from the tool's geometry (the cell file's polyline and branches, tool frame).
    ///
    /// This is the geometric reading of the paper's analysis, for a tool whose shape is known:
    /// segments with their affordance vectors; key points where a block of `block_radius`
    /// touches the bar — each segment's two faces at their midpoints (one affordance area: `M`
    /// 0.5 when any two areas overlap elsewhere, else 1) and the concave side of every joint
    /// between two segments (two areas overlap: `M` 1), dropping points the bar itself occupies.
    /// `vision-in` computes the same model from a tool's image (issue #8).
    pub fn from_polyline(
        polyline: &[Vec2],
        branches: &[&[Vec2]],
        width: f64,
        block_radius: f64,
    ) -> Result<ToolModel, ToolModelError> {
        if !(width > 0.0 && block_radius > 0.0) {
            return Err(ToolModelError::BadSize);
        }
        let mut m = ToolModel {
            width,
            block_radius,
            ..Default::default()
        };
        let mut length = 0.0;
        let mut add_part = |part: &[Vec2], m: &mut ToolModel| -> Result<(), ToolModelError> {
            if part.len() < 2 {
                return Err(ToolModelError::BadPolyline);
            }
            for w in part.windows(2) {
                if w[0].distance(w[1]) < 1e-9 {
                    return Err(ToolModelError::BadPolyline);
                }
                length += w[0].distance(w[1]);
                m.segments
                    .push(crate::affordance::segment(w[0], w[1]))
                    .map_err(|_| ToolModelError::TooLarge)?;
            }
            Ok(())
        };
        add_part(polyline, &mut m)?;
        m.tip_segment = (m.segments.len() - 1) as u8;
        for b in branches {
            add_part(b, &mut m)?;
        }
        m.length = length;
        let reach = 0.5 * width + block_radius;
        let segs: FixedVec<Segment, MAX_SEGMENTS> = m.segments;
        let clear = |p: Vec2| {
            segs.iter()
                .all(|s| distance_to_segment(p, s.a, s.b) >= reach - 1e-9)
        };
        let mut candidates: FixedVec<KeyPoint, { 2 * MAX_SEGMENTS + MAX_SEGMENTS * MAX_SEGMENTS }> =
            FixedVec::new();
        // Joints: two segments sharing an end; the key point on the concave side of the bend.
        let mut corners = 0;
        for (i, si) in segs.iter().enumerate() {
            for sj in segs.iter().skip(i + 1) {
                let shared = [
                    (si.b, si.a, sj.b),
                    (si.b, si.a, sj.a),
                    (si.a, si.b, sj.b),
                    (si.a, si.b, sj.a),
                ]
                .into_iter()
                .find(|(v, _, _)| v.distance(sj.a) < 1e-9 || v.distance(sj.b) < 1e-9);
                let Some((v, oi, _)) = shared else { continue };
                let oj = if v.distance(sj.a) < 1e-9 { sj.b } else { sj.a };
                let (ui, uj) = match (oi.sub(v).normalized(), oj.sub(v).normalized()) {
                    (Some(a), Some(b)) => (a, b),
                    _ => continue,
                };
                let inner = crate::math::acos(ui.dot(uj).clamp(-1.0, 1.0));
                if inner > core::f64::consts::PI - 1e-3 {
                    continue; // collinear: no bend
                }
                let Some(bis) = ui.add(uj).normalized() else {
                    continue;
                };
                let p = v.add(bis.scale(reach / crate::math::sin(inner / 2.0)));
                if clear(p) {
                    corners += 1;
                    let _ = candidates.push(KeyPoint {
                        point: p,
                        manoeuvrability: 1.0,
                        segment: i as u8,
                        side: if ui.cross(bis) < 0.0 { 0 } else { 1 },
                        ..Default::default()
                    });
                }
            }
        }
        let face_m = if corners > 0 { 0.5 } else { 1.0 };
        for (i, s) in segs.iter().enumerate() {
            let mid = s.a.add(s.b).scale(0.5);
            for (side, v) in [(0u8, s.affordance_left), (1u8, s.affordance_right)] {
                let Some(n) = v.normalized() else { continue };
                let p = mid.add(n.scale(reach));
                if clear(p) {
                    let _ = candidates.push(KeyPoint {
                        point: p,
                        manoeuvrability: face_m,
                        segment: i as u8,
                        side,
                        ..Default::default()
                    });
                }
            }
        }
        for kp in candidates.iter() {
            m.key_points
                .push(*kp)
                .map_err(|_| ToolModelError::TooLarge)?;
        }
        Ok(m)
    }
}

#[cfg(test)]
pub(crate) mod tests_support {
    /// Distance from a point to a segment (for tests of the model's clearance).
    pub fn dist(p: crate::Vec2, a: crate::Vec2, b: crate::Vec2) -> f64 {
        super::distance_to_segment(p, a, b)
    }
}
