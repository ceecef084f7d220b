//! The tool model of the paper's affordance and manoeuvrability analysis (method sections 2–3).
//!
//! `vision-in` computes it once per tool from the tool's image; the hard loop only reads it to pick
//! the optimal affordance `a*` and contact point `p*` every cycle. All coordinates are in the tool
//! frame: origin at the grasp point, metres.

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
