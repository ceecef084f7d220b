//! `corvid bench controllers`: the per-cycle cost of the rt-core controllers' `step()`, over a
//! seeded episode of each tool where the block moves every cycle (so every phase runs).

use std::process::ExitCode;
use std::time::Instant;

use corvid_cell::Cell;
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
    /// Cell file (default: the built-in paper cell).
    #[arg(long)]
    pub cell: Option<std::path::PathBuf>,
    /// Print one JSON object on the last line.
    #[arg(long)]
    pub json: bool,
}

/// The cell's tools (the built-in paper cell unless `--cell` is given).
fn tools(cell: &Cell) -> Result<Vec<(String, ToolModel)>, Box<dyn std::error::Error>> {
    cell.tools
        .iter()
        .map(|t| {
            Ok((
                t.name.clone(),
                t.model(cell.block.radius)
                    .map_err(|e| format!("tool {:?}: {e}", t.name))?,
            ))
        })
        .collect()
}

pub fn run(args: &ControllerArgs) -> CmdResult {
    let cell = Cell::load_or_default(args.cell.as_deref())?;
    let base = cell
        .arms
        .get("right")
        .or_else(|| cell.arms.values().next())
        .map_or(Vec2::new(0.40, -0.42), |a| Vec2::new(a.base[0], a.base[1]));
    let mut rows = Vec::new();
    let mut all = Vec::new();
    println!("controller step() cost, ns (block moving every cycle, every phase visited)");
    println!(
        "{:<10} {:<8} {:>7} {:>7} {:>7} {:>7} {:>8}",
        "controller", "tool", "N", "p50", "p99", "p99.9", "max"
    );
    for (name, model) in tools(&cell)? {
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
