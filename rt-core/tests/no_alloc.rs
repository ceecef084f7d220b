//! The limiter's and the kinematics' per-cycle paths allocate nothing (counting allocator).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use rt_core::Pose2;
use rt_core::kinematics::planar::{ArmMount, ToolOffset};
use rt_core::kinematics::{SingularityMargins, UrModel};
use rt_core::limiter::{JerkLimiter, JointTarget, Kin, Limits};
use rt_core::safety::{Envelope, EnvelopeInput, EnvelopeLimits};

struct Counting;
thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}
// SAFETY: forwards to the system allocator; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as ours.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as ours.
        unsafe { System.dealloc(ptr, layout) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocs() -> u64 {
    ALLOCS.with(|c| c.get())
}

#[test]
fn limiter_ik_and_envelope_cycles_allocate_nothing() {
    let l = Limits {
        vmax: 1.0,
        amax: 3.0,
        jmax: 30.0,
    };
    let dh = UrModel::Ur3e.dh();
    let margins = SingularityMargins::default();
    let q0 = [0.2, -1.4, 1.5, -1.7, -1.57, 0.3];
    let mut lim = JerkLimiter::new([l; 6], q0.map(|p| Kin { p, v: 0.0, a: 0.0 }), 0.002)
        .unwrap()
        .with_sync(true);
    let mut envelope = Envelope::new(
        EnvelopeLimits {
            joint_min: [-7.0; 6],
            joint_max: [7.0; 6],
            joint_speed_max: [10.0; 6],
            workspace_min: [-2.0; 3],
            workspace_max: [2.0; 3],
            min_height: -2.0,
            tcp_speed_max: 10.0,
            stale_after: 0.1,
        },
        dh,
        ArmMount {
            base: Pose2::new(0.4, -0.42, 0.0),
        },
        ToolOffset::NONE,
        0.0,
        q0,
    );
    let before = allocs();
    let mut q = q0;
    let mut passed = 0;
    for cycle in 0..10_000 {
        // A target that moves every cycle (a circle in joint space) and jumps now and then.
        let t = cycle as f64 * 0.002;
        let jump = if cycle % 997 == 0 { 0.3 } else { 0.0 };
        let target: [JointTarget; 6] = core::array::from_fn(|i| JointTarget {
            p: q0[i] + 0.2 * (t + i as f64).sin() + jump,
            v: 0.2 * (t + i as f64).cos(),
        });
        let s = lim.update(&target);
        for i in 0..6 {
            q[i] = s[i].p;
        }
        let flange = dh.forward(&q);
        let back = dh.inverse_nearest(&flange, &q, &margins);
        assert!(back.is_ok() || cycle > 0);
        let out = envelope.step(&EnvelopeInput {
            now: t,
            input_time: t,
            q,
        });
        passed += out.verdict.is_ok() as usize;
    }
    assert_eq!(allocs() - before, 0);
    assert!(passed > 9_000, "{passed}");
}

#[test]
fn interact_steps_allocate_nothing() {
    use rt_core::controllers::interact::{Interact, InteractInput, InteractParams};
    use rt_core::{ToolModel, Vec2};
    let model = ToolModel::from_polyline(
        &[
            Vec2::new(0.0, 0.0),
            Vec2::new(0.24, 0.0),
            Vec2::new(0.24, 0.09),
        ],
        &[],
        0.02,
        0.025,
    )
    .unwrap();
    let mut ctl = Interact::new(model, Vec2::new(0.4, -0.42), InteractParams::default());
    let mut tool = Pose2::new(0.3, -0.2, 1.0);
    let before = allocs();
    let mut moved = 0.0;
    for k in 0..10_000 {
        let t = k as f64 * 0.002;
        // The block wanders and is lost now and then, so every phase runs.
        let block = (k % 1500 > 20).then(|| Vec2::new(0.25 + 0.05 * (t * 0.3).sin(), -0.1));
        let cmd = ctl.step(&InteractInput {
            t,
            tool,
            height: if k % 400 < 200 { 0.08 } else { 0.02 },
            block,
            goal: Vec2::new(0.1, -0.05),
        });
        moved += cmd.tool.position().distance(tool.position());
        tool = cmd.tool;
    }
    assert_eq!(allocs() - before, 0);
    assert!(moved > 0.0);
}
