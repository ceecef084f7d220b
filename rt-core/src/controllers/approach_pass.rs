//! `approach(arm, tool, m)` and `pass(arm1, tool, m, arm2)`, built on the interact controller.
//!
//! * approach: the interact controller's lift, travel and descent — done when the tool is lowered
//!   behind the block, turned to push it toward the goal the next step will use.
//! * pass: interact to a hand-over point both arms reach, for the other arm to continue.

use core::ops::Sub;

use super::interact::{Interact, InteractInput, InteractParams};
use super::{Command, Status};
use crate::{ToolModel, Vec2};

/// The approach controller.
#[derive(Clone, Copy, Debug)]
pub struct Approach {
    inner: Interact,
}

impl Approach {
    /// Approaches the block to push it toward the goal given at each step.
    pub fn new(model: ToolModel, base: Vec2, params: InteractParams) -> Approach {
        Approach {
            inner: Interact::new(model, base, params),
        }
    }

    /// One cycle; `Done` once the tool is in place behind the block.
    pub fn step(&mut self, input: &InteractInput) -> Command {
        let mut c = self.inner.step(input);
        if self.inner.is_pushing() && c.status == Status::Running {
            c.status = Status::Done;
        }
        c
    }
}

/// The point, within both arms' reach (less `margin`), nearest the block; `None` when the reach
/// zones do not overlap.
pub fn handover_point(block: Vec2, a: (Vec2, f64), b: (Vec2, f64), margin: f64) -> Option<Vec2> {
    let (ra, rb) = (a.1 - margin, b.1 - margin);
    let inside = |p: Vec2| p.distance(a.0) <= ra + 1e-12 && p.distance(b.0) <= rb + 1e-12;
    if inside(block) {
        return Some(block);
    }
    let project = |c: Vec2, r: f64| {
        let d = block.sub(c);
        d.normalized().map(|u| c + u.scale(r.min(d.norm())))
    };
    let mut best: Option<Vec2> = None;
    let mut consider = |p: Vec2| {
        if inside(p) && best.is_none_or(|q| p.distance(block) < q.distance(block)) {
            best = Some(p);
        }
    };
    if let Some(p) = project(a.0, ra) {
        consider(p);
    }
    if let Some(p) = project(b.0, rb) {
        consider(p);
    }
    // The lens's corners: where the two reach circles cross.
    let d = b.0.sub(a.0);
    let l = d.norm();
    if l > 1e-12 && l <= ra + rb && l >= (ra - rb).abs() {
        let x = (ra * ra - rb * rb + l * l) / (2.0 * l);
        let h = crate::math::sqrt((ra * ra - x * x).max(0.0));
        let u = d.scale(1.0 / l);
        let m = a.0 + u.scale(x);
        consider(m + u.perp().scale(h));
        consider(m - u.perp().scale(h));
    }
    best
}

/// The pass controller: interact to the hand-over point.
#[derive(Clone, Copy, Debug)]
pub struct Pass {
    inner: Interact,
    handover: Vec2,
}

impl Pass {
    /// Pushes the block to `handover` (see [`handover_point`]).
    pub fn new(model: ToolModel, base: Vec2, handover: Vec2, params: InteractParams) -> Pass {
        Pass {
            inner: Interact::new(model, base, params),
            handover,
        }
    }

    /// The hand-over point.
    pub fn handover(&self) -> Vec2 {
        self.handover
    }

    /// One cycle (the input's goal is ignored: the hand-over point is the goal).
    pub fn step(&mut self, input: &InteractInput) -> Command {
        self.inner.step(&InteractInput {
            goal: self.handover,
            ..*input
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_handover_point_is_in_both_reaches_and_nearest_the_block() {
        let (right, left) = ((Vec2::new(0.4, -0.42), 0.5), (Vec2::new(-0.4, -0.42), 0.5));
        // A block in the right arm's zone only: the point moves toward the left arm, into both.
        let block = Vec2::new(0.35, -0.1);
        let p = handover_point(block, right, left, 0.05).unwrap();
        assert!(
            p.distance(right.0) <= 0.45 + 1e-9 && p.distance(left.0) <= 0.45 + 1e-9,
            "{p:?}"
        );
        assert!(p.x < block.x);
        // Already in both: the block's own place.
        let mid = Vec2::new(0.0, -0.3);
        assert_eq!(handover_point(mid, right, left, 0.05), Some(mid));
        // Arms too far apart: none.
        assert_eq!(
            handover_point(block, (Vec2::new(2.0, 0.0), 0.5), left, 0.05),
            None
        );
    }
}
