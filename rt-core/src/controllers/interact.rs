//! `interact(arm, tool, block, goal)`: drive the block to the goal with the tool (method section
//! 4), closed on the observed block every cycle.
//!
//! corvid's reading of the paper's circles: with the block at `b`, every face of the tool gives a
//! candidate pose — the tool turned so that the face's affordance vector points from the block to
//! the goal, and placed so that the face's contact point `p*` is on the block; the grasp point then
//! lies on a circle of radius `|p*|` about the block (`C_start`). Of these, the controller takes
//! the one whose grasp point is closest to the arm's base (`p_int_start`: "closest to the robot
//! base, with the orientation that puts p* on the block"). It approaches from behind the block,
//! then translates the tool with `k_int` toward the same construction about the goal (`p_int_end`)
//! while keeping `p*` on the observed block and the face turned toward the goal; if the block
//! leaves the contact point by more than the contact-loss distance it backs off and re-approaches.

use core::ops::{Add, Sub};

use super::{Command, Failure, Status};
use crate::affordance::Side;
use crate::selection::{PointStrategy, select_point};
use crate::{Pose2, ToolModel, Vec2};

/// The interact controller's parameters (cell file, `[controllers.interact]` later).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InteractParams {
    /// Translation gain `k_int` (1/s).
    pub k_int: f64,
    /// Largest tool speed (m/s).
    pub max_speed: f64,
    /// Largest tool turn rate (rad/s).
    pub max_turn_rate: f64,
    /// Largest vertical TCP speed (m/s): heights are ramped, never stepped, so that the joint
    /// path between two commands stays close to the Cartesian one (a stepped height makes the
    /// limiter's joint-space path dip toward the table).
    pub max_vertical_speed: f64,
    /// Done when the block is this close to the goal (m).
    pub goal_tolerance: f64,
    /// Contact lost when the block is this far from the contact point (m).
    pub contact_loss: f64,
    /// Stand-off behind the block for the approach (m).
    pub standoff: f64,
    /// Nearest the grasp point may come to the arm's base (m): "closest to the base" stops
    /// here, before the arm folds into its shoulder singularity.
    pub min_reach: f64,
    /// Grasp height of the TCP (m): the tool on the table.
    pub height: f64,
    /// Lift height of the TCP (m): the tool clear of the block, for travelling.
    pub lift_height: f64,
    /// Time limit (s).
    pub timeout: f64,
    /// How the contact point is chosen (the paper's metric, or an ablation).
    pub strategy: PointStrategy,
}

impl Default for InteractParams {
    fn default() -> Self {
        InteractParams {
            k_int: 1.5,
            max_speed: 0.08,
            max_turn_rate: 1.0,
            max_vertical_speed: 0.1,
            goal_tolerance: 0.003,
            contact_loss: 0.012,
            standoff: 0.02,
            min_reach: 0.15,
            height: 0.02,
            lift_height: 0.08,
            timeout: 60.0,
            strategy: PointStrategy::Manoeuvrability,
        }
    }
}

/// One cycle's input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InteractInput {
    /// Time (s).
    pub t: f64,
    /// The tool's grasp point now (table frame).
    pub tool: Pose2,
    /// The TCP's height above the table now (m).
    pub height: f64,
    /// The block's observed centre, or `None` when not seen.
    pub block: Option<Vec2>,
    /// The goal (table frame).
    pub goal: Vec2,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    /// Lifting the tool clear of the block.
    Lift,
    /// Travelling above the table to the pre-contact pose behind the block.
    Travel,
    /// Lowering the tool behind the block.
    Descend,
    /// Pushing.
    Push,
    /// Finished.
    Done,
    /// Gave up.
    Failed(Failure),
}

/// The candidate pose for pushing the block along `dir`: tool yaw, grasp point, contact point.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Face {
    yaw: f64,
    contact: Vec2,
    normal: Vec2,
    segment: usize,
    side: Side,
}

/// The interact controller.
#[derive(Clone, Copy, Debug)]
pub struct Interact {
    model: ToolModel,
    params: InteractParams,
    base: Vec2,
    phase: Phase,
    started: Option<f64>,
    last_t: Option<f64>,
    last_seen: f64,
    target: Option<Pose2>,
    height: Option<f64>,
    face: Option<Face>,
}

fn wrap(a: f64) -> f64 {
    crate::math::wrap_angle(a)
}

impl Interact {
    /// A controller for `model`, held by the arm whose base stands at `base` (table frame).
    pub fn new(model: ToolModel, base: Vec2, params: InteractParams) -> Interact {
        Interact {
            model,
            params,
            base,
            phase: Phase::Lift,
            started: None,
            last_t: None,
            last_seen: 0.0,
            target: None,
            height: None,
            face: None,
        }
    }

    /// Every face's pose for pushing a block at `b` along `dir`; the one nearest the base.
    fn best_face(&self, b: Vec2, dir: Vec2, keep: Option<(usize, Side)>) -> Option<Face> {
        let dir = dir.normalized()?;
        let mut best: Option<(f64, Face)> = None;
        for (i, seg) in self.model.segments.iter().enumerate() {
            for side in [Side::Left, Side::Right] {
                if keep.is_some_and(|k| k != (i, side)) {
                    continue; // in contact: the face in use stays the face in use
                }
                let a = match side {
                    Side::Left => seg.affordance_left,
                    Side::Right => seg.affordance_right,
                };
                let Some(an) = a.normalized() else { continue };
                // Turn the tool so this face's affordance points along `dir`.
                let yaw = wrap(dir.angle() - an.angle());
                let choice = crate::affordance::Choice {
                    segment: i,
                    side,
                    angle: 0.0,
                    tip: seg.a.add(seg.b).scale(0.5).add(a),
                };
                let Some(p) = select_point(&self.model, &choice, self.params.strategy, Vec2::ZERO)
                else {
                    continue;
                };
                // The key point must be on this face's side, in front of it.
                let mid = seg.a.add(seg.b).scale(0.5);
                if p.sub(mid).dot(an) <= 0.0 {
                    continue;
                }
                let pose = Pose2::new(0.0, 0.0, yaw);
                let grasp = b.sub(pose.apply(p));
                // No other part of the tool may overlap the block, at contact or behind it.
                let reach = 0.5 * self.model.width + self.model.block_radius;
                let clear = |g: Vec2| {
                    let at = Pose2::new(g.x, g.y, yaw);
                    self.model.segments.iter().all(|s| {
                        let (sa, sb) = (at.apply(s.a), at.apply(s.b));
                        let d = sb.sub(sa);
                        let t = (b.sub(sa).dot(d) / d.dot(d)).clamp(0.0, 1.0);
                        b.distance(sa.add(d.scale(t))) >= reach - 1e-6
                    })
                };
                if !clear(grasp) || !clear(grasp.sub(dir.scale(self.params.standoff))) {
                    continue;
                }
                let reach_now = grasp.distance(self.base);
                if reach_now < self.params.min_reach {
                    continue;
                }
                let cost = reach_now;
                if best.is_none_or(|(c, _)| cost < c) {
                    best = Some((
                        cost,
                        Face {
                            yaw,
                            contact: p,
                            normal: an,
                            segment: i,
                            side,
                        },
                    ));
                }
            }
        }
        best.map(|(_, f)| f)
    }

    /// `true` once the tool is behind the block, lowered (to within 2 mm of its grasp height),
    /// and pushing.
    pub fn is_pushing(&self) -> bool {
        self.phase == Phase::Push
    }

    /// The current phase's name (for status displays and logs).
    pub fn phase_name(&self) -> &'static str {
        match self.phase {
            Phase::Lift => "lift",
            Phase::Travel => "travel",
            Phase::Descend => "descend",
            Phase::Push => "push",
            Phase::Done => "done",
            Phase::Failed(_) => "failed",
        }
    }

    /// The grasp pose that puts the face's contact point on `b`.
    fn contact_pose(face: &Face, b: Vec2) -> Pose2 {
        let r = Pose2::new(0.0, 0.0, face.yaw);
        let g = b.sub(r.apply(face.contact));
        Pose2::new(g.x, g.y, face.yaw)
    }

    /// Moves `from` toward `to` by at most the speed and turn-rate limits over `dt`.
    fn limit(&self, from: Pose2, to: Pose2, dt: f64) -> Pose2 {
        let d = to.position().sub(from.position());
        let n = d.norm();
        let step = self.params.max_speed * dt;
        let p = if n > step {
            from.position().add(d.scale(step / n))
        } else {
            to.position()
        };
        let dy = wrap(to.yaw - from.yaw);
        let turn = self.params.max_turn_rate * dt;
        Pose2::new(p.x, p.y, from.yaw + dy.clamp(-turn, turn))
    }

    fn command(&self, tool: Pose2, status: Status) -> Command {
        self.command_at(tool, self.params.height, status)
    }

    fn command_at(&self, tool: Pose2, height: f64, status: Status) -> Command {
        Command {
            tool,
            height,
            grip: true,
            status,
        }
    }

    /// One cycle.
    pub fn step(&mut self, input: &InteractInput) -> Command {
        let start = *self.started.get_or_insert(input.t);
        let dt = self.last_t.map_or(0.0, |t| (input.t - t).max(0.0));
        self.last_t = Some(input.t);
        let held = self.target.unwrap_or(input.tool);
        match self.phase {
            Phase::Done => return self.command(held, Status::Done),
            Phase::Failed(f) => return self.command(held, Status::Failed(f)),
            _ => {}
        }
        if input.t - start > self.params.timeout {
            self.phase = Phase::Failed(Failure::Timeout);
            return self.command(held, Status::Failed(Failure::Timeout));
        }
        let Some(b) = input.block else {
            // Not seen: hold, and give up after a while.
            if input.t - self.last_seen > 1.0 {
                self.phase = Phase::Failed(Failure::BlockLost);
            }
            return self.command(held, Status::Running);
        };
        self.last_seen = input.t;
        let to_goal = input.goal.sub(b);
        if to_goal.norm() <= self.params.goal_tolerance {
            self.phase = Phase::Done;
            self.target = Some(held);
            return self.command(held, Status::Done);
        }
        // A face is chosen when an approach begins and kept until contact is lost.
        let keep = match self.phase {
            Phase::Lift => None,
            _ => self.face.map(|f| (f.segment, f.side)),
        };
        let face = self
            .best_face(b, to_goal, keep)
            .or_else(|| self.best_face(b, to_goal, None));
        let Some(face) = face else {
            self.phase = Phase::Failed(Failure::NoAffordance);
            return self.command(held, Status::Failed(Failure::NoAffordance));
        };
        self.face = Some(face);
        let contact = Self::contact_pose(&face, b);
        let dir = to_goal.normalized().unwrap_or(Vec2::ZERO);
        let pre = contact.position().sub(dir.scale(self.params.standoff));
        let pre_pose = Pose2::new(pre.x, pre.y, face.yaw);
        let (lift, grasp) = (self.params.lift_height, self.params.height);
        let (target, height) = match self.phase {
            Phase::Lift => {
                if input.height >= lift - 0.002 {
                    self.phase = Phase::Travel;
                }
                (held, lift)
            }
            Phase::Travel => {
                // Above the block: the tool cannot touch it on the way.
                let t = self.limit(held, pre_pose, dt);
                if t.position().distance(pre) < 0.002 && wrap(t.yaw - face.yaw).abs() < 0.05 {
                    self.phase = Phase::Descend;
                }
                (t, lift)
            }
            Phase::Descend => {
                let t = self.limit(held, pre_pose, dt);
                if input.height <= grasp + 0.002 {
                    self.phase = Phase::Push;
                }
                (t, grasp)
            }
            _ => {
                // Where the contact point is relative to the block now.
                let r = Pose2::new(0.0, 0.0, held.yaw);
                let at = held.position().add(r.apply(face.contact));
                let turn_needed = wrap(face.yaw - held.yaw);
                if at.distance(b) > self.params.contact_loss + self.params.standoff
                    || turn_needed.abs() > 1.0
                {
                    // Contact lost, or the face would have to swing round the block: lift and
                    // re-approach with whichever face suits the block's new place.
                    self.phase = Phase::Lift;
                    (held, grasp)
                } else {
                    // Move the contact point, not the grasp point: toward the block and along the
                    // push line with k_int, turning the tool about the contact point no faster
                    // than keeps that point's speed bounded.
                    let speed = (self.params.k_int * to_goal.norm()).min(self.params.max_speed);
                    let want = b.add(dir.scale(speed * dt.max(1e-3) * 2.0));
                    let step = self.params.max_speed * dt;
                    let d = want.sub(at);
                    let moved = if d.norm() > step {
                        at.add(d.scale(step / d.norm()))
                    } else {
                        want
                    };
                    let lever = face.contact.norm().max(1e-3);
                    let turn = self
                        .params
                        .max_turn_rate
                        .min(0.5 * self.params.max_speed / lever)
                        * dt;
                    let yaw = held.yaw + turn_needed.clamp(-turn, turn);
                    let g = moved.sub(Pose2::new(0.0, 0.0, yaw).apply(face.contact));
                    (Pose2::new(g.x, g.y, yaw), grasp)
                }
            }
        };
        self.target = Some(target);
        let from = self.height.unwrap_or(input.height);
        let dz = self.params.max_vertical_speed * dt;
        let height = from + (height - from).clamp(-dz, dz);
        self.height = Some(height);
        self.command_at(target, height, Status::Running)
    }
}
