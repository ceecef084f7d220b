//! The stepping schedule of method section 5: pulsed motion that walks a block out of a pocket.
//! (The stepping controller, issue #3, drives it.)
//!
//! Action step τ alternates: **reposition** for even τ (`u(τ) = 1`: bring the tool back against
//! the block, `p_ee += k (p_obj − p*)`), **rotation-drag** for odd τ (`u(τ) = 0`: rotate by
//! `∠rot` and pull by `w` along the tool's arm). The drag's direction φ follows
//! `φ_{τ+1} = −∠obj − ∠rot` (anticlockwise) or `−φ_τ + π − ∠obj − ∠rot` (clockwise).

use core::f64::consts::PI;

/// Which way the tool turns while dragging.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Turn {
    /// Anticlockwise.
    Anticlockwise,
    /// Clockwise.
    Clockwise,
}

/// `u(τ)`: 1 for a reposition step (even τ), 0 for a rotation-drag step (odd τ).
pub const fn u(tau: u32) -> u8 {
    tau.is_multiple_of(2) as u8
}

/// The drag direction of the next step, `φ_{τ+1}`, from the current `φ_τ`, the block's angle
/// `∠obj` and the rotation step `∠rot` (all rad).
pub fn next_phi(turn: Turn, phi: f64, obj_angle: f64, rot: f64) -> f64 {
    match turn {
        Turn::Anticlockwise => -obj_angle - rot,
        Turn::Clockwise => -phi + PI - obj_angle - rot,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn u_alternates_starting_with_reposition() {
        let seq: [u8; 6] = core::array::from_fn(|t| u(t as u32));
        assert_eq!(seq, [1, 0, 1, 0, 1, 0]);
    }

    #[test]
    fn both_branches_of_f_phi() {
        let (obj, rot) = (0.3, 0.1);
        assert!((next_phi(Turn::Anticlockwise, 1.234, obj, rot) - (-0.4)).abs() < 1e-15);
        assert!((next_phi(Turn::Clockwise, 1.0, obj, rot) - (-1.0 + PI - 0.4)).abs() < 1e-15);
        // Anticlockwise ignores φ_τ; clockwise reflects it.
        assert_eq!(
            next_phi(Turn::Anticlockwise, 0.0, obj, rot),
            next_phi(Turn::Anticlockwise, 2.0, obj, rot)
        );
        assert_ne!(
            next_phi(Turn::Clockwise, 0.0, obj, rot),
            next_phi(Turn::Clockwise, 2.0, obj, rot)
        );
    }
}
