//! The motion controllers of the plan's functions. Each is a state machine with
//! `step(&mut self, &Input) -> Output`: time and observations come in, a planar tool-pose target
//! (plus height and gripper command) and a status go out. No clock, no I/O, no allocation.

pub mod approach_pass;
pub mod interact;
pub mod primitives;

use crate::Pose2;

/// What a controller reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Working on it.
    Running,
    /// Finished within tolerance.
    Done,
    /// Gave up.
    Failed(Failure),
}

/// Why a controller gave up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Failure {
    /// Not done within the time limit.
    Timeout,
    /// The block is not observed (no valid pose) for longer than allowed.
    BlockLost,
    /// The tool model offers no face to push with.
    NoAffordance,
}

/// A controller's command for one cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Where the held tool's grasp point should be (table frame).
    pub tool: Pose2,
    /// TCP height above the table (m).
    pub height: f64,
    /// Gripper closed.
    pub grip: bool,
    /// Status.
    pub status: Status,
}
