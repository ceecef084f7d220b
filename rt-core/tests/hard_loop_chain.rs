//! The hard loop's motion chain, every cycle at 500 Hz: planar tool target → flange pose → IK
//! (nearest branch) → jerk limiter (with the target's velocity fed forward) → safety envelope.
//!
//! The interact controller (rt-core, issue #3) is not built yet, so the target is a planar tool
//! path of the shape interact produces — approach, push along a curve while turning the tool,
//! a stop for lost contact, re-approach. When the controller lands, this test streams its output.

use core::f64::consts::{PI, TAU};

use rt_core::Pose2;
use rt_core::kinematics::planar::{ArmMount, ToolOffset};
use rt_core::kinematics::{Joints, SingularityMargins, UrModel};
use rt_core::limiter::{JerkLimiter, JointTarget, Kin, Limits};
use rt_core::safety::{Envelope, EnvelopeInput, EnvelopeLimits, Violation};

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
        let current: Joints = self.limiter.state().map(|k| k.p);
        let flange = self.mount.flange_target(&self.offset, pose, 0.02);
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
