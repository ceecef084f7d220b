//! The safety envelope: the last check between the limiter and the robot.
//!
//! Every cycle the commanded joints are checked against joint position and speed limits, the
//! TCP against a workspace box in the table frame, a minimum height above the table and a
//! maximum TCP speed, and the upstream inputs against a staleness limit. Any violation, or stale
//! inputs, makes the envelope **hold**: it answers the last command that passed (the arm stands
//! still) with a typed reason. It never edits a command into something else — clipping one joint
//! of a path produces a different path, which is not safer.
//!
//! Like every rt-core component it is a `step(&mut self, &Input) -> Output` with time as input.

use crate::kinematics::planar::{ArmMount, ToolOffset};
use crate::kinematics::{DhParams, Joints};
use crate::math::sqrt;

/// The limits, all from the cell file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvelopeLimits {
    /// Lowest joint positions (rad).
    pub joint_min: Joints,
    /// Highest joint positions (rad).
    pub joint_max: Joints,
    /// Highest joint speeds (rad/s).
    pub joint_speed_max: Joints,
    /// TCP workspace box in the table frame, lower corner (m).
    pub workspace_min: [f64; 3],
    /// TCP workspace box in the table frame, upper corner (m).
    pub workspace_max: [f64; 3],
    /// Lowest TCP height above the table (m).
    pub min_height: f64,
    /// Highest TCP speed (m/s).
    pub tcp_speed_max: f64,
    /// Inputs older than this make the envelope hold (s).
    pub stale_after: f64,
}

/// Why the envelope holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Violation {
    /// The command holds NaN or infinity.
    NotFinite,
    /// A joint outside its range.
    JointPosition {
        /// Joint index.
        joint: u8,
        /// Commanded position (rad).
        value: f64,
    },
    /// A joint faster than its limit.
    JointSpeed {
        /// Joint index.
        joint: u8,
        /// Speed the command implies (rad/s).
        value: f64,
    },
    /// The TCP outside the workspace box.
    Workspace {
        /// 0 x, 1 y, 2 z.
        axis: u8,
        /// TCP coordinate (m).
        value: f64,
    },
    /// The TCP below the minimum height above the table.
    BelowTable {
        /// TCP height (m).
        height: f64,
    },
    /// The TCP faster than its limit.
    TcpSpeed {
        /// Speed the command implies (m/s).
        value: f64,
    },
    /// The upstream inputs are older than the staleness limit.
    StaleInput {
        /// Their age (s).
        age: f64,
    },
}

impl core::fmt::Display for Violation {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            Violation::NotFinite => f.write_str("command is not finite"),
            Violation::JointPosition { joint, value } => {
                write!(f, "joint {joint} at {value:.4} rad is outside its range")
            }
            Violation::JointSpeed { joint, value } => {
                write!(
                    f,
                    "joint {joint} at {value:.3} rad/s exceeds its speed limit"
                )
            }
            Violation::Workspace { axis, value } => write!(
                f,
                "TCP {} = {value:.4} m is outside the workspace",
                ["x", "y", "z"][axis as usize % 3]
            ),
            Violation::BelowTable { height } => {
                write!(f, "TCP {height:.4} m above the table is below the minimum")
            }
            Violation::TcpSpeed { value } => write!(f, "TCP at {value:.3} m/s exceeds its limit"),
            Violation::StaleInput { age } => write!(f, "inputs are {age:.3} s old: holding"),
        }
    }
}

/// One cycle's input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvelopeInput {
    /// Time of this cycle (s, robot time).
    pub now: f64,
    /// Time of the newest upstream input the command was made from (s, same clock).
    pub input_time: f64,
    /// The command to check.
    pub q: Joints,
}

/// One cycle's output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvelopeOutput {
    /// What to send: the input command if it passed, else the last one that did.
    pub q: Joints,
    /// `Ok` when the input command passed.
    pub verdict: Result<(), Violation>,
}

/// The envelope of one arm.
#[derive(Clone, Copy, Debug)]
pub struct Envelope {
    limits: EnvelopeLimits,
    dh: DhParams,
    mount: ArmMount,
    offset: ToolOffset,
    last: Option<(f64, Joints, [f64; 3])>, // (time, joints, TCP) of the last command that passed
}

impl Envelope {
    /// An envelope for an arm; `start` is where the arm is (the first hold position).
    pub fn new(
        limits: EnvelopeLimits,
        dh: DhParams,
        mount: ArmMount,
        offset: ToolOffset,
        now: f64,
        start: Joints,
    ) -> Envelope {
        let mut e = Envelope {
            limits,
            dh,
            mount,
            offset,
            last: None,
        };
        e.last = Some((now, start, e.tcp(&start)));
        e
    }

    fn tcp(&self, q: &Joints) -> [f64; 3] {
        let t = self
            .mount
            .tcp_from_flange(&self.offset, &self.dh.forward(q));
        [t.pos.x, t.pos.y, t.pos.z]
    }

    /// The last command that passed (where a hold keeps the arm).
    pub fn hold_position(&self) -> Option<Joints> {
        self.last.map(|(_, q, _)| q)
    }

    fn verdict(&self, input: &EnvelopeInput) -> Result<[f64; 3], Violation> {
        let l = &self.limits;
        let age = input.now - input.input_time;
        // NaN ages (a broken clock) count as stale too.
        if age.is_nan() || age > l.stale_after {
            return Err(Violation::StaleInput { age });
        }
        if input.q.iter().any(|v| !v.is_finite()) {
            return Err(Violation::NotFinite);
        }
        for (j, &v) in input.q.iter().enumerate() {
            if v < l.joint_min[j] || v > l.joint_max[j] {
                return Err(Violation::JointPosition {
                    joint: j as u8,
                    value: v,
                });
            }
        }
        let tcp = self.tcp(&input.q);
        for (axis, &v) in tcp.iter().enumerate() {
            if v < l.workspace_min[axis] || v > l.workspace_max[axis] {
                return Err(Violation::Workspace {
                    axis: axis as u8,
                    value: v,
                });
            }
        }
        if tcp[2] < l.min_height {
            return Err(Violation::BelowTable { height: tcp[2] });
        }
        if let Some((t, q, p)) = self.last {
            let dt = input.now - t;
            if dt > 0.0 {
                for (j, (&new, &old)) in input.q.iter().zip(&q).enumerate() {
                    let speed = (new - old).abs() / dt;
                    if speed > l.joint_speed_max[j] {
                        return Err(Violation::JointSpeed {
                            joint: j as u8,
                            value: speed,
                        });
                    }
                }
                let d = [tcp[0] - p[0], tcp[1] - p[1], tcp[2] - p[2]];
                let speed = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / dt;
                if speed > l.tcp_speed_max {
                    return Err(Violation::TcpSpeed { value: speed });
                }
            }
        }
        Ok(tcp)
    }

    /// Checks one cycle's command.
    pub fn step(&mut self, input: &EnvelopeInput) -> EnvelopeOutput {
        match self.verdict(input) {
            Ok(tcp) => {
                self.last = Some((input.now, input.q, tcp));
                EnvelopeOutput {
                    q: input.q,
                    verdict: Ok(()),
                }
            }
            Err(v) => {
                // Holding: the hold position's time moves on, so speeds are judged from it.
                let hold = self.last.map(|(_, q, p)| (input.now, q, p));
                self.last = hold;
                EnvelopeOutput {
                    q: hold.map(|(_, q, _)| q).unwrap_or(input.q),
                    verdict: Err(v),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Pose2;
    use crate::kinematics::{SingularityMargins, UrModel};

    fn limits() -> EnvelopeLimits {
        use core::f64::consts::{PI, TAU};
        EnvelopeLimits {
            joint_min: [-TAU; 6],
            joint_max: [TAU; 6],
            joint_speed_max: [PI, PI, PI, TAU, TAU, TAU],
            workspace_min: [-0.6, -0.35, 0.0],
            workspace_max: [0.6, 0.35, 0.4],
            min_height: 0.005,
            tcp_speed_max: 0.5,
            stale_after: 0.1,
        }
    }

    fn setup() -> (Envelope, Joints, DhParams, ArmMount, ToolOffset) {
        let dh = UrModel::Ur3e.dh();
        let mount = ArmMount {
            base: Pose2::new(0.40, -0.42, 0.0),
        };
        let offset = ToolOffset {
            pos: [0.0, 0.0, 0.15],
            yaw: 0.0,
        };
        let flange = mount.flange_target(&offset, &Pose2::new(0.3, -0.1, 0.5), 0.05);
        let q = dh
            .inverse_nearest(
                &flange,
                &[0.0, -1.9, -1.6, -1.2, 1.57, 0.0],
                &SingularityMargins::default(),
            )
            .unwrap();
        (
            Envelope::new(limits(), dh, mount, offset, 0.0, q),
            q,
            dh,
            mount,
            offset,
        )
    }

    #[test]
    fn a_good_command_passes_and_each_limit_gives_its_typed_reason() {
        let (mut env, q, dh, mount, offset) = setup();
        let ok = env.step(&EnvelopeInput {
            now: 0.002,
            input_time: 0.0,
            q,
        });
        assert_eq!(ok.verdict, Ok(()));

        let mut fast = q;
        fast[0] += 0.01; // 5 rad/s at 2 ms
        let out = env.step(&EnvelopeInput {
            now: 0.004,
            input_time: 0.003,
            q: fast,
        });
        assert!(
            matches!(out.verdict, Err(Violation::JointSpeed { joint: 0, .. })),
            "{out:?}"
        );
        assert_eq!(out.q, q, "holds the last good command");

        let mut nan = q;
        nan[3] = f64::NAN;
        let out = env.step(&EnvelopeInput {
            now: 0.006,
            input_time: 0.005,
            q: nan,
        });
        assert_eq!(out.verdict, Err(Violation::NotFinite));

        let mut far = q;
        far[5] = 7.0;
        let out = env.step(&EnvelopeInput {
            now: 0.008,
            input_time: 0.007,
            q: far,
        });
        assert!(matches!(
            out.verdict,
            Err(Violation::JointPosition { joint: 5, .. })
        ));

        let out = env.step(&EnvelopeInput {
            now: 0.5,
            input_time: 0.3,
            q,
        });
        assert!(matches!(out.verdict, Err(Violation::StaleInput { .. })));
        assert!(out.verdict.unwrap_err().to_string().contains("holding"));

        // Below the table: the same planar pose at −1 cm.
        let m = SingularityMargins::default();
        let low = dh
            .inverse_nearest(
                &mount.flange_target(&offset, &Pose2::new(0.3, -0.1, 0.5), -0.01),
                &q,
                &m,
            )
            .unwrap();
        let mut env2 = Envelope::new(limits(), dh, mount, offset, 0.0, low);
        let out = env2.step(&EnvelopeInput {
            now: 0.002,
            input_time: 0.0,
            q: low,
        });
        assert!(
            matches!(out.verdict, Err(Violation::Workspace { axis: 2, .. })),
            "{out:?}"
        );
        let mut no_box = limits();
        no_box.workspace_min[2] = -1.0;
        let mut env3 = Envelope::new(no_box, dh, mount, offset, 0.0, low);
        let out = env3.step(&EnvelopeInput {
            now: 0.002,
            input_time: 0.0,
            q: low,
        });
        assert!(
            matches!(out.verdict, Err(Violation::BelowTable { .. })),
            "{out:?}"
        );

        // Outside the box in x: a pose beyond the table's edge.
        let out_x = dh
            .inverse_nearest(
                &mount.flange_target(&offset, &Pose2::new(0.65, -0.2, 0.0), 0.05),
                &q,
                &m,
            )
            .unwrap();
        let mut env4 = Envelope::new(limits(), dh, mount, offset, 0.0, out_x);
        let out = env4.step(&EnvelopeInput {
            now: 0.002,
            input_time: 0.0,
            q: out_x,
        });
        assert!(
            matches!(out.verdict, Err(Violation::Workspace { axis: 0, .. })),
            "{out:?}"
        );
    }

    #[test]
    fn tcp_speed_is_limited_even_when_every_joint_is_within_its_own() {
        let (mut env, q, ..) = setup();
        let mut step = q;
        step[1] += 0.005; // 2.5 rad/s on the shoulder: within π, but the TCP moves fast
        let out = env.step(&EnvelopeInput {
            now: 0.002,
            input_time: 0.0,
            q: step,
        });
        assert!(
            matches!(out.verdict, Err(Violation::TcpSpeed { .. })),
            "{out:?}"
        );
    }
}
