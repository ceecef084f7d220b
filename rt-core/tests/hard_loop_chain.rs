//! The hard loop's motion chain, every cycle at 500 Hz: planar tool target → flange pose → IK
//! (nearest branch) → jerk limiter (with the target's velocity fed forward) → safety envelope.
//!
//! Two sources of targets: a scripted tool path of interact's shape (approach, turning push,
//! contact-loss stop, re-approach), and the interact controller itself closed around the
//! quasi-static plant of tests/common.

use core::f64::consts::{PI, TAU};

use rt_core::kinematics::planar::{ArmMount, ToolOffset};
use rt_core::kinematics::{Joints, SingularityMargins, UrModel};
use rt_core::limiter::{JerkLimiter, JointTarget, Kin, Limits};
use rt_core::safety::{Envelope, EnvelopeInput, EnvelopeLimits, Violation};
use rt_core::{Pose2, Vec2};

const DT: f64 = 0.002;

/// The deployed cell's numbers (deploy/cell.toml `[safety]` and `[motion]`).
fn envelope_limits() -> EnvelopeLimits {
    EnvelopeLimits {
        joint_min: [-TAU, -TAU, -PI, -TAU, -TAU, -TAU],
        joint_max: [TAU, TAU, PI, TAU, TAU, TAU],
        joint_speed_max: [PI, PI, PI, TAU, TAU, TAU],
        workspace_min: [-0.60, -0.42, 0.0],
        workspace_max: [0.60, 0.35, 0.40],
        min_height: 0.005,
        tcp_speed_max: 0.5,
        stale_after: 0.1,
    }
}

fn motion_limits() -> [Limits; 6] {
    core::array::from_fn(|i| Limits {
        vmax: if i < 3 { 2.0 } else { 3.0 },
        amax: if i < 3 { 8.0 } else { 12.0 },
        jmax: if i < 3 { 80.0 } else { 150.0 },
    })
}

/// An interact-shaped tool path (table frame): where the grasp point should be at time `t`.
/// It stays within 0.36 m of the right arm's base at (0.40, −0.42), inside a UR3e's reach.
fn push_path(t: f64) -> Pose2 {
    // A point at angle `a` (rad) and radius `r` (m) about the base.
    let polar = |a: f64, r: f64, yaw: f64| Pose2::new(0.40 + r * a.cos(), -0.42 + r * a.sin(), yaw);
    let deg = PI / 180.0;
    match t {
        // Approach the block: in toward it, turning the tool.
        t if t < 1.0 => polar(80.0 * deg, 0.25 + 0.05 * t, 1.2 + 0.3 * t),
        // Push along an arc, turning the tool to keep the contact point on the block, with a
        // small radial correction as interact makes when the block drifts.
        t if t < 4.0 => {
            let s = (t - 1.0) / 3.0;
            polar(
                (80.0 + 45.0 * s) * deg,
                0.30 + 0.03 * (PI * s).sin(),
                1.5 + 0.6 * s,
            )
        }
        // Contact lost: stand still, then re-approach a little back and resume.
        t if t < 4.5 => push_path(3.999),
        t if t < 5.5 => {
            let p = push_path(3.999);
            let s = t - 4.5;
            Pose2::new(p.x + 0.03 * s, p.y - 0.02 * s, p.yaw - 0.2 * s)
        }
        _ => push_path(5.499),
    }
}

struct Chain {
    dh: rt_core::kinematics::DhParams,
    mount: ArmMount,
    offset: ToolOffset,
    margins: SingularityMargins,
    limiter: JerkLimiter<6>,
    envelope: Envelope,
    prev_target: Joints,
}

impl Chain {
    fn new(start_pose: Pose2) -> Chain {
        let dh = UrModel::Ur3e.dh();
        let mount = ArmMount {
            base: Pose2::new(0.40, -0.42, 0.0),
        };
        let offset = ToolOffset {
            pos: [0.0, 0.0, 0.15],
            yaw: 0.0,
        };
        let margins = SingularityMargins::default();
        let seed = [0.0, -1.9, -1.6, -1.2, 1.57, 0.0];
        let q0 = dh
            .inverse_nearest(
                &mount.flange_target(&offset, &start_pose, 0.02),
                &seed,
                &margins,
            )
            .expect("start reachable");
        Chain {
            dh,
            mount,
            offset,
            margins,
            limiter: JerkLimiter::new(motion_limits(), q0.map(|p| Kin { p, v: 0.0, a: 0.0 }), DT)
                .unwrap(),
            envelope: Envelope::new(envelope_limits(), dh, mount, offset, 0.0, q0),
            prev_target: q0,
        }
    }

    /// One cycle; returns the command sent and the envelope's verdict.
    fn cycle(&mut self, now: f64, pose: &Pose2) -> (Joints, Result<(), Violation>) {
        self.cycle_at(now, pose, 0.02)
    }

    /// One cycle toward `pose` at TCP height `height`.
    fn cycle_at(&mut self, now: f64, pose: &Pose2, height: f64) -> (Joints, Result<(), Violation>) {
        let current: Joints = self.limiter.state().map(|k| k.p);
        let flange = self.mount.flange_target(&self.offset, pose, height);
        let target = self
            .dh
            .inverse_nearest(&flange, &current, &self.margins)
            .expect("the path stays clear of singularities");
        let joint_targets: [JointTarget; 6] = core::array::from_fn(|i| JointTarget {
            p: target[i],
            v: (target[i] - self.prev_target[i]) / DT,
        });
        self.prev_target = target;
        let q: Joints = self.limiter.update(&joint_targets).map(|k| k.p);
        let out = self.envelope.step(&EnvelopeInput {
            now,
            input_time: now,
            q,
        });
        (out.q, out.verdict)
    }
}

#[test]
fn an_interact_shaped_path_passes_the_chain_within_every_limit_at_every_cycle() {
    let mut chain = Chain::new(push_path(0.0));
    let env = envelope_limits();
    let motion = motion_limits();
    let mut prev: Joints = chain.limiter.state().map(|k| k.p);
    let mut tracking = Vec::new();
    for k in 1..=3000 {
        let now = k as f64 * DT;
        let pose = push_path(now);
        let (q, verdict) = chain.cycle(now, &pose);
        assert_eq!(verdict, Ok(()), "cycle {k}");
        for j in 0..6 {
            assert!(q[j] >= env.joint_min[j] && q[j] <= env.joint_max[j]);
            let speed = (q[j] - prev[j]).abs() / DT;
            assert!(
                speed <= motion[j].vmax * (1.0 + 1e-9),
                "cycle {k} joint {j}: {speed}"
            );
        }
        let state = chain.limiter.state();
        for j in 0..6 {
            assert!(state[j].a.abs() <= motion[j].amax * (1.0 + 1e-9));
        }
        // The TCP follows the path closely (the limiter is far from its limits here).
        let tcp = chain
            .mount
            .tcp_from_flange(&chain.offset, &chain.dh.forward(&q));
        let (planar, h) = ArmMount::planar(&tcp);
        tracking.push(((planar.x - pose.x).powi(2) + (planar.y - pose.y).powi(2)).sqrt());
        assert!((h - 0.02).abs() < 0.01, "cycle {k}: height {h}");
        prev = q;
    }
    // The TCP lags where the path's velocity jumps (start of the push, the stop, the restart):
    // a jerk-limited arm cannot follow a step in velocity. Elsewhere it follows closely.
    tracking.sort_by(f64::total_cmp);
    let (median, worst) = (tracking[tracking.len() / 2], tracking[tracking.len() - 1]);
    eprintln!("tracking error: median {median:.2e} m, worst {worst:.2e} m");
    assert!(median < 2e-4, "median tracking error {median} m");
    assert!(worst < 0.01, "worst tracking error {worst} m");
}

#[test]
fn a_path_leaving_the_workspace_is_held_at_its_edge() {
    let mut chain = Chain::new(Pose2::new(0.45, -0.15, 1.5));
    let mut held = None;
    for k in 1..=1500 {
        let now = k as f64 * DT;
        // Toward the table's right edge (x = 0.60) at 5 cm/s, and beyond.
        let pose = Pose2::new(0.45 + 0.05 * now, -0.15, 1.5);
        let (q, verdict) = chain.cycle(now, &pose);
        match verdict {
            Ok(()) => assert!(held.is_none(), "after a hold no command passes here"),
            Err(Violation::Workspace { axis: 0, value }) => {
                assert!(value > 0.60);
                match held {
                    None => held = Some(q),
                    Some(h) => assert_eq!(q, h, "the hold keeps the last safe command"),
                }
            }
            Err(other) => panic!("cycle {k}: unexpected {other}"),
        }
    }
    assert!(held.is_some(), "the envelope stopped the arm at the edge");
}

mod common;

/// The real thing: the interact controller's output, every cycle, through IK, the limiter and the
/// envelope; the plant is pushed by the tool where the arm actually puts it (forward kinematics
/// of the command sent), and the controller sees that pose.
#[test]
fn the_interact_controllers_output_passes_the_chain_within_every_limit() {
    use rt_core::controllers::Status;
    use rt_core::controllers::interact::{Interact, InteractInput, InteractParams};
    use rt_core::rng::SplitMix64;

    let env = envelope_limits();
    let motion = motion_limits();
    let base = Vec2::new(0.40, -0.42);
    let mut rng = SplitMix64::new(11);
    for (name, model) in common::tools() {
        for episode in 0..5 {
            let polar = |a: f64, r: f64| base + Vec2::from_angle(a).scale(r);
            let ang = rng.range(1.7, 2.3);
            let block = polar(ang, rng.range(0.26, 0.32));
            let goal = polar(ang + rng.range(-0.3, 0.3), rng.range(0.22, 0.32));
            let start = polar(ang + 0.4, 0.22);
            let mut chain = Chain::new(Pose2::new(start.x, start.y, 1.5));
            let mut plant = common::Plant {
                block,
                radius: 0.025,
                mu: 0.3,
            };
            let mut ctl = Interact::new(model, base, InteractParams::default());
            let mut prev: Joints = chain.limiter.state().map(|k| k.p);
            let mut tool_pose = {
                let tcp = chain
                    .mount
                    .tcp_from_flange(&chain.offset, &chain.dh.forward(&prev));
                ArmMount::planar(&tcp)
            };
            let mut done = false;
            for k in 1..=30_000 {
                let now = k as f64 * DT;
                let cmd = ctl.step(&InteractInput {
                    t: now,
                    tool: tool_pose.0,
                    height: tool_pose.1,
                    block: Some(plant.block),
                    goal,
                });
                let (q, verdict) = chain.cycle_at(now, &cmd.tool, cmd.height);
                assert_eq!(verdict, Ok(()), "{name} #{episode} cycle {k}");
                for j in 0..6 {
                    assert!(q[j] >= env.joint_min[j] && q[j] <= env.joint_max[j]);
                    let speed = (q[j] - prev[j]).abs() / DT;
                    assert!(
                        speed <= motion[j].vmax * (1.0 + 1e-9),
                        "{name} cycle {k} joint {j}: {speed}"
                    );
                }
                let tcp = chain
                    .mount
                    .tcp_from_flange(&chain.offset, &chain.dh.forward(&q));
                let next = ArmMount::planar(&tcp);
                if next.1 < 0.03 {
                    plant.step(&model, &tool_pose.0, &next.0);
                }
                tool_pose = next;
                prev = q;
                if cmd.status == Status::Done {
                    done = true;
                    break;
                }
            }
            let err = plant.block.distance(goal);
            assert!(
                done && err < 0.005,
                "{name} #{episode}: done {done}, error {err}"
            );
        }
    }
}
