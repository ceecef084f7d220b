//! The time-optimal jerk-limited profile of one joint, in the frame of a target that moves at
//! constant velocity (so in that frame the target is at rest at 0).
//!
//! A profile has seven segments of constant jerk, in three phases:
//!
//! ```text
//! A: (v0, a0) → (vp, 0)   up to 3 segments: ramp, hold at ±a_max, ramp to a = 0
//! B: cruise at vp         1 segment, a = 0 (only at a velocity bound when time-optimal)
//! C: (vp, 0) → (0, 0)     up to 3 segments
//! ```
//!
//! This is the shape of Ruckig's position profiles (its phase 4 is the cruise). For a given peak
//! velocity `vp` both velocity changes are closed-form and time-optimal; the distance they cover,
//! `S(vp)`, must equal the distance to the target. `S` is continuous but not monotone (square-root
//! cusps where a phase turns round, smooth extrema elsewhere), so the solver splits the `vp` axis
//! at the points where the closed forms change, samples each piece, refines every sign change with
//! bracketed regula falsi (Anderson–Björck), and keeps the fastest root — or cruises at a velocity bound when the
//! target is farther than any root reaches.

use crate::math::{abs, sqrt};

/// Kinematic state of one joint.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kin {
    /// Position (rad).
    pub p: f64,
    /// Velocity (rad/s).
    pub v: f64,
    /// Acceleration (rad/s²).
    pub a: f64,
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Seg {
    pub jerk: f64,
    pub dur: f64,
}

/// Advances `k` by `t` under constant jerk `j`.
#[inline]
pub(crate) fn advance(k: Kin, j: f64, t: f64) -> Kin {
    Kin {
        p: k.p + t * (k.v + t * (0.5 * k.a + t * (j * (1.0 / 6.0)))),
        v: k.v + t * (k.a + t * 0.5 * j),
        a: k.a + t * j,
    }
}

/// The time-optimal change from `(v0, a0)` to `(v1, 0)`: three segments.
#[inline]
fn velocity_change(v0: f64, a0: f64, v1: f64, amax: f64, j: f64) -> [Seg; 3] {
    // Which way the acceleration must go: compare with the velocity reached by ramping a to 0.
    let v_ramp = v0 + a0 * abs(a0) / (2.0 * j);
    let (s, v0, a0, v1) = if v1 >= v_ramp {
        (1.0, v0, a0, v1)
    } else {
        (-1.0, -v0, -a0, -v1)
    };
    let dv = v1 - v0;
    let inv_j = 1.0 / j;
    let segs = if a0 <= amax {
        let peak = sqrt((j * dv + 0.5 * a0 * a0).max(0.0));
        if peak <= amax {
            [(j, (peak - a0) * inv_j), (0.0, 0.0), (-j, peak * inv_j)]
        } else {
            let hold = (dv - (2.0 * amax * amax - a0 * a0) * 0.5 * inv_j) / amax;
            [
                (j, (amax - a0) * inv_j),
                (0.0, hold.max(0.0)),
                (-j, amax * inv_j),
            ]
        }
    } else {
        // Starting above the acceleration limit: come down to it first.
        let hold = (dv - a0 * a0 * 0.5 * inv_j) / amax;
        [
            (-j, (a0 - amax) * inv_j),
            (0.0, hold.max(0.0)),
            (-j, amax * inv_j),
        ]
    };
    segs.map(|(jerk, dur)| Seg {
        jerk: s * jerk,
        dur: dur.max(0.0),
    })
}

/// Phases A and C through peak velocity `vp` (no cruise): segments, distance covered, duration.
#[inline]
pub(crate) fn through(start: Kin, vp: f64, amax: f64, j: f64) -> ([Seg; 6], f64, f64) {
    let a = velocity_change(start.v, start.a, vp, amax, j);
    let c = velocity_change(vp, 0.0, 0.0, amax, j);
    let segs = [a[0], a[1], a[2], c[0], c[1], c[2]];
    let mut k = Kin {
        p: 0.0,
        v: start.v,
        a: start.a,
    };
    let mut t = 0.0;
    for (i, s) in segs.iter().enumerate() {
        k = advance(k, s.jerk, s.dur);
        if i == 2 {
            // End of phase A: exactly (vp, 0) in exact arithmetic; pin it against rounding.
            k.v = vp;
            k.a = 0.0;
        }
        t += s.dur;
    }
    (segs, k.p, t)
}

/// The "dip" family: ramp the acceleration from `a0` to `dip` first, then change velocity
/// time-optimally to `(0, 0)`. Ruckig's UDUD profiles whose middle acceleration is not zero: the
/// velocity does not turn round, but the distance covered differs from the direct change's.
#[inline]
pub(crate) fn via_dip(start: Kin, dip: f64, amax: f64, j: f64) -> ([Seg; 4], f64, f64) {
    let first = Seg {
        jerk: if dip >= start.a { j } else { -j },
        dur: abs(dip - start.a) / j,
    };
    let mut k = advance(
        Kin {
            p: 0.0,
            v: start.v,
            a: start.a,
        },
        first.jerk,
        first.dur,
    );
    k.a = dip;
    let rest = velocity_change(k.v, k.a, 0.0, amax, j);
    let segs = [first, rest[0], rest[1], rest[2]];
    let mut t = first.dur;
    for s in &rest {
        k = advance(k, s.jerk, s.dur);
        t += s.dur;
    }
    (segs, k.p, t)
}

/// Distance and duration of the time-optimal change from `(v0, a0)` to `(v1, 0)`, without
/// building segments (the hot path of the root search; same formulas as [`velocity_change`]).
#[inline(always)]
fn velocity_change_pt(v0: f64, a0: f64, v1: f64, amax: f64, j: f64, inv_j: f64) -> (f64, f64) {
    let v_ramp = v0 + a0 * abs(a0) * 0.5 * inv_j;
    let (s, v0s, a0s, v1s) = if v1 >= v_ramp {
        (1.0, v0, a0, v1)
    } else {
        (-1.0, -v0, -a0, -v1)
    };
    let dv = v1s - v0s;
    let (ja, t1, th, t3) = if a0s <= amax {
        let peak = sqrt((j * dv + 0.5 * a0s * a0s).max(0.0));
        if peak <= amax {
            (j, ((peak - a0s) * inv_j).max(0.0), 0.0, peak * inv_j)
        } else {
            let hold = (dv - (2.0 * amax * amax - a0s * a0s) * 0.5 * inv_j) / amax;
            (
                j,
                ((amax - a0s) * inv_j).max(0.0),
                hold.max(0.0),
                amax * inv_j,
            )
        }
    } else {
        let hold = (dv - a0s * a0s * 0.5 * inv_j) / amax;
        (
            -j,
            ((a0s - amax) * inv_j).max(0.0),
            hold.max(0.0),
            amax * inv_j,
        )
    };
    // Integrate in the mirrored frame (s = ±1 flips velocity, acceleration and distance).
    let mut p = t1 * (v0s + t1 * (0.5 * a0s + t1 * (ja * (1.0 / 6.0))));
    let mut v = v0s + t1 * (a0s + t1 * 0.5 * ja);
    let a = a0s + t1 * ja;
    p += th * (v + th * 0.5 * a);
    v += a * th;
    p += t3 * (v + t3 * (0.5 * a - t3 * (j * (1.0 / 6.0))));
    (s * p, t1 + th + t3)
}

/// Distance and duration of phases A and C through peak `vp` (see [`through`]).
#[inline(always)]
pub(crate) fn through_pt(start: Kin, vp: f64, amax: f64, j: f64) -> (f64, f64) {
    let inv_j = 1.0 / j;
    let (pa, ta) = velocity_change_pt(start.v, start.a, vp, amax, j, inv_j);
    // Phase C from (vp, 0) to rest is symmetric: its mean velocity is vp / 2.
    let avp = abs(vp);
    let tc = if avp * j <= amax * amax {
        2.0 * sqrt(avp * inv_j)
    } else {
        avp / amax + amax * inv_j
    };
    (pa + 0.5 * vp * tc, ta + tc)
}

/// Distance and duration of the dip profile (see [`via_dip`]), without building segments.
#[inline(always)]
pub(crate) fn via_dip_pt(start: Kin, dip: f64, amax: f64, j: f64) -> (f64, f64) {
    let inv_j = 1.0 / j;
    let jr = if dip >= start.a { j } else { -j };
    let t1 = abs(dip - start.a) * inv_j;
    let p1 = t1 * (start.v + t1 * (0.5 * start.a + t1 * (jr * (1.0 / 6.0))));
    let v1 = start.v + t1 * (start.a + t1 * 0.5 * jr);
    let (p2, t2) = velocity_change_pt(v1, dip, 0.0, amax, j, inv_j);
    (p1 + p2, t1 + t2)
}

/// A planned profile: start state (relative to the target), seven segments, total duration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Profile {
    pub(crate) start: Kin,
    pub(crate) segs: [Seg; 7],
    /// Duration (s); `f64::INFINITY` when the target cannot be caught (it runs away faster than
    /// the velocity limit): the profile then cruises at the bound for ever.
    pub duration: f64,
}

impl Profile {
    /// The state at time `t` after the start (relative frame); past the end, the target (0, 0, 0).
    pub fn at(&self, t: f64) -> Kin {
        if t >= self.duration {
            return Kin::default();
        }
        let mut k = self.start;
        let mut left = t;
        for s in &self.segs {
            if left <= s.dur {
                return advance(k, s.jerk, left);
            }
            k = advance(k, s.jerk, s.dur);
            left -= s.dur;
        }
        k
    }

    /// Largest |velocity| and |acceleration| over the whole profile (exact: at segment ends and
    /// where the acceleration crosses zero inside a segment).
    pub fn extremes(&self) -> (f64, f64) {
        let mut k = self.start;
        let (mut vm, mut am) = (abs(k.v), abs(k.a));
        for s in &self.segs {
            if s.dur <= 0.0 {
                continue;
            }
            if s.jerk != 0.0 {
                let tz = -k.a / s.jerk;
                if tz > 0.0 && tz < s.dur {
                    vm = vm.max(abs(advance(k, s.jerk, tz).v));
                }
            }
            k = advance(k, s.jerk, s.dur.min(1e6));
            vm = vm.max(abs(k.v));
            am = am.max(abs(k.a));
        }
        (vm, am)
    }
}

/// Limits of one joint (symmetric).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Velocity (rad/s).
    pub vmax: f64,
    /// Acceleration (rad/s²).
    pub amax: f64,
    /// Jerk (rad/s³).
    pub jmax: f64,
}

/// Points per piece of the `vp` axis at which `S` is sampled for sign changes.
const SAMPLES_PER_PIECE: usize = 2;
/// Most pieces: the breakpoints below plus the two bounds.
const MAX_BREAKS: usize = 10;

/// The time-optimal profile from `start` (relative to the target, which is at rest at 0) with
/// cruise velocities within `[vlo, vhi]` (the joint's limits shifted by the target's velocity).
pub fn plan(start: Kin, vlo: f64, vhi: f64, amax: f64, j: f64) -> Profile {
    let d = -start.p;
    let f = |vp: f64| through_pt(start, vp, amax, j).0 - d;

    // Breakpoints of the closed forms, clamped to the cruise range.
    let vz = start.v + start.a * abs(start.a) / (2.0 * j);
    let hold_a = (amax * amax - 0.5 * start.a * start.a) / j;
    let hold_c = amax * amax / j;
    let mut br = [0.0; MAX_BREAKS];
    let raw = [
        vlo,
        vhi,
        vz,
        start.v + hold_a,
        start.v - hold_a,
        0.0,
        hold_c,
        -hold_c,
    ];
    let mut n = 0;
    for v in raw {
        br[n] = v.clamp(vlo, vhi);
        n += 1;
    }
    let br = &mut br[..n];
    br.sort_unstable_by(f64::total_cmp);

    let mut best: Option<(f64, f64)> = None; // (duration, vp)
    let consider = |best: &mut Option<(f64, f64)>, vp: f64| {
        let t = through_pt(start, vp, amax, j).1;
        if best.is_none_or(|(bt, _)| t < bt) {
            *best = Some((t, vp));
        }
    };
    let f_lo = f(br[0]); // S(vlo) − d: reused for the cruise below
    if f_lo == 0.0 {
        consider(&mut best, br[0]);
    }
    let mut last = (br[0], f_lo);
    for w in 0..n - 1 {
        if br[w + 1] > br[w] {
            last = scan(&f, last, br[w + 1], SAMPLES_PER_PIECE, &mut |v| {
                consider(&mut best, v)
            });
        }
    }
    let f_hi = last.1;
    // The dip family, over the whole acceleration range. Its profiles never turn the velocity
    // round, so they can only win where the best peak-velocity root does not either: its peak
    // lies between the velocity reached by ramping the acceleration to zero and the target's.
    let g = |dip: f64| via_dip_pt(start, dip, amax, j).0 - d;
    let mut best_dip: Option<(f64, f64)> = None;
    let monotone = best.is_none_or(|(_, vp)| vp >= vz.min(0.0) && vp <= vz.max(0.0));
    if monotone {
        let mut consider_dip = |dip: f64| {
            let (segs, _, t) = via_dip(start, dip, amax, j);
            let within = dip_within(start, &segs, vlo, vhi);
            if within && best_dip.is_none_or(|(bt, _)| t < bt) {
                best_dip = Some((t, dip));
            }
        };
        // The dip lies between the start's acceleration (the direct change) and zero (a pause
        // at zero acceleration, which the peak-velocity family already covers).
        const DIP_SAMPLES: usize = 4;
        let (lo, hi) = (start.a.min(0.0), start.a.max(0.0));
        if hi > lo {
            scan(&g, (lo, g(lo)), hi, DIP_SAMPLES, &mut consider_dip);
        }
    }
    // Safety net: nothing found although the target can be reached (a piece held two roots
    // between its samples): scan densely. Rare; costs time, never correctness.
    if best.is_none() && best_dip.is_none() && vlo < 0.0 && vhi > 0.0 && f_lo * f_hi > 0.0 {
        const DENSE: usize = 48;
        scan(&f, (vlo, f_lo), vhi, DENSE, &mut |v| consider(&mut best, v));
    }
    // Cruise at a bound when even the fastest peak falls short.
    // S(bound) − d is known from the scan; only a bound the target lies beyond is evaluated.
    let mut cruise: Option<(f64, f64, f64)> = None; // (duration, vp, cruise time)
    for (vb, fb) in [(vhi, f_hi), (vlo, f_lo)] {
        let tc = -fb / vb;
        if vb == 0.0 || tc <= 0.0 {
            continue;
        }
        let t = through_pt(start, vb, amax, j).1;
        if cruise.is_none_or(|(ct, _, _)| t + tc < ct) {
            cruise = Some((t + tc, vb, tc));
        }
    }
    let (vp, tc, t_peak) = match (best, cruise) {
        (Some((t, vp)), Some((ct, cv, tc))) => {
            if ct < t {
                (cv, tc, ct)
            } else {
                (vp, 0.0, t)
            }
        }
        (Some((t, vp)), None) => (vp, 0.0, t),
        (None, Some((ct, cv, tc))) => (cv, tc, ct),
        // The target runs away faster than the limit allows: chase at the bound for ever (the
        // decelerating phase C never begins).
        (None, None) => {
            let vb = if d >= 0.0 { vhi } else { vlo };
            let mut p = peak_profile(start, vb, f64::INFINITY, amax, j);
            p.segs[4..].fill(Seg::default());
            return p;
        }
    };
    if let Some((t_dip, dip)) = best_dip
        && t_dip < t_peak
    {
        let (segs, _, t) = via_dip(start, dip, amax, j);
        return Profile {
            start,
            segs: [
                segs[0],
                segs[1],
                segs[2],
                segs[3],
                Seg::default(),
                Seg::default(),
                Seg::default(),
            ],
            duration: t,
        };
    }
    peak_profile(start, vp, tc, amax, j)
}

/// The profile through peak `vp` with a cruise of `tc` seconds there (∞: chase for ever).
fn peak_profile(start: Kin, vp: f64, tc: f64, amax: f64, j: f64) -> Profile {
    let (segs, _, t) = through(start, vp, amax, j);
    Profile {
        start,
        segs: [
            segs[0],
            segs[1],
            segs[2],
            Seg { jerk: 0.0, dur: tc },
            segs[3],
            segs[4],
            segs[5],
        ],
        duration: t + tc,
    }
}

/// A profile of exactly `duration` (longer than the time-optimal one) from `start` to the target:
/// a lower peak velocity held for longer. `None` when the peak-velocity family has none (the
/// joint then runs on its own time-optimal profile).
pub fn stretch(
    start: Kin,
    duration: f64,
    vlo: f64,
    vhi: f64,
    amax: f64,
    j: f64,
) -> Option<Profile> {
    let d = -start.p;
    // Distance covered with peak vp, cruising for whatever time is left, minus the distance due.
    let h = |vp: f64| {
        let (s, t) = through_pt(start, vp, amax, j);
        s + vp * (duration - t) - d
    };
    let side = if d >= 0.0 { vhi } else { vlo };
    if side == 0.0 {
        return None;
    }
    // From the bound toward zero the profile slows down; look for where it fits exactly. The
    // joint's own velocity is a grid point too (the closed forms change there).
    const STEPS: usize = 8;
    let mut grid = [0.0; STEPS + 1];
    for (s, g) in grid.iter_mut().enumerate().take(STEPS) {
        *g = side * (1.0 - s as f64 / STEPS as f64);
    }
    grid[STEPS] = if start.v * side > 0.0 && abs(start.v) < abs(side) {
        start.v
    } else {
        side * 0.5 / STEPS as f64
    };
    grid.sort_unstable_by(|a, b| abs(*b).total_cmp(&abs(*a)));
    let mut prev_v = grid[0];
    let mut prev_h = h(prev_v);
    for &v in grid[1..].iter().chain(core::iter::once(&(side * 1e-9))) {
        let hv = h(v);
        if prev_h * hv <= 0.0 {
            let vp = if hv == 0.0 {
                v
            } else {
                illinois(&h, prev_v, prev_h, v, hv)
            };
            let tc = duration - through_pt(start, vp, amax, j).1;
            if tc >= 0.0 {
                return Some(peak_profile(start, vp, tc, amax, j));
            }
            // A root whose cruise would be negative: not a profile; keep looking.
        }
        prev_v = v;
        prev_h = hv;
    }
    None
}

/// Walks `f` from `(x0, f(x0))` to `x1` in `steps` equal steps, handing `root` every sampled
/// zero and every sign change refined to a root; returns the last sample.
fn scan(
    f: &impl Fn(f64) -> f64,
    (x0, f0): (f64, f64),
    x1: f64,
    steps: usize,
    root: &mut impl FnMut(f64),
) -> (f64, f64) {
    let (mut px, mut pf) = (x0, f0);
    for s in 1..=steps {
        let x = x0 + (x1 - x0) * s as f64 / steps as f64;
        let fx = f(x);
        if fx == 0.0 {
            root(x);
        } else if pf * fx < 0.0 {
            root(illinois(f, px, pf, x, fx));
        }
        (px, pf) = (x, fx);
    }
    (px, pf)
}

/// `true` when a dip profile keeps the velocity within `[vlo, vhi]` (it is monotone after the
/// first ramp, so the first ramp's extreme and its end are what can leave the range).
fn dip_within(start: Kin, segs: &[Seg; 4], vlo: f64, vhi: f64) -> bool {
    let mut k = start;
    for s in segs {
        if s.jerk != 0.0 {
            let tz = -k.a / s.jerk;
            if tz > 0.0 && tz < s.dur {
                let v = advance(k, s.jerk, tz).v;
                if v < vlo || v > vhi {
                    return false;
                }
            }
        }
        k = advance(k, s.jerk, s.dur);
        if k.v < vlo - 1e-12 || k.v > vhi + 1e-12 {
            return false;
        }
    }
    true
}

/// A root of `f` in `[a, b]` where `f(a)` and `f(b)` differ in sign (regula falsi with the
/// Anderson–Björck modification: superlinear, never leaves the bracket).
fn illinois(f: &impl Fn(f64) -> f64, mut a: f64, mut fa: f64, mut b: f64, mut fb: f64) -> f64 {
    for _ in 0..80 {
        let mut c = b - fb * (b - a) / (fb - fa);
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let fc = f(c);
        // 1e-12 rad of distance left over is far below anything a joint resolves (and the
        // streamed loop re-plans from the exact state every cycle).
        if abs(fc) <= 1e-12 {
            return c;
        }
        if fc * fb < 0.0 {
            a = b;
            fa = fb;
        } else {
            // Anderson–Björck: scale the retained end's value so the next secant lands across
            // the root (halving, as Illinois does, when the ratio says nothing useful).
            let m = 1.0 - fc / fb;
            fa *= if m > 0.0 { m } else { 0.5 };
        }
        b = c;
        fb = fc;
        if abs(b - a) <= 1e-13 * (1.0 + abs(b)) {
            break;
        }
    }
    if abs(fa) < abs(fb) { a } else { b }
}
