//! Small identifiers shared by every process.

/// Which arm of the dual-arm cell. On the wire it is a `u8` ([`ArmId::code`]).
///
/// The right arm is 0 because the table frame's x axis points to its side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum ArmId {
    /// The arm on the +x side of the table.
    Right = 0,
    /// The arm on the −x side of the table.
    Left = 1,
}

/// Wire code meaning "no arm" (for example: a tool lying on the table has no holder).
pub const NO_ARM: u8 = u8::MAX;
/// Wire code meaning "no tool" (for example: an arm whose gripper is empty).
pub const NO_TOOL: u8 = u8::MAX;

impl ArmId {
    /// Both arms, in wire order.
    pub const ALL: [ArmId; 2] = [ArmId::Right, ArmId::Left];

    /// The `u8` that stands for this arm on the wire.
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// Decodes a wire code; `None` for anything that is not an arm (including [`NO_ARM`]).
    pub const fn from_code(code: u8) -> Option<ArmId> {
        match code {
            0 => Some(ArmId::Right),
            1 => Some(ArmId::Left),
            _ => None,
        }
    }

    /// The name used in service names, cell files and the CLI.
    pub const fn name(self) -> &'static str {
        match self {
            ArmId::Right => "right",
            ArmId::Left => "left",
        }
    }

    /// Parses `"right"` / `"left"`.
    pub fn from_name(name: &str) -> Option<ArmId> {
        match name {
            "right" => Some(ArmId::Right),
            "left" => Some(ArmId::Left),
            _ => None,
        }
    }

    /// The other arm (the receiver of a `pass`).
    pub const fn other(self) -> ArmId {
        match self {
            ArmId::Right => ArmId::Left,
            ArmId::Left => ArmId::Right,
        }
    }
}

impl core::fmt::Display for ArmId {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip_and_reject_others() {
        for arm in ArmId::ALL {
            assert_eq!(ArmId::from_code(arm.code()), Some(arm));
            assert_eq!(ArmId::from_name(arm.name()), Some(arm));
            assert_eq!(arm.other().other(), arm);
        }
        assert_eq!(ArmId::from_code(NO_ARM), None);
        assert_eq!(ArmId::from_code(2), None);
        assert_eq!(ArmId::from_name("middle"), None);
    }
}
