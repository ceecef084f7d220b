//! The interact controller closed around the quasi-static pushing plant (tests/common). The arm
//! is ideal here (the tool is where the controller says); `hard_loop_chain.rs` runs it through
//! IK, the limiter and the envelope. The full physics check comes with the simulator.

use core::ops::{Add, Sub};

use rt_core::controllers::Status;
use rt_core::controllers::interact::{Interact, InteractInput, InteractParams};
use rt_core::rng::SplitMix64;
use rt_core::{Pose2, ToolModel, Vec2};

mod common;
use common::{Plant, tools};

const DT: f64 = 0.002;

/// Runs one episode; returns the final distance to the goal and whether the controller said done.
fn episode(model: &ToolModel, rng: &mut SplitMix64) -> (f64, Status, f64) {
    let base = Vec2::new(0.40, -0.42);
    let polar = |a: f64, r: f64| base.add(Vec2::from_angle(a).scale(r));
    let ang = rng.range(1.6, 2.4);
    let block = polar(ang, rng.range(0.25, 0.33));
    let goal = loop {
        let g = polar(ang + rng.range(-0.5, 0.5), rng.range(0.2, 0.36));
        let d = g.distance(block);
        if (0.05..0.25).contains(&d) {
            break g;
        }
    };
    // The tool starts clear of the block, between it and the base.
    let start = block.add(base.sub(block).normalized().unwrap().scale(0.2));
    let mut tool = Pose2::new(start.x, start.y, rng.range(-3.0, 3.0));
    let mut plant = Plant {
        block,
        radius: 0.025,
        mu: rng.range(0.2, 0.5),
    };
    let mut ctl = Interact::new(*model, base, InteractParams::default());
    let mut status = Status::Running;
    let mut t = 0.0;
    let mut height = 0.02;
    while t < 60.0 {
        let cmd = ctl.step(&InteractInput {
            t,
            tool,
            height,
            block: Some(plant.block),
            goal,
        });
        // The arm moves its TCP at 0.2 m/s vertically; a lifted tool clears the block.
        let dz = (cmd.height - height).clamp(-0.2 * DT, 0.2 * DT);
        height += dz;
        if height < 0.03 {
            plant.step(model, &tool, &cmd.tool);
        }
        tool = cmd.tool;
        status = cmd.status;
        if status != Status::Running {
            break;
        }
        t += DT;
    }
    (plant.block.distance(goal), status, t)
}

#[test]
fn interact_brings_a_disc_within_5_mm_of_its_goal_from_100_seeded_starts_with_each_tool() {
    for (name, model) in tools() {
        let mut rng = SplitMix64::new(2026);
        let mut errors = Vec::new();
        let mut failures = Vec::new();
        for i in 0..100 {
            let (err, status, t) = episode(&model, &mut rng);
            if err > 0.005 || status != Status::Done {
                failures.push((i, err, status, t));
            }
            errors.push(err);
        }
        errors.sort_by(f64::total_cmp);
        eprintln!(
            "{name}: median {:.2} mm, worst {:.2} mm, {} failed: {:?}",
            errors[50] * 1e3,
            errors[99] * 1e3,
            failures.len(),
            &failures[..failures.len().min(5)]
        );
        assert!(
            failures.is_empty(),
            "{name}: {} of 100 failed",
            failures.len()
        );
    }
}

#[test]
fn approach_ends_behind_the_block_and_pass_delivers_it_to_the_handover_point() {
    use rt_core::controllers::approach_pass::{Approach, Pass, handover_point};
    let (_, hook) = tools()[1];
    let right = Vec2::new(0.40, -0.42);
    let left = Vec2::new(-0.40, -0.42);
    let block = Vec2::new(0.22, -0.12);
    let goal = Vec2::new(-0.3, -0.1);
    // approach: done with the tool lowered and its contact point at the block.
    let mut plant = Plant {
        block,
        radius: 0.025,
        mu: 0.3,
    };
    let mut ctl = Approach::new(hook, right, InteractParams::default());
    let mut tool = Pose2::new(0.30, -0.25, 0.0);
    let mut height = 0.02;
    let mut done = false;
    for k in 0..20_000 {
        let cmd = ctl.step(&InteractInput {
            t: k as f64 * DT,
            tool,
            height,
            block: Some(plant.block),
            goal,
        });
        height = cmd.height;
        if height < 0.03 {
            plant.step(&hook, &tool, &cmd.tool);
        }
        tool = cmd.tool;
        if cmd.status == Status::Done {
            done = true;
            break;
        }
    }
    assert!(done, "approach finished");
    assert!(
        (height - 0.02).abs() <= 0.002,
        "lowered to within 2 mm: {height}"
    );
    assert!(
        plant.block.distance(block) < 0.002,
        "the approach did not disturb the block"
    );
    // pass: the block to the hand-over point both arms reach.
    let h = handover_point(plant.block, (right, 0.5), (left, 0.5), 0.08).unwrap();
    let mut pass = Pass::new(hook, right, h, InteractParams::default());
    let mut status = Status::Running;
    for k in 0..30_000 {
        let cmd = pass.step(&InteractInput {
            t: k as f64 * DT,
            tool,
            height,
            block: Some(plant.block),
            goal,
        });
        height = cmd.height;
        if height < 0.03 {
            plant.step(&hook, &tool, &cmd.tool);
        }
        tool = cmd.tool;
        status = cmd.status;
        if status != Status::Running {
            break;
        }
    }
    assert_eq!(status, Status::Done);
    assert!(plant.block.distance(h) < 0.005);
    assert!(
        plant.block.distance(left) <= 0.42 + 0.005,
        "now within the left arm's reach"
    );
}
