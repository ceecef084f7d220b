//! The motion primitives behind `grasp(arm, tool)` and `release(arm, tool)`: above the tool,
//! down, close (or open), up — with the gripper given time to act and every move ramped.

use core::ops::Sub;

use super::{Command, Failure, Status};
use crate::Pose2;

/// Parameters of grasp and release.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimitiveParams {
    /// TCP height at which the gripper holds a tool lying on the table (m).
    pub grasp_height: f64,
    /// TCP height for travelling clear of everything (m).
    pub lift_height: f64,
    /// Largest horizontal speed (m/s).
    pub max_speed: f64,
    /// Largest vertical speed (m/s).
    pub max_vertical_speed: f64,
    /// Largest turn rate (rad/s).
    pub max_turn_rate: f64,
    /// Time the gripper needs to close or open (s).
    pub gripper_time: f64,
    /// Position tolerance of each stage (m).
    pub tolerance: f64,
    /// Time limit (s).
    pub timeout: f64,
}

impl Default for PrimitiveParams {
    fn default() -> Self {
        PrimitiveParams {
            grasp_height: 0.02,
            lift_height: 0.08,
            max_speed: 0.15,
            max_vertical_speed: 0.1,
            max_turn_rate: 1.5,
            gripper_time: 0.5,
            tolerance: 0.002,
            timeout: 30.0,
        }
    }
}

/// One cycle's input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimitiveInput {
    /// Time (s).
    pub t: f64,
    /// The TCP's planar pose now (table frame).
    pub tool: Pose2,
    /// The TCP's height now (m).
    pub height: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Stage {
    Lift,
    Above,
    Down,
    Gripper { since: f64 },
    Up,
    Done,
    Failed(Failure),
}

/// Grasp (close on the tool) or release (open and leave it), at the tool's pose.
#[derive(Clone, Copy, Debug)]
pub struct PickPlace {
    at: Pose2,
    close: bool,
    params: PrimitiveParams,
    stage: Stage,
    started: Option<f64>,
    last_t: Option<f64>,
    target: Option<(Pose2, f64)>,
}

impl PickPlace {
    /// `grasp`: close on the tool whose grasp point lies at `at`.
    pub fn grasp(at: Pose2, params: PrimitiveParams) -> PickPlace {
        Self::new(at, true, params)
    }

    /// `release`: put the held tool down with its grasp point at `at`, and open.
    pub fn release(at: Pose2, params: PrimitiveParams) -> PickPlace {
        Self::new(at, false, params)
    }

    fn new(at: Pose2, close: bool, params: PrimitiveParams) -> PickPlace {
        PickPlace {
            at,
            close,
            params,
            stage: Stage::Lift,
            started: None,
            last_t: None,
            target: None,
        }
    }

    /// One cycle.
    pub fn step(&mut self, input: &PrimitiveInput) -> Command {
        let start = *self.started.get_or_insert(input.t);
        let dt = self.last_t.map_or(0.0, |t| (input.t - t).max(0.0));
        self.last_t = Some(input.t);
        let (held, h) = self.target.unwrap_or((input.tool, input.height));
        let p = self.params;
        // Before the gripper acts it is as it was: open for a grasp, closed for a release.
        let grip_before = !self.close;
        if matches!(
            self.stage,
            Stage::Lift | Stage::Above | Stage::Down | Stage::Gripper { .. } | Stage::Up
        ) && input.t - start > p.timeout
        {
            self.stage = Stage::Failed(Failure::Timeout);
        }
        let (target, height, grip, status) = match self.stage {
            Stage::Done => (held, h, self.close, Status::Done),
            Stage::Failed(f) => (held, h, grip_before, Status::Failed(f)),
            Stage::Lift => {
                if h >= p.lift_height && input.height >= p.lift_height - p.tolerance {
                    self.stage = Stage::Above;
                }
                (held, p.lift_height, grip_before, Status::Running)
            }
            Stage::Above => {
                let t = ramp_pose(held, self.at, p.max_speed * dt, p.max_turn_rate * dt);
                if t.position().sub(self.at.position()).norm() < p.tolerance
                    && crate::math::wrap_angle(t.yaw - self.at.yaw).abs() < 0.02
                {
                    self.stage = Stage::Down;
                }
                (t, p.lift_height, grip_before, Status::Running)
            }
            Stage::Down => {
                // The ramped command at the bottom, and the arm there too.
                if h <= p.grasp_height && input.height <= p.grasp_height + p.tolerance {
                    self.stage = Stage::Gripper { since: input.t };
                }
                (self.at, p.grasp_height, grip_before, Status::Running)
            }
            Stage::Gripper { since } => {
                if input.t - since >= p.gripper_time {
                    self.stage = Stage::Up;
                }
                (self.at, p.grasp_height, self.close, Status::Running)
            }
            Stage::Up => {
                if h >= p.lift_height && input.height >= p.lift_height - p.tolerance {
                    self.stage = Stage::Done;
                }
                (self.at, p.lift_height, self.close, Status::Running)
            }
        };
        let dz = p.max_vertical_speed * dt;
        let height = h + (height - h).clamp(-dz, dz);
        self.target = Some((target, height));
        Command {
            tool: target,
            height,
            grip,
            status,
        }
    }
}

/// `from` moved toward `to` by at most `step` metres and `turn` radians.
pub(crate) fn ramp_pose(from: Pose2, to: Pose2, step: f64, turn: f64) -> Pose2 {
    let d = to.position().sub(from.position());
    let n = d.norm();
    let p = if n > step {
        from.position() + d.scale(step / n)
    } else {
        to.position()
    };
    let dy = crate::math::wrap_angle(to.yaw - from.yaw);
    Pose2::new(p.x, p.y, from.yaw + dy.clamp(-turn, turn))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An ideal arm following the commands; returns the commands of every cycle.
    fn run(mut prim: PickPlace, start: Pose2, h0: f64) -> Vec<Command> {
        let (mut tool, mut h) = (start, h0);
        let mut out = Vec::new();
        for k in 0..20_000 {
            let c = prim.step(&PrimitiveInput {
                t: k as f64 * 0.002,
                tool,
                height: h,
            });
            tool = c.tool;
            h = c.height;
            out.push(c);
            if c.status != Status::Running {
                break;
            }
        }
        out
    }

    #[test]
    fn grasp_goes_above_down_closes_and_lifts() {
        let at = Pose2::new(0.25, 0.05, 1.5);
        let cmds = run(
            PickPlace::grasp(at, PrimitiveParams::default()),
            Pose2::new(0.4, -0.2, 0.0),
            0.02,
        );
        let last = cmds.last().unwrap();
        assert_eq!(last.status, Status::Done);
        assert!(last.grip, "closed at the end");
        assert!(last.tool.position().sub(at.position()).norm() < 1e-9);
        // The gripper closed only at the bottom, and the tool never moved sideways low down.
        let first_closed = cmds.iter().position(|c| c.grip).unwrap();
        assert!((cmds[first_closed].height - 0.02).abs() < 1e-9);
        for w in cmds.windows(2) {
            let moved = w[1].tool.position().sub(w[0].tool.position()).norm();
            if moved > 1e-9 {
                assert!(w[1].height > 0.07, "sideways only when lifted");
            }
            assert!(
                (w[1].height - w[0].height).abs() <= 0.1 * 0.002 + 1e-12,
                "height ramped"
            );
        }
    }

    #[test]
    fn release_opens_at_the_bottom_and_a_stuck_arm_times_out() {
        let at = Pose2::new(-0.25, 0.05, 1.5);
        let cmds = run(
            PickPlace::release(at, PrimitiveParams::default()),
            Pose2::new(-0.1, -0.1, 1.0),
            0.08,
        );
        let last = cmds.last().unwrap();
        assert_eq!(last.status, Status::Done);
        assert!(!last.grip, "open at the end");
        assert!(cmds[0].grip, "holding the tool until it is down");
        // An arm that never lifts: the primitive gives up.
        let mut p = PickPlace::grasp(
            at,
            PrimitiveParams {
                timeout: 1.0,
                ..Default::default()
            },
        );
        let mut s = Status::Running;
        for k in 0..1000 {
            s = p
                .step(&PrimitiveInput {
                    t: k as f64 * 0.002,
                    tool: Pose2::IDENTITY,
                    height: 0.0,
                })
                .status;
        }
        assert_eq!(s, Status::Failed(Failure::Timeout));
    }
}
