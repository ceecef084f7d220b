//! `corvid bench limiter`: rt-core's jerk limiter against Ruckig (rsruckig) on the same seeded
//! six-joint cases — rest to rest, moving start, moving target — and its per-cycle cost.
//!
//! * duration ratio: the limiter's planned duration (the slowest joint) over Ruckig's
//!   time-synchronised duration for the same input; for a moving target, Ruckig's intercept time
//!   (the `T` at which its duration to `(p_t + v_t·T, v_t)` equals `T`, found by bisection).
//! * violation: the worst of `|v|/v_max − 1`, `|a|/a_max − 1`, `|Δa/Δt|/j_max − 1` over every
//!   streamed cycle and joint, and over each cycle's whole planned profile (exact extremes).
//! * settled: every joint exactly on the target within two cycles of the planned end, and staying.
//! * overshoot (rest-to-rest cases): how far a joint passes its target.
//! * cost: `update()` of six joints with the target moving every cycle (and jumping now and
//!   then); p50/p99/max of the wall-clock time, without synchronisation (the default) and with.

use std::process::ExitCode;
use std::time::Instant;

use rsruckig::prelude::*;
use rt_core::limiter::{JerkLimiter, JointTarget, Kin, Limits};
use rt_core::rng::SplitMix64;
use serde_json::json;

use super::stats::summarize;
use crate::CmdResult;

/// Options of `corvid bench limiter`.
#[derive(clap::Args, Clone, Debug)]
pub struct LimiterArgs {
    /// Cases per kind (rest-to-rest, moving start, moving target).
    #[arg(long, default_value_t = 100)]
    pub cases: usize,
    /// Cycles timed for the per-cycle cost.
    #[arg(long, default_value_t = 20_000)]
    pub cycles: usize,
    /// Seed of the cases.
    #[arg(long, default_value_t = 2026)]
    pub seed: u64,
    /// Print one JSON object on the last line.
    #[arg(long)]
    pub json: bool,
}

const DT: f64 = 0.002;
const N: usize = 6;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    RestToRest,
    MovingStart,
    MovingTarget,
}

struct Case {
    kind: Kind,
    limits: [Limits; N],
    start: [Kin; N],
    target: [JointTarget; N],
}

/// UR3e-like joint limits, varied per case: base joints slower than wrists.
fn case(rng: &mut SplitMix64, kind: Kind) -> Case {
    let limits: [Limits; N] = core::array::from_fn(|i| {
        let vmax = if i < 3 {
            rng.range(1.0, std::f64::consts::PI)
        } else {
            rng.range(2.0, std::f64::consts::TAU)
        };
        Limits {
            vmax,
            amax: rng.range(2.0, 15.0),
            jmax: rng.range(20.0, 300.0),
        }
    });
    let start = core::array::from_fn(|i| {
        let l = limits[i];
        loop {
            let k = match kind {
                Kind::MovingStart => Kin {
                    p: rng.range(-3.0, 3.0),
                    v: rng.range(-l.vmax, l.vmax) * 0.8,
                    a: rng.range(-l.amax, l.amax) * 0.8,
                },
                _ => Kin {
                    p: rng.range(-3.0, 3.0),
                    v: 0.0,
                    a: 0.0,
                },
            };
            // Only starts from which the velocity limit can still be kept.
            if (k.v + k.a * k.a.abs() / (2.0 * l.jmax)).abs() <= l.vmax {
                break k;
            }
        }
    });
    let target = core::array::from_fn(|i| JointTarget {
        p: rng.range(-3.0, 3.0),
        v: if kind == Kind::MovingTarget {
            rng.range(-0.3, 0.3) * limits[i].vmax
        } else {
            0.0
        },
    });
    Case {
        kind,
        limits,
        start,
        target,
    }
}

/// Ruckig's time-synchronised duration from the case's start to `(target + v·shift, v)`.
fn ruckig_duration(c: &Case, shift: f64) -> Result<f64, String> {
    let mut otg = Ruckig::<N, ThrowErrorHandler>::new(None, DT);
    let mut input = InputParameter::new(None);
    for i in 0..N {
        input.current_position[i] = c.start[i].p;
        input.current_velocity[i] = c.start[i].v;
        input.current_acceleration[i] = c.start[i].a;
        input.target_position[i] = c.target[i].p + c.target[i].v * shift;
        input.target_velocity[i] = c.target[i].v;
        input.max_velocity[i] = c.limits[i].vmax;
        input.max_acceleration[i] = c.limits[i].amax;
        input.max_jerk[i] = c.limits[i].jmax;
    }
    let mut traj = Trajectory::new(None);
    otg.calculate(&input, &mut traj)
        .map_err(|e| format!("ruckig: {e:?}"))?;
    Ok(traj.get_duration())
}

/// Ruckig's duration for the case; for a moving target, its intercept time.
fn ruckig_reference(c: &Case) -> Result<f64, String> {
    if c.kind != Kind::MovingTarget {
        return ruckig_duration(c, 0.0);
    }
    // g(T) = duration(target moved on by T) − T: negative once T is long enough.
    let (mut lo, mut hi) = (0.0, 1.0);
    while ruckig_duration(c, hi)? > hi {
        hi *= 2.0;
        if hi > 1e3 {
            return Err("ruckig: no intercept".into());
        }
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if ruckig_duration(c, mid)? > mid {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(hi)
}

struct Scored {
    ratio: f64,
    violation: f64,
    settled: bool,
    overshoot: f64,
}

fn score(c: &Case) -> Result<Scored, String> {
    let mut lim = JerkLimiter::new(c.limits, c.start, DT)
        .map_err(|e| e.to_string())?
        .with_sync(true);
    let planned = lim
        .plan(&c.target)
        .iter()
        .map(|p| p.duration)
        .fold(0.0, f64::max);
    let reference = ruckig_reference(c)?;
    let end_cycle = (planned / DT).ceil() as usize + 2;
    let mut violation = f64::NEG_INFINITY;
    let mut overshoot: f64 = 0.0;
    let mut prev = c.start;
    let mut target = c.target;
    let mut settled_since = None;
    for cycle in 0..end_cycle + 50 {
        for (prof, l) in lim.plan(&target).iter().zip(&c.limits) {
            let (vm, am) = prof.extremes();
            let shift = target.iter().map(|t| t.v.abs()).fold(0.0, f64::max);
            // The profile is relative to the target: its velocity bound is shifted by the target's.
            violation = violation
                .max((vm - shift) / l.vmax - 1.0)
                .max(am / l.amax - 1.0);
        }
        let s = *lim.update(&target);
        for i in 0..N {
            let l = c.limits[i];
            let jerk = (s[i].a - prev[i].a).abs() / DT;
            violation = violation
                .max(s[i].v.abs() / l.vmax - 1.0)
                .max(s[i].a.abs() / l.amax - 1.0)
                .max(jerk / l.jmax - 1.0);
            if c.kind == Kind::RestToRest {
                let dir = (c.target[i].p - c.start[i].p).signum();
                overshoot = overshoot.max((s[i].p - c.target[i].p) * dir);
            }
        }
        prev = s;
        for t in &mut target {
            t.p += t.v * DT;
        }
        let on = (0..N)
            .all(|i| (s[i].p - target[i].p).abs() <= 1e-9 && (s[i].v - target[i].v).abs() <= 1e-9);
        match (on, settled_since) {
            (true, None) => settled_since = Some(cycle),
            (false, Some(_)) => settled_since = None,
            _ => {}
        }
    }
    Ok(Scored {
        ratio: planned / reference,
        violation: violation.max(0.0),
        settled: settled_since.is_some_and(|c| c <= end_cycle),
        overshoot,
    })
}

/// Per-cycle cost of `update()` with a target that moves every cycle.
fn cycle_cost(cycles: usize, seed: u64, sync: bool) -> Vec<u64> {
    let mut rng = SplitMix64::new(seed);
    let c = case(&mut rng, Kind::MovingStart);
    let mut lim = JerkLimiter::new(c.limits, c.start, DT)
        .expect("valid limits")
        .with_sync(sync);
    let mut times = Vec::with_capacity(cycles);
    for k in 0..cycles {
        let t = k as f64 * DT;
        let jump = if k % 500 == 0 {
            rng.range(-1.0, 1.0)
        } else {
            0.0
        };
        let target: [JointTarget; N] = core::array::from_fn(|i| JointTarget {
            p: 0.5 * (t * 1.3 + i as f64).sin() + jump,
            v: 0.65 * (t * 1.3 + i as f64).cos(),
        });
        let t0 = Instant::now();
        let s = lim.update(&target);
        let ns = t0.elapsed().as_nanos() as u64;
        std::hint::black_box(s);
        times.push(ns);
    }
    times
}

pub fn run(args: &LimiterArgs) -> CmdResult {
    let mut rng = SplitMix64::new(args.seed);
    let mut rows = Vec::new();
    for kind in [Kind::RestToRest, Kind::MovingStart, Kind::MovingTarget] {
        for _ in 0..args.cases {
            let c = case(&mut rng, kind);
            rows.push((kind, score(&c)?));
        }
    }
    let mut ratios: Vec<f64> = rows.iter().map(|r| r.1.ratio).collect();
    ratios.sort_by(f64::total_cmp);
    let pct = |v: &[f64], p: f64| v[((p * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
    let max_violation = rows.iter().map(|r| r.1.violation).fold(0.0, f64::max);
    let settle_rate = rows.iter().filter(|r| r.1.settled).count() as f64 / rows.len() as f64;
    let max_overshoot = rows.iter().map(|r| r.1.overshoot).fold(0.0, f64::max);

    println!(
        "jerk limiter vs Ruckig (rsruckig, time-synchronised), {} cases, dt {DT} s",
        rows.len()
    );
    println!(
        "{:<14} {:>6} {:>12} {:>12} {:>12} {:>10} {:>12}",
        "kind", "N", "ratio p50", "ratio max", "ratio min", "settled", "violation"
    );
    for kind in [Kind::RestToRest, Kind::MovingStart, Kind::MovingTarget] {
        let mut r: Vec<f64> = rows
            .iter()
            .filter(|x| x.0 == kind)
            .map(|x| x.1.ratio)
            .collect();
        r.sort_by(f64::total_cmp);
        let sub: Vec<_> = rows.iter().filter(|x| x.0 == kind).collect();
        println!(
            "{:<14} {:>6} {:>12.6} {:>12.6} {:>12.6} {:>9.1}% {:>12.2e}",
            format!("{kind:?}"),
            r.len(),
            pct(&r, 0.5),
            r[r.len() - 1],
            r[0],
            100.0 * sub.iter().filter(|x| x.1.settled).count() as f64 / sub.len() as f64,
            sub.iter().map(|x| x.1.violation).fold(0.0, f64::max)
        );
    }
    println!("largest overshoot past a rest target: {max_overshoot:.2e} rad");

    let mut sync = cycle_cost(args.cycles, args.seed ^ 1, true);
    let mut nosync = cycle_cost(args.cycles, args.seed ^ 1, false);
    let s = summarize(&mut sync);
    let n = summarize(&mut nosync);
    println!("update() of {N} joints, target moving every cycle (ns):");
    println!(
        "  unsynchronised (default) N {} p50 {} p99 {} p99.9 {} max {}",
        n.n, n.p50, n.p99, n.p999, n.max
    );
    println!(
        "  synchronised             N {} p50 {} p99 {} p99.9 {} max {}",
        s.n, s.p50, s.p99, s.p999, s.max
    );
    if args.json {
        println!(
            "{}",
            json!({
                "duration_ratio_p50": pct(&ratios, 0.5),
                "duration_ratio_max": ratios[ratios.len() - 1],
                "duration_ratio_min": ratios[0],
                "max_violation": max_violation,
                "settle_rate": settle_rate,
                "max_overshoot_rad": max_overshoot,
                // The default configuration (synchronisation off: a streamed servo target needs
                // none); the synchronised figures beside it.
                "update_p50_ns": n.p50,
                "update_p99_ns": n.p99,
                "update_max_ns": n.max,
                "update_sync_p50_ns": s.p50,
                "update_sync_p99_ns": s.p99,
                "cases": rows.len(),
            })
        );
    }
    Ok(ExitCode::SUCCESS)
}
