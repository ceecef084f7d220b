//! RTDE value types and the field table (name → type, direction).

/// An RTDE value type and its size on the wire.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueType {
    /// 1 byte, 0 or 1.
    Bool,
    /// 1 byte.
    Uint8,
    /// 4 bytes.
    Uint32,
    /// 8 bytes.
    Uint64,
    /// 4 bytes.
    Int32,
    /// 8 bytes.
    Double,
    /// 3 doubles.
    Vector3d,
    /// 6 doubles.
    Vector6d,
    /// 6 int32.
    Vector6Int32,
    /// 6 uint32.
    Vector6Uint32,
}

impl ValueType {
    /// Bytes on the wire.
    pub const fn size(self) -> usize {
        match self {
            ValueType::Bool | ValueType::Uint8 => 1,
            ValueType::Uint32 | ValueType::Int32 => 4,
            ValueType::Uint64 | ValueType::Double => 8,
            ValueType::Vector3d | ValueType::Vector6Int32 | ValueType::Vector6Uint32 => 24,
            ValueType::Vector6d => 48,
        }
    }

    /// The name in setup replies.
    pub const fn name(self) -> &'static str {
        match self {
            ValueType::Bool => "BOOL",
            ValueType::Uint8 => "UINT8",
            ValueType::Uint32 => "UINT32",
            ValueType::Uint64 => "UINT64",
            ValueType::Int32 => "INT32",
            ValueType::Double => "DOUBLE",
            ValueType::Vector3d => "VECTOR3D",
            ValueType::Vector6d => "VECTOR6D",
            ValueType::Vector6Int32 => "VECTOR6INT32",
            ValueType::Vector6Uint32 => "VECTOR6UINT32",
        }
    }

    /// Parses a type name of a setup reply.
    pub fn parse(name: &str) -> Option<ValueType> {
        Some(match name {
            "BOOL" => ValueType::Bool,
            "UINT8" => ValueType::Uint8,
            "UINT32" => ValueType::Uint32,
            "UINT64" => ValueType::Uint64,
            "INT32" => ValueType::Int32,
            "DOUBLE" => ValueType::Double,
            "VECTOR3D" => ValueType::Vector3d,
            "VECTOR6D" => ValueType::Vector6d,
            "VECTOR6INT32" => ValueType::Vector6Int32,
            "VECTOR6UINT32" => ValueType::Vector6Uint32,
            _ => return None,
        })
    }
}

/// Which recipe a field may appear in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldDirection {
    /// Controller → client.
    Output,
    /// Client → controller.
    Input,
    /// Registers: inputs that can also be read back as outputs.
    Both,
}

use FieldDirection::*;
use ValueType::*;

/// Fixed-name fields of UR's RTDE guide (registers are matched by pattern in [`lookup`]).
const FIELDS: &[(&str, ValueType, FieldDirection)] = &[
    ("timestamp", Double, Output),
    ("target_q", Vector6d, Output),
    ("target_qd", Vector6d, Output),
    ("target_qdd", Vector6d, Output),
    ("target_current", Vector6d, Output),
    ("target_moment", Vector6d, Output),
    ("actual_q", Vector6d, Output),
    ("actual_qd", Vector6d, Output),
    ("actual_qdd", Vector6d, Output),
    ("actual_current_as_torque", Vector6d, Output),
    ("actual_current", Vector6d, Output),
    ("joint_control_output", Vector6d, Output),
    ("actual_TCP_pose", Vector6d, Output),
    ("actual_TCP_speed", Vector6d, Output),
    ("actual_TCP_force", Vector6d, Output),
    ("target_TCP_pose", Vector6d, Output),
    ("target_TCP_speed", Vector6d, Output),
    ("actual_digital_input_bits", Uint64, Output),
    ("joint_temperatures", Vector6d, Output),
    ("actual_execution_time", Double, Output),
    ("robot_mode", Int32, Output),
    ("joint_mode", Vector6Int32, Output),
    ("safety_mode", Int32, Output),
    ("safety_status", Int32, Output),
    ("actual_tool_accelerometer", Vector3d, Output),
    ("speed_scaling", Double, Output),
    ("target_speed_fraction", Double, Output),
    ("actual_momentum", Double, Output),
    ("actual_main_voltage", Double, Output),
    ("actual_robot_voltage", Double, Output),
    ("actual_robot_current", Double, Output),
    ("actual_joint_voltage", Vector6d, Output),
    ("actual_digital_output_bits", Uint64, Output),
    ("runtime_state", Uint32, Output),
    ("elbow_position", Vector3d, Output),
    ("elbow_velocity", Vector3d, Output),
    ("robot_status_bits", Uint32, Output),
    ("safety_status_bits", Uint32, Output),
    ("analog_io_types", Uint32, Output),
    ("standard_analog_input0", Double, Output),
    ("standard_analog_input1", Double, Output),
    ("standard_analog_output0", Double, Output),
    ("standard_analog_output1", Double, Output),
    ("io_current", Double, Output),
    ("tool_mode", Uint32, Output),
    ("tool_analog_input_types", Uint32, Output),
    ("tool_analog_input0", Double, Output),
    ("tool_analog_input1", Double, Output),
    ("tool_output_voltage", Int32, Output),
    ("tool_output_current", Double, Output),
    ("tool_temperature", Double, Output),
    ("tcp_force_scalar", Double, Output),
    ("output_bit_registers0_to_31", Uint32, Output),
    ("output_bit_registers32_to_63", Uint32, Output),
    ("tool_output_mode", Uint8, Output),
    ("tool_digital_output0_mode", Uint8, Output),
    ("tool_digital_output1_mode", Uint8, Output),
    ("payload", Double, Output),
    ("payload_cog", Vector3d, Output),
    ("payload_inertia", Vector6d, Output),
    ("script_control_line", Uint32, Output),
    ("ft_raw_wrench", Vector6d, Output),
    ("joint_position_deviation_ratio", Double, Output),
    ("collision_detection_ratio", Double, Output),
    ("time_scale_source", Int32, Output),
    ("speed_slider_mask", Uint32, Input),
    ("speed_slider_fraction", Double, Input),
    ("standard_digital_output_mask", Uint8, Input),
    ("standard_digital_output", Uint8, Input),
    ("configurable_digital_output_mask", Uint8, Input),
    ("configurable_digital_output", Uint8, Input),
    ("tool_digital_output_mask", Uint8, Input),
    ("tool_digital_output", Uint8, Input),
    ("standard_analog_output_mask", Uint8, Input),
    ("standard_analog_output_type", Uint8, Input),
    ("standard_analog_output_0", Double, Input),
    ("standard_analog_output_1", Double, Input),
    ("input_bit_registers0_to_31", Uint32, Both),
    ("input_bit_registers32_to_63", Uint32, Both),
    ("external_force_torque", Vector6d, Input),
];

/// The type and direction of field `name`, or `None` (the controller answers `NOT_FOUND`).
pub fn lookup(name: &str) -> Option<(ValueType, FieldDirection)> {
    if let Some(&(_, t, d)) = FIELDS.iter().find(|(n, _, _)| *n == name) {
        return Some((t, d));
    }
    // `<prefix><n>` with n ≤ max written without leading zeros.
    let reg = |prefix: &str, max: u32| -> Option<u32> {
        let digits = name.strip_prefix(prefix)?;
        let canonical = digits == "0" || !digits.starts_with('0');
        let n: u32 = digits.parse().ok()?;
        (canonical && n <= max).then_some(n)
    };
    if reg("output_int_register_", 47).is_some() {
        return Some((Int32, Output));
    }
    if reg("output_double_register_", 47).is_some() {
        return Some((Double, Output));
    }
    if reg("input_int_register_", 47).is_some() {
        return Some((Int32, Both));
    }
    if reg("input_double_register_", 47).is_some() {
        return Some((Double, Both));
    }
    if let Some(n) = reg("output_bit_register_", 127)
        && n >= 64
    {
        return Some((Bool, Output));
    }
    if let Some(n) = reg("input_bit_register_", 127)
        && n >= 64
    {
        return Some((Bool, Both));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_and_registers_resolve() {
        assert_eq!(lookup("actual_q"), Some((Vector6d, Output)));
        assert_eq!(lookup("input_int_register_24"), Some((Int32, Both)));
        assert_eq!(lookup("input_int_register_0"), Some((Int32, Both)));
        assert_eq!(lookup("output_double_register_47"), Some((Double, Output)));
        assert_eq!(lookup("input_bit_register_64"), Some((Bool, Both)));
        for bad in [
            "input_int_register_48",
            "input_int_register_07",
            "output_bit_register_3",
            "actual_qq",
            "",
        ] {
            assert_eq!(lookup(bad), None, "{bad}");
        }
        for t in [
            Bool,
            Uint8,
            Uint32,
            Uint64,
            Int32,
            Double,
            Vector3d,
            Vector6d,
            Vector6Int32,
            Vector6Uint32,
        ] {
            assert_eq!(ValueType::parse(t.name()), Some(t));
        }
    }
}
