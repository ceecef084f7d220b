//! The six motion functions of a plan (method section 1) and their goal kinds, with wire codes.
//!
//! On the bus they travel as `u8` codes; decoding is explicit and rejects unknown codes, because
//! another process can write any byte into shared memory.

/// A motion function of the planner's vocabulary.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum MotionFunction {
    /// `grasp(arm, tool)`: pick the tool up from where it lies.
    Grasp = 1,
    /// `approach(arm, tool, m)`: bring the held tool to the block, ready for contact.
    Approach = 2,
    /// `interact(arm, tool, m, goal)`: drive the block to the goal with the tool.
    Interact = 3,
    /// `stepping(arm, tool, m)`: pull the block out of a walled pocket by pulsed motion.
    Stepping = 4,
    /// `pass(arm1, tool, m, arm2)`: push the block into the zone both arms reach.
    Pass = 5,
    /// `release(arm, tool)`: put the tool back.
    Release = 6,
}

impl MotionFunction {
    /// All six, in code order.
    pub const ALL: [MotionFunction; 6] = [
        MotionFunction::Grasp,
        MotionFunction::Approach,
        MotionFunction::Interact,
        MotionFunction::Stepping,
        MotionFunction::Pass,
        MotionFunction::Release,
    ];

    /// Wire code.
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// Decodes a wire code.
    pub const fn from_code(code: u8) -> Option<MotionFunction> {
        match code {
            1 => Some(MotionFunction::Grasp),
            2 => Some(MotionFunction::Approach),
            3 => Some(MotionFunction::Interact),
            4 => Some(MotionFunction::Stepping),
            5 => Some(MotionFunction::Pass),
            6 => Some(MotionFunction::Release),
            _ => None,
        }
    }

    /// The planner's name for it.
    pub const fn name(self) -> &'static str {
        match self {
            MotionFunction::Grasp => "grasp",
            MotionFunction::Approach => "approach",
            MotionFunction::Interact => "interact",
            MotionFunction::Stepping => "stepping",
            MotionFunction::Pass => "pass",
            MotionFunction::Release => "release",
        }
    }
}

/// What the goal pose of a subtask means.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum GoalKind {
    /// No goal (grasp, approach, release).
    None = 0,
    /// The target marker's pose as observed in the scene.
    Target = 1,
    /// A fixed point on the table (the goal pose field).
    Point = 2,
    /// Out of the pocket the block is in (stepping).
    PocketExit = 3,
    /// The hand-over point both arms reach (pass).
    Handover = 4,
}

impl GoalKind {
    /// Wire code.
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// Decodes a wire code.
    pub const fn from_code(code: u8) -> Option<GoalKind> {
        match code {
            0 => Some(GoalKind::None),
            1 => Some(GoalKind::Target),
            2 => Some(GoalKind::Point),
            3 => Some(GoalKind::PocketExit),
            4 => Some(GoalKind::Handover),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip_and_unknown_codes_are_rejected() {
        for f in MotionFunction::ALL {
            assert_eq!(MotionFunction::from_code(f.code()), Some(f));
        }
        assert_eq!(MotionFunction::from_code(0), None);
        assert_eq!(MotionFunction::from_code(7), None);
        for code in 0..=4 {
            assert_eq!(GoalKind::from_code(code).unwrap().code(), code);
        }
        assert_eq!(GoalKind::from_code(5), None);
    }
}
