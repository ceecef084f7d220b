//! Native emulation of the programs a client uploads on the script port, run by the robot's
//! clock every tick (no URScript interpreter: the program is recognised and its register
//! protocol reproduced).
//!
//! ur_rtde's control program: `output_int_register_<off>` is 1 when ready, 2 when a command is
//! done; the command is in `input_int_register_<off>` (0 idle); real-time commands (servoJ 11,
//! speedJ 9, …) act every cycle while the register holds them, others act once. Parameters are in
//! `input_double_register_<off>..`. `<off>` is 0, or 24 with ur_rtde's upper register range.

use crate::controller::robot::RobotState;

/// What a servo thread tracks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Servo {
    /// Target joints (rad).
    pub q: [f64; 6],
    /// servoj lookahead time (s).
    pub lookahead: f64,
    /// servoj gain.
    pub gain: f64,
}

/// A running program.
#[derive(Clone, Debug, PartialEq)]
pub enum Program {
    /// corvid's servo program (arm-driver's `program::script`).
    Corvid {
        /// The last target sequence number seen.
        last_seq: i32,
        /// Cycles since it last changed.
        stale: u32,
    },
    /// ur_rtde's control script.
    UrRtde {
        /// Register offset (0 or 24).
        offset: usize,
        /// A non-real-time command was executed and waits for the register to clear.
        executing: bool,
        /// A blocking move is under way: "done" is signalled when it arrives.
        busy: bool,
    },
}

/// Motion the program commands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// Standing still (braking to a stop if moving).
    Idle,
    /// servoj toward a target.
    Servo(Servo),
    /// speedj at joint velocities.
    Speed {
        /// Target velocities (rad/s).
        qd: [f64; 6],
        /// Acceleration (rad/s²).
        acc: f64,
    },
    /// movej to a target.
    MoveJ {
        /// Target (rad).
        q: [f64; 6],
        /// Joint speed (rad/s).
        vel: f64,
        /// Joint acceleration (rad/s²).
        acc: f64,
    },
}

/// The RTDE watchdog of a program: the watched input register must be refreshed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Watchdog {
    /// The watched `input_int_register_N`.
    pub register: usize,
    /// Its minimum refresh rate (Hz).
    pub min_frequency: f64,
}

/// The emulated command ids of ur_rtde's control program.
mod cmd {
    pub const MOVEJ: i32 = 1;
    pub const SPEEDJ: i32 = 9;
    pub const SERVOJ: i32 = 11;
    pub const SPEED_STOP: i32 = 15;
    pub const SERVO_STOP: i32 = 16;
    pub const STOPJ: i32 = 34;
    pub const SET_WATCHDOG: i32 = 35;
    pub const STOP_SCRIPT: i32 = 255;
    /// Commands ur_rtde treats as real-time (acted on every cycle).
    pub const REALTIME: [i32; 16] = [24, 11, 9, 10, 6, 25, 26, 27, 38, 58, 66, 67, 68, 69, 70, 71];
}

/// The watchdog frequency a program arms with `rtde_set_watchdog("input_int_register_N", F, …)`.
fn armed_watchdog(script: &str) -> Option<(usize, f64)> {
    let at = script.find("rtde_set_watchdog(")?;
    let args = &script[at + "rtde_set_watchdog(".len()..];
    let mut parts = args.split(',');
    let name = parts.next()?.trim().trim_matches('"');
    let register = name.strip_prefix("input_int_register_")?.parse().ok()?;
    let hz = parts.next()?.trim().parse().ok()?;
    Some((register, hz))
}

/// Recognises a program sent to the script port; the watchdog it arms on start, if any.
pub fn recognise_with_watchdog(script: &str) -> Option<(Program, Option<Watchdog>)> {
    if script.trim_start().starts_with(arm_driver::program::MARKER) {
        let watchdog = armed_watchdog(script).map(|(register, min_frequency)| Watchdog {
            register: register.min(47),
            min_frequency: min_frequency.max(1e-3),
        });
        return Some((
            Program::Corvid {
                last_seq: i32::MIN,
                stale: 0,
            },
            watchdog,
        ));
    }
    recognise(script).map(|p| (p, None))
}

/// Recognises ur_rtde's control program.
pub fn recognise(script: &str) -> Option<Program> {
    if !(script.contains("RTDE Control Script") || script.contains("def rtde_control")) {
        return None;
    }
    let offset = script
        .lines()
        .find_map(|l| {
            let rest = l.trim().strip_prefix("global reg_offset_int =")?;
            rest.split('#').next()?.trim().parse::<usize>().ok()
        })
        .unwrap_or(0);
    Some(Program::UrRtde {
        offset: offset.min(24),
        executing: false,
        busy: false,
    })
}

impl RobotState {
    fn dreg(&self, off: usize, i: usize) -> f64 {
        self.input_double[(off + i).min(47)]
    }

    /// One tick of the running program (the robot's motion is integrated after it).
    pub(crate) fn run_program(&mut self) {
        // The watchdog first: a client that went quiet stops the program.
        if let Some(w) = self.watchdog {
            let last = self.input_int_written[w.register];
            if self.time - last > 1.0 / w.min_frequency {
                self.stop_program("RTDE watchdog: input register not refreshed");
                return;
            }
        }
        if let Some(Program::Corvid { last_seq, stale }) = self.program.clone() {
            self.run_corvid(last_seq, stale);
            return;
        }
        let Some(Program::UrRtde {
            offset,
            executing,
            busy,
        }) = self.program.clone()
        else {
            return;
        };
        if busy {
            // movej blocks the real script: "done" only once the arm has arrived.
            if !matches!(self.motion, Motion::MoveJ { .. }) {
                self.program = Some(Program::UrRtde {
                    offset,
                    executing: true,
                    busy: false,
                });
                self.output_int[offset] = 2;
            }
            return;
        }
        let command = self.input_int[offset];
        if cmd::REALTIME.contains(&command) {
            self.realtime(offset, command);
            self.output_int[offset] = 1;
            return;
        }
        if command == 0 {
            self.program = Some(Program::UrRtde {
                offset,
                executing: false,
                busy: false,
            });
            self.output_int[offset] = 1;
            return;
        }
        if executing {
            return; // done already; waits for the client to clear the register
        }
        let keep = self.process(offset, command);
        if keep {
            let blocking = command == cmd::MOVEJ && self.input_int[(offset + 1).min(47)] == 0;
            self.program = Some(Program::UrRtde {
                offset,
                executing: !blocking,
                busy: blocking,
            });
            if !blocking {
                self.output_int[offset] = 2;
            }
        }
    }

    /// One cycle of corvid's program (see arm-driver's `program` module for the register map).
    fn run_corvid(&mut self, last_seq: i32, stale: u32) {
        use arm_driver::program::{reg_in, reg_out, status};
        let seq = self.input_int[reg_in::TARGET_SEQ];
        let (last_seq, stale) = if seq != last_seq {
            (seq, 0)
        } else {
            (last_seq, stale.saturating_add(1))
        };
        self.program = Some(Program::Corvid { last_seq, stale });
        self.output_int[reg_out::SEQ_SEEN] = seq;
        let closed = self.input_int[reg_in::GRIPPER] == 1;
        self.tool_digital_out = (self.tool_digital_out & !1) | closed as u8;
        let servo = self.input_int[reg_in::MODE] == 1;
        let fresh = (stale as f64) <= self.input_double[reg_in::STALE_CYCLES];
        self.stop_decel = self.input_double[reg_in::STOP_DECEL];
        if servo && fresh {
            let q: [f64; 6] = core::array::from_fn(|i| self.input_double[reg_in::Q + i]);
            if q.iter().all(|v| v.is_finite()) {
                self.motion = Motion::Servo(Servo {
                    q,
                    lookahead: self.input_double[reg_in::LOOKAHEAD].clamp(0.03, 0.2),
                    gain: self.input_double[reg_in::GAIN].clamp(100.0, 2000.0),
                });
                self.output_int[reg_out::STATUS] = status::SERVOING;
            } else {
                self.motion = Motion::Idle;
                self.output_int[reg_out::STATUS] = status::FAULT;
            }
        } else {
            // stopj(decel): brake with the configured deceleration.
            self.motion = Motion::Idle;
            self.output_int[reg_out::STATUS] = if servo {
                status::STOPPED
            } else {
                status::READY
            };
        }
    }

    fn realtime(&mut self, off: usize, command: i32) {
        let q: [f64; 6] = core::array::from_fn(|i| self.dreg(off, i));
        match command {
            cmd::SERVOJ => {
                self.motion = Motion::Servo(Servo {
                    q,
                    lookahead: self.dreg(off, 9).clamp(0.03, 0.2),
                    gain: self.dreg(off, 10).clamp(100.0, 2000.0),
                });
            }
            cmd::SPEEDJ => {
                self.motion = Motion::Speed {
                    qd: q,
                    acc: self.dreg(off, 6).max(0.01),
                };
            }
            _ => {} // other real-time commands are not modelled: accepted, no motion
        }
    }

    /// A non-real-time command; `false` when it stopped the program.
    fn process(&mut self, off: usize, command: i32) -> bool {
        match command {
            cmd::MOVEJ => {
                self.motion = Motion::MoveJ {
                    q: core::array::from_fn(|i| self.dreg(off, i)),
                    vel: self.dreg(off, 6).max(1e-3),
                    acc: self.dreg(off, 7).max(1e-3),
                };
            }
            cmd::SERVO_STOP | cmd::SPEED_STOP | cmd::STOPJ => self.motion = Motion::Idle,
            cmd::SET_WATCHDOG => {
                self.watchdog = Some(Watchdog {
                    register: off,
                    min_frequency: self.dreg(off, 0).max(1e-3),
                });
                // The watch starts now.
                self.input_int_written[off] = self.time;
            }
            cmd::STOP_SCRIPT => {
                self.stop_program("Received stop script!");
                return false;
            }
            _ => {} // not modelled: answered as done
        }
        true
    }

    /// Stops the program: the arm brakes to a stop, the runtime state goes to stopped.
    pub fn stop_program(&mut self, why: &str) {
        self.program = None;
        self.watchdog = None;
        self.motion = Motion::Idle;
        self.runtime_state = 1;
        self.last_stop_reason = Some(why.to_owned());
    }

    /// Integrates the joints for one tick of `dt` under the commanded motion, within the joint
    /// speed and acceleration limits of the arm.
    pub(crate) fn integrate(&mut self, dt: f64) {
        use core::f64::consts::PI;
        const VMAX: [f64; 6] = [PI, PI, PI, 2.0 * PI, 2.0 * PI, 2.0 * PI];
        const AMAX: f64 = 15.0; // rad/s², above what servoj asks of a UR3e in practice
        let brake = self.safety_mode != 1; // a stop: brake whatever was commanded
        for i in 0..6 {
            let want = if brake {
                0.0
            } else {
                match self.motion {
                    Motion::Idle => 0.0,
                    // servoj: reach the target over the lookahead time; the gain stiffens it.
                    Motion::Servo(s) => {
                        let tau = s.lookahead * (300.0 / s.gain).sqrt().clamp(0.3, 3.0);
                        (s.q[i] - self.q[i]) / tau.max(dt)
                    }
                    Motion::Speed { qd, .. } => qd[i],
                    Motion::MoveJ { q, vel, acc } => {
                        // Trapezoid: the speed from which this joint can still stop on target.
                        let e = q[i] - self.q[i];
                        let stop_speed = (2.0 * acc * e.abs()).sqrt();
                        e.signum() * stop_speed.min(vel)
                    }
                }
            };
            let acc = match self.motion {
                Motion::Speed { acc, .. } | Motion::MoveJ { acc, .. } if !brake => acc.min(AMAX),
                Motion::Idle if self.stop_decel > 0.0 => self.stop_decel.min(AMAX),
                _ => AMAX,
            };
            let want = want.clamp(-VMAX[i], VMAX[i]);
            let dv = (want - self.qd[i]).clamp(-acc * dt, acc * dt);
            self.qd[i] += dv;
            self.q[i] += self.qd[i] * dt;
            self.target_q[i] = match self.motion {
                Motion::Servo(s) => s.q[i],
                Motion::MoveJ { q, .. } => q[i],
                _ => self.q[i],
            };
        }
        if let Motion::MoveJ { q, .. } = self.motion {
            // Within 0.1 mrad of the target on every joint the move ends on it (a discrete
            // trapezoid would otherwise dither around the target for ever).
            let arrived = (0..6).all(|i| (q[i] - self.q[i]).abs() < 1e-4);
            if arrived {
                self.q = q;
                self.qd = [0.0; 6];
                self.motion = Motion::Idle;
            }
        }
    }
}
