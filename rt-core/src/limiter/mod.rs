//! A hand-rolled, Ruckig-style jerk limiter for `N` joints, streamed: each cycle it takes a target
//! that may have moved, re-plans the time-optimal profile of every joint from its exact current
//! state, and advances one cycle along it.
//!
//! * **Third order**: velocity, acceleration and jerk limits per joint; the state carries position,
//!   velocity and acceleration, so any state the loop is in is a valid start.
//! * **Braking look-ahead**: every cycle follows a complete profile that ends at the target within
//!   the limits, so no limit is ever run into — the brake is planned before it is needed.
//! * **Moving targets**: the target's velocity is fed forward. The profile is planned in the frame
//!   moving with the target, where the target is at rest; the velocity limits become
//!   `[−vmax − vt, vmax − vt]`. A target moving at constant velocity is intercepted, not chased
//!   stop-and-go (which is what streaming zero-velocity targets into a planner gives).
//! * **Fixed size**: the state is `[Kin; N]`; `update()` allocates nothing.
//!
//! The wrong way and the right way to stream a moving target:
//!
//! ```text
//! limiter.update(&[JointTarget { p: q_target, v: 0.0 }; 6]);    // stop-and-go behind it
//! limiter.update(&[JointTarget { p: q_target, v: qd_target }; 6]); // intercepts and follows
//! ```

mod profile;

pub use profile::{Kin, Limits, Profile, plan, stretch};

use crate::math::abs;

/// A joint's target for this cycle: where it is, and how fast it moves.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointTarget {
    /// Position (rad).
    pub p: f64,
    /// Velocity (rad/s) the target moves with (0 for a fixed target).
    pub v: f64,
}

/// Why a limiter was not built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LimiterError {
    /// A limit of joint `joint` is not a positive finite number.
    BadLimit {
        /// The joint.
        joint: usize,
    },
    /// The cycle time is not a positive finite number.
    BadCycle,
}

impl core::fmt::Display for LimiterError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            LimiterError::BadLimit { joint } => {
                write!(f, "joint {joint}: limits must be positive and finite")
            }
            LimiterError::BadCycle => f.write_str("the cycle time must be positive and finite"),
        }
    }
}

/// Within these of its target a joint is settled and snaps onto it.
const SETTLE_P: f64 = 1e-12;
const SETTLE_V: f64 = 1e-12;
const SETTLE_A: f64 = 1e-10;

/// The limiter of `N` joints.
#[derive(Clone, Copy, Debug)]
pub struct JerkLimiter<const N: usize> {
    limits: [Limits; N],
    state: [Kin; N],
    dt: f64,
    sync: bool,
}

impl<const N: usize> JerkLimiter<N> {
    /// A limiter at `state`, stepping `dt` seconds a cycle.
    pub fn new(limits: [Limits; N], state: [Kin; N], dt: f64) -> Result<Self, LimiterError> {
        for (joint, l) in limits.iter().enumerate() {
            let ok = |x: f64| x.is_finite() && x > 0.0;
            if !(ok(l.vmax) && ok(l.amax) && ok(l.jmax)) {
                return Err(LimiterError::BadLimit { joint });
            }
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(LimiterError::BadCycle);
        }
        Ok(JerkLimiter {
            limits,
            state,
            dt,
            sync: false,
        })
    }

    /// Time synchronisation: every joint is stretched to finish with the slowest, so the joints
    /// move together (a straight line in joint space for rest-to-rest moves). A joint for which no
    /// stretched profile exists keeps its time-optimal one. Off by default.
    pub fn with_sync(mut self, sync: bool) -> Self {
        self.sync = sync;
        self
    }

    /// The current state.
    pub fn state(&self) -> &[Kin; N] {
        &self.state
    }

    /// Puts the limiter at `state` (after a reconnect, from the robot's measured joints).
    pub fn reset(&mut self, state: [Kin; N]) {
        self.state = state;
    }

    /// The profile each joint follows toward `target` from the current state, in the target's
    /// moving frame: time-optimal, or stretched to the slowest joint with synchronisation on.
    pub fn plan(&self, target: &[JointTarget; N]) -> [Profile; N] {
        let mut profiles: [Profile; N] = core::array::from_fn(|i| {
            let (k, t, l) = (self.state[i], target[i], self.limits[i]);
            let rel = Kin {
                p: k.p - t.p,
                v: k.v - t.v,
                a: k.a,
            };
            if abs(rel.p) <= SETTLE_P && abs(rel.v) <= SETTLE_V && abs(rel.a) <= SETTLE_A {
                Profile::default() // on the target: stay on it
            } else {
                plan(rel, -l.vmax - t.v, l.vmax - t.v, l.amax, l.jmax)
            }
        });
        if self.sync {
            let slowest = profiles
                .iter()
                .map(|p| p.duration)
                .filter(|d| d.is_finite())
                .fold(0.0, f64::max);
            for (i, prof) in profiles.iter_mut().enumerate() {
                if prof.duration > 0.0 && prof.duration < slowest - 1e-9 {
                    let (t, l) = (target[i], self.limits[i]);
                    let range = (-l.vmax - t.v, l.vmax - t.v);
                    if let Some(p) = stretch(prof.start, slowest, range.0, range.1, l.amax, l.jmax)
                    {
                        *prof = p;
                    }
                }
            }
        }
        profiles
    }

    /// One cycle toward `target`: returns the state `dt` later.
    pub fn update(&mut self, target: &[JointTarget; N]) -> &[Kin; N] {
        let dt = self.dt;
        let profiles = self.plan(target);
        for ((k, t), prof) in self.state.iter_mut().zip(target).zip(&profiles) {
            let next = prof.at(dt);
            // Back to absolute: the target has moved on by t.v · dt.
            *k = Kin {
                p: next.p + t.p + t.v * dt,
                v: next.v + t.v,
                a: next.a,
            };
        }
        &self.state
    }
}

#[cfg(test)]
mod tests;
