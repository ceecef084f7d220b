//! The limiter's time-optimal durations against Ruckig (rsruckig, a port of the original) on the
//! same seeded single-joint cases.

use rsruckig::prelude::*;
use rt_core::limiter::{Kin, plan};
use rt_core::rng::SplitMix64;

#[allow(clippy::too_many_arguments)]
fn ruckig_duration(
    p0: f64,
    v0: f64,
    a0: f64,
    pf: f64,
    vf: f64,
    vmax: f64,
    amax: f64,
    jmax: f64,
) -> f64 {
    let mut otg = Ruckig::<1, ThrowErrorHandler>::new(None, 0.002);
    let mut input = InputParameter::new(None);
    input.current_position[0] = p0;
    input.current_velocity[0] = v0;
    input.current_acceleration[0] = a0;
    input.target_position[0] = pf;
    input.target_velocity[0] = vf;
    input.max_velocity[0] = vmax;
    input.max_acceleration[0] = amax;
    input.max_jerk[0] = jmax;
    let mut traj = Trajectory::new(None);
    otg.calculate(&input, &mut traj).expect("ruckig solves");
    traj.get_duration()
}

#[test]
fn single_joint_durations_match_ruckig() {
    let mut rng = SplitMix64::new(42);
    let mut worst: f64 = 0.0;
    let mut ratios = Vec::new();
    let mut worst_case = String::new();
    let mut n = 0;
    while n < 3000 {
        let (vmax, amax, jmax) = (
            rng.range(0.5, 3.0),
            rng.range(0.5, 6.0),
            rng.range(2.0, 40.0),
        );
        let moving = n % 2 == 1;
        let (v0, a0) = if moving {
            (rng.range(-vmax, vmax), rng.range(-amax, amax))
        } else {
            (0.0, 0.0)
        };
        if (v0 + a0 * a0.abs() / (2.0 * jmax)).abs() > vmax {
            continue;
        }
        n += 1;
        let (p0, pf) = (rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
        let ours = plan(
            Kin {
                p: p0 - pf,
                v: v0,
                a: a0,
            },
            -vmax,
            vmax,
            amax,
            jmax,
        )
        .duration;
        let theirs = ruckig_duration(p0, v0, a0, pf, 0.0, vmax, amax, jmax);
        let ratio = ours / theirs;
        ratios.push((moving, ratio));
        if (ratio - 1.0).abs() > worst {
            worst = (ratio - 1.0).abs();
            worst_case = format!(
                "p0 {p0} v0 {v0} a0 {a0} pf {pf} lim {vmax} {amax} {jmax}: ours {ours} ruckig {theirs}"
            );
        }
    }
    for m in [false, true] {
        let mut r: Vec<f64> = ratios.iter().filter(|x| x.0 == m).map(|x| x.1).collect();
        r.sort_by(f64::total_cmp);
        let bad = r.iter().filter(|&&x| x > 1.0 + 1e-6).count();
        eprintln!(
            "moving {m}: n {} p50 {} p99 {} max {} min {} slower {bad}",
            r.len(),
            r[r.len() / 2],
            r[r.len() * 99 / 100],
            r[r.len() - 1],
            r[0]
        );
    }
    eprintln!("worst |ratio - 1| = {worst:e}: {worst_case}");
    assert!(worst < 1e-6, "{worst_case}");
}

/// A wider, longer sweep: run with `--ignored` when changing the solver.
#[test]
#[ignore]
fn single_joint_stress_100k() {
    let mut rng = SplitMix64::new(7);
    let (mut n, mut slower, mut worst) = (0, 0, 0.0f64);
    while n < 100_000 {
        let (vmax, amax, jmax) = (
            rng.range(0.1, 5.0),
            rng.range(0.1, 20.0),
            rng.range(0.5, 200.0),
        );
        let (v0, a0) = (
            rng.range(-vmax, vmax),
            rng.range(-amax, amax) * [0.0, 1.0, 0.999_999][n % 3],
        );
        if (v0 + a0 * a0.abs() / (2.0 * jmax)).abs() > vmax {
            continue;
        }
        n += 1;
        let (p0, pf) = (
            rng.range(-5.0, 5.0),
            rng.range(-5.0, 5.0) * [1.0, 1e-3, 0.0][n % 3],
        );
        let ours = plan(
            Kin {
                p: p0 - pf,
                v: v0,
                a: a0,
            },
            -vmax,
            vmax,
            amax,
            jmax,
        )
        .duration;
        let theirs = ruckig_duration(p0, v0, a0, pf, 0.0, vmax, amax, jmax);
        let r = ours / theirs;
        if r > 1.0 + 1e-9 {
            slower += 1;
            if r - 1.0 > worst {
                eprintln!("r {r}: p0 {p0} v0 {v0} a0 {a0} pf {pf} lim {vmax} {amax} {jmax}");
            }
        }
        worst = worst.max(r - 1.0);
    }
    eprintln!("100k: {slower} slower, worst ratio {}", 1.0 + worst);
}
