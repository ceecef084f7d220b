//! The simulated robot's state: joints, modes, registers, digital outputs.

use std::time::Instant;

use arm_driver::rtde::{Value, ValueType};
use rt_core::kinematics::{DhParams, Joints, Transform};

use super::Persona;
use super::program::{Motion, Program, Watchdog};

/// Everything the controller reports or accepts.
#[derive(Clone, Debug)]
pub struct RobotState {
    /// The arm's kinematics.
    pub dh: DhParams,
    /// Seconds since controller start (RTDE `timestamp`).
    pub time: f64,
    /// Joint positions (rad).
    pub q: Joints,
    /// Joint velocities (rad/s).
    pub qd: Joints,
    /// Joint targets (rad).
    pub target_q: Joints,
    /// RTDE `robot_mode` (7 running).
    pub robot_mode: i32,
    /// RTDE `safety_mode` (1 normal, 3 protective stop).
    pub safety_mode: i32,
    /// RTDE `runtime_state` (1 stopped, 2 playing).
    pub runtime_state: u32,
    /// Input integer registers 0..47.
    pub input_int: [i32; 48],
    /// Input double registers 0..47.
    pub input_double: [f64; 48],
    /// Input bit registers 0..127.
    pub input_bits: u128,
    /// Output integer registers 0..47.
    pub output_int: [i32; 48],
    /// Output double registers 0..47.
    pub output_double: [f64; 48],
    /// Standard digital outputs.
    pub standard_digital_out: u8,
    /// Tool digital outputs (the gripper).
    pub tool_digital_out: u8,
    /// Speed slider fraction.
    pub speed_fraction: f64,
    /// While set, the controller's clock and stream stand still (fault injection: a stall).
    pub stalled_until: Option<Instant>,
    /// The program running (uploaded on the script port), if any.
    pub program: Option<Program>,
    /// What the program commands.
    pub motion: Motion,
    /// The program's RTDE watchdog.
    pub watchdog: Option<Watchdog>,
    /// Controller time at which each input integer register was last written over RTDE.
    pub input_int_written: [f64; 48],
    /// Why the last program stopped.
    pub last_stop_reason: Option<String>,
    /// Deceleration of a program's stop (rad/s²; 0: the arm's maximum).
    pub stop_decel: f64,
}

impl RobotState {
    /// A robot at home, powered, program stopped.
    pub fn new(persona: Persona) -> RobotState {
        use core::f64::consts::FRAC_PI_2 as H;
        let home = [0.0, -H, H, -H, -H, 0.0];
        RobotState {
            dh: persona.model().dh(),
            time: 0.0,
            q: home,
            qd: [0.0; 6],
            target_q: home,
            robot_mode: 7,
            safety_mode: 1,
            runtime_state: 1,
            input_int: [0; 48],
            input_double: [0.0; 48],
            input_bits: 0,
            output_int: [0; 48],
            output_double: [0.0; 48],
            standard_digital_out: 0,
            tool_digital_out: 0,
            speed_fraction: 1.0,
            stalled_until: None,
            program: None,
            motion: Motion::Idle,
            watchdog: None,
            input_int_written: [0.0; 48],
            last_stop_reason: None,
            stop_decel: 0.0,
        }
    }

    /// Starts a recognised program (the script port does this), arming its watchdog.
    pub fn start_program(&mut self, program: Program, watchdog: Option<Watchdog>) {
        match program {
            Program::UrRtde { offset, .. } => self.output_int[offset] = 1, // signal_ready()
            Program::Corvid { .. } => {
                self.output_int[arm_driver::program::reg_out::STATUS] =
                    arm_driver::program::status::READY;
            }
        }
        self.program = Some(program);
        self.motion = Motion::Idle;
        self.stop_decel = 0.0;
        self.watchdog = watchdog;
        if let Some(w) = watchdog {
            self.input_int_written[w.register] = self.time; // the watch starts now
        }
        self.runtime_state = 2;
        self.last_stop_reason = None;
    }

    /// One control period: the program, then the joints.
    pub fn tick(&mut self, dt: f64) {
        self.time += dt;
        self.run_program();
        self.integrate(dt);
    }

    /// The flange pose in the base frame (UR reports the TCP; the simulated TCP is the flange).
    pub fn tcp(&self) -> Transform {
        self.dh.forward(&self.q)
    }

    fn status_bits(&self) -> u32 {
        let power = (self.robot_mode >= 5) as u32;
        let running = (self.runtime_state == 2) as u32;
        power | running << 1
    }

    fn safety_bits(&self) -> u32 {
        match self.safety_mode {
            1 => 1,
            3 => 1 << 2,
            5 => 1 << 3,
            6 | 7 => 1 << 7,
            _ => 0,
        }
    }

    /// The value of output field `name` (of type `t`); fields it does not model read as zero.
    pub fn output(&self, field: &OutputField, t: ValueType) -> Value {
        use OutputField::*;
        match *field {
            Timestamp => Value::F64(self.time),
            ActualQ => Value::V6(self.q),
            ActualQd => Value::V6(self.qd),
            TargetQ => Value::V6(self.target_q),
            ActualTcpPose => Value::V6(self.tcp().to_pose()),
            RobotMode => Value::I32(self.robot_mode),
            SafetyMode => Value::I32(self.safety_mode),
            SafetyStatus => Value::I32(self.safety_mode),
            RuntimeState => Value::U32(self.runtime_state),
            RobotStatusBits => Value::U32(self.status_bits()),
            SafetyStatusBits => Value::U32(self.safety_bits()),
            JointMode => Value::V6I32([253; 6]),
            SpeedScaling | TargetSpeedFraction => Value::F64(self.speed_fraction),
            DigitalOutputs => {
                Value::U64(self.standard_digital_out as u64 | (self.tool_digital_out as u64) << 16)
            }
            Voltage => Value::F64(48.0),
            OutInt(i) => Value::I32(self.output_int[i as usize]),
            OutDouble(i) => Value::F64(self.output_double[i as usize]),
            InInt(i) => Value::I32(self.input_int[i as usize]),
            InDouble(i) => Value::F64(self.input_double[i as usize]),
            InBit(i) => Value::Bool(self.input_bits >> i & 1 == 1),
            InBits(w) => Value::U32((self.input_bits >> (32 * w as u32)) as u32),
            Zero => Value::zero(t),
        }
    }

    /// Applies input field `field` = `v`; inputs it does not model are accepted and ignored.
    pub fn input(&mut self, field: &InputField, v: &Value) {
        use InputField::*;
        match (*field, *v) {
            (Int(i), Value::I32(x)) => {
                self.input_int[i as usize] = x;
                self.input_int_written[i as usize] = self.time;
            }
            (Double(i), Value::F64(x)) => self.input_double[i as usize] = x,
            (Bit(i), Value::Bool(b)) => {
                let m = 1u128 << i;
                self.input_bits = if b {
                    self.input_bits | m
                } else {
                    self.input_bits & !m
                };
            }
            (Bits(w), Value::U32(x)) => {
                let m = (u32::MAX as u128) << (32 * w as u32);
                self.input_bits = (self.input_bits & !m) | ((x as u128) << (32 * w as u32));
            }
            (StandardOut { mask }, Value::U8(x)) => {
                self.standard_digital_out = apply(self.standard_digital_out, x, mask)
            }
            (ToolOut { mask }, Value::U8(x)) => {
                self.tool_digital_out = apply(self.tool_digital_out, x, mask)
            }
            (SpeedFraction, Value::F64(x)) => self.speed_fraction = x.clamp(0.0, 1.0),
            _ => {}
        }
    }
}

/// Masked outputs: a mask field sets which bits the value field changes (kept in `mask` by the
/// connection until the value arrives in the same package).
fn apply(old: u8, value: u8, mask: u8) -> u8 {
    (old & !mask) | (value & mask)
}

/// An output field, resolved once at setup.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OutputField {
    /// `timestamp`
    Timestamp,
    /// `actual_q`
    ActualQ,
    /// `actual_qd`
    ActualQd,
    /// `target_q`
    TargetQ,
    /// `actual_TCP_pose`
    ActualTcpPose,
    /// `robot_mode`
    RobotMode,
    /// `safety_mode`
    SafetyMode,
    /// `safety_status`
    SafetyStatus,
    /// `runtime_state`
    RuntimeState,
    /// `robot_status_bits`
    RobotStatusBits,
    /// `safety_status_bits`
    SafetyStatusBits,
    /// `joint_mode`
    JointMode,
    /// `speed_scaling`
    SpeedScaling,
    /// `target_speed_fraction`
    TargetSpeedFraction,
    /// `actual_digital_output_bits`
    DigitalOutputs,
    /// the voltages
    Voltage,
    /// `output_int_register_N`
    OutInt(u8),
    /// `output_double_register_N`
    OutDouble(u8),
    /// `input_int_register_N` read back
    InInt(u8),
    /// `input_double_register_N` read back
    InDouble(u8),
    /// `input_bit_register_N` read back
    InBit(u8),
    /// `input_bit_registers0_to_31` / `32_to_63` read back
    InBits(u8),
    /// a field the simulation does not model: zero
    Zero,
}

/// An input field, resolved once at setup.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InputField {
    /// `input_int_register_N`
    Int(u8),
    /// `input_double_register_N`
    Double(u8),
    /// `input_bit_register_N`
    Bit(u8),
    /// `input_bit_registers0_to_31` / `32_to_63`
    Bits(u8),
    /// `standard_digital_output`, with the mask last received
    StandardOut {
        /// The mask.
        mask: u8,
    },
    /// `standard_digital_output_mask`
    StandardMask,
    /// `tool_digital_output`, with the mask last received
    ToolOut {
        /// The mask.
        mask: u8,
    },
    /// `tool_digital_output_mask`
    ToolMask,
    /// `speed_slider_fraction`
    SpeedFraction,
    /// anything else: accepted, ignored
    Ignored,
}

fn register(name: &str, prefix: &str) -> Option<u8> {
    name.strip_prefix(prefix)?.parse().ok()
}

/// Resolves an output field name (already known to the field table).
pub fn output_field(name: &str) -> OutputField {
    use OutputField::*;
    match name {
        "timestamp" => Timestamp,
        "actual_q" => ActualQ,
        "actual_qd" => ActualQd,
        "target_q" => TargetQ,
        "actual_TCP_pose" | "target_TCP_pose" => ActualTcpPose,
        "robot_mode" => RobotMode,
        "safety_mode" => SafetyMode,
        "safety_status" => SafetyStatus,
        "runtime_state" => RuntimeState,
        "robot_status_bits" => RobotStatusBits,
        "safety_status_bits" => SafetyStatusBits,
        "joint_mode" => JointMode,
        "speed_scaling" => SpeedScaling,
        "target_speed_fraction" => TargetSpeedFraction,
        "actual_digital_output_bits" => DigitalOutputs,
        "actual_main_voltage" | "actual_robot_voltage" => Voltage,
        "input_bit_registers0_to_31" => InBits(0),
        "input_bit_registers32_to_63" => InBits(1),
        n => {
            if let Some(i) = register(n, "output_int_register_") {
                OutInt(i)
            } else if let Some(i) = register(n, "output_double_register_") {
                OutDouble(i)
            } else if let Some(i) = register(n, "input_int_register_") {
                InInt(i)
            } else if let Some(i) = register(n, "input_double_register_") {
                InDouble(i)
            } else if let Some(i) = register(n, "input_bit_register_") {
                InBit(i)
            } else {
                Zero
            }
        }
    }
}

/// Resolves an input field name (already known to the field table).
pub fn input_field(name: &str) -> InputField {
    use InputField::*;
    match name {
        "standard_digital_output" => StandardOut { mask: 0 },
        "standard_digital_output_mask" => StandardMask,
        "tool_digital_output" => ToolOut { mask: 0 },
        "tool_digital_output_mask" => ToolMask,
        "speed_slider_fraction" => SpeedFraction,
        "input_bit_registers0_to_31" => Bits(0),
        "input_bit_registers32_to_63" => Bits(1),
        n => {
            if let Some(i) = register(n, "input_int_register_") {
                Int(i)
            } else if let Some(i) = register(n, "input_double_register_") {
                Double(i)
            } else if let Some(i) = register(n, "input_bit_register_") {
                Bit(i)
            } else {
                Ignored
            }
        }
    }
}
