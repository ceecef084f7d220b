//! `corvid bench controllers`: the per-cycle cost of the rt-core controllers' `step()`, over a
//! seeded episode of each tool where the block moves every cycle (so every phase runs).

use std::process::ExitCode;
use std::time::Instant;

use rt_core::controllers::interact::{Interact, InteractInput, InteractParams};
use rt_core::rng::SplitMix64;
use rt_core::{Pose2, ToolModel, Vec2};
use serde_json::json;

use super::stats::summarize;
use crate::CmdResult;

/// Options of `corvid bench controllers`.
#[derive(clap::Args, Clone, Debug)]
pub struct ControllerArgs {
    /// Cycles timed per tool.
    #[arg(long, default_value_t = 50_000)]
    pub cycles: usize,
    /// Print one JSON object on the last line.
    #[arg(long)]
    pub json: bool,
}

fn tools() -> Vec<(&'static str, ToolModel)> {
    let v = |x, y| Vec2::new(x, y);
    let up = [v(0.18, 0.0), v(0.24, 0.05)];
    let down = [v(0.18, 0.0), v(0.24, -0.05)];
    vec![
        (
            "stick",
            ToolModel::from_polyline(&[v(0.0, 0.0), v(0.28, 0.0)], &[], 0.02, 0.025),
        ),
        (
            "hook",
            ToolModel::from_polyline(
                &[v(0.0, 0.0), v(0.24, 0.0), v(0.24, 0.09)],
                &[],
                0.02,
                0.025,
            ),
        ),
        (
            "y-hook",
            ToolModel::from_polyline(&[v(0.0, 0.0), v(0.18, 0.0)], &[&up, &down], 0.02, 0.025),
        ),
    ]
    .into_iter()
    .map(|(n, m)| (n, m.expect("the cell's tools are valid")))
    .collect()
}

pub fn run(args: &ControllerArgs) -> CmdResult {
    let base = Vec2::new(0.40, -0.42);
    let mut rows = Vec::new();
    let mut all = Vec::new();
    println!("controller step() cost, ns (block moving every cycle, every phase visited)");
    println!(
        "{:<10} {:<8} {:>7} {:>7} {:>7} {:>7} {:>8}",
        "controller", "tool", "N", "p50", "p99", "p99.9", "max"
    );
    for (name, model) in tools() {
        let mut rng = SplitMix64::new(7);
        let mut ctl = Interact::new(model, base, InteractParams::default());
        let mut tool = Pose2::new(0.30, -0.25, 1.0);
        let mut times = Vec::with_capacity(args.cycles);
        for k in 0..args.cycles {
            let t = k as f64 * 0.002;
            let block = Vec2::new(0.2 + 0.05 * (t * 0.2).sin(), -0.1 + 0.03 * (t * 0.3).cos());
            let input = InteractInput {
                t,
                tool,
                height: if k % 3000 < 1500 { 0.02 } else { 0.08 },
                block: (!rng.next_u64().is_multiple_of(1000)).then_some(block),
                goal: Vec2::new(0.05, 0.0),
            };
            let t0 = Instant::now();
            let cmd = ctl.step(&input);
            times.push(t0.elapsed().as_nanos() as u64);
            tool = std::hint::black_box(cmd).tool;
        }
        let s = summarize(&mut times);
        println!(
            "{:<10} {:<8} {:>7} {:>7} {:>7} {:>7} {:>8}",
            "interact", name, s.n, s.p50, s.p99, s.p999, s.max
        );
        all.extend(times);
        rows.push(json!({"controller": "interact", "tool": name, "summary": s}));
    }
    let s = summarize(&mut all);
    if args.json {
        println!(
            "{}",
            json!({"interact_p50_ns": s.p50, "interact_p99_ns": s.p99, "cases": rows})
        );
    }
    Ok(ExitCode::SUCCESS)
}
