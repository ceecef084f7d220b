//! # rt-core — the pure heart of corvid
//!
//! Everything that runs inside the 500 Hz hard loop of an arm lives here: plane geometry, the tool
//! model of the paper's affordance/manoeuvrability analysis, and (as later issues land) the
//! controllers, the UR kinematics and the jerk limiter.
//!
//! Why it is built this way:
//!
//! * **Pure.** No I/O, no clock, no global state, no randomness without a seed in the state. Time is
//!   an input. That is what makes a run replayable bit for bit.
//! * **Fixed-size.** Capacities are constants in [`capacity`]; containers are [`FixedVec`] (inline
//!   arrays with a length). Exceeding a capacity is a typed error at construction that hands the value
//!   back, never a panic or an allocation in a `step()`.
//! * **Plain data.** The types the bus carries are `#[repr(C)]`, `Copy`, pointer-free and marked
//!   [`Plain`]; `shm-bus` wraps them into zero-copy messages. rt-core itself knows nothing of
//!   iceoryx2, so it builds as `#![no_std]` (`--no-default-features`).
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

pub mod affordance;
pub mod capacity;
pub mod controllers;
pub mod fixed;
pub mod geometry;
pub mod ids;
pub mod kinematics;
pub mod limiter;
pub mod math;
pub mod motion;
pub mod plain;
pub mod rng;
pub mod safety;
pub mod selection;
pub mod stepping;
pub mod tool_model;

pub use fixed::{CapacityError, FixedVec};
pub use geometry::{Pose2, Vec2};
pub use ids::{ArmId, NO_ARM, NO_TOOL};
pub use motion::{GoalKind, MotionFunction};
pub use plain::Plain;
pub use tool_model::{KeyPoint, Segment, ToolModel, ToolModelError};
