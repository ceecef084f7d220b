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
//! the Illinois method, and keeps the fastest root — or cruises at a velocity bound when the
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
        p: k.p + t * (k.v + t * (0.5 * k.a + t * (j / 6.0))),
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
    let segs = if a0 <= amax {
        let peak = sqrt((j * dv + 0.5 * a0 * a0).max(0.0));
        if peak <= amax {
            [(j, (peak - a0) / j), (0.0, 0.0), (-j, peak / j)]
        } else {
            let hold = (dv - (2.0 * amax * amax - a0 * a0) / (2.0 * j)) / amax;
            [(j, (amax - a0) / j), (0.0, hold.max(0.0)), (-j, amax / j)]
        }
    } else {
        // Starting above the acceleration limit: come down to it first.
        let hold = (dv - a0 * a0 / (2.0 * j)) / amax;
        [(-j, (a0 - amax) / j), (0.0, hold.max(0.0)), (-j, amax / j)]
    };
    segs.map(|(jerk, dur)| Seg {
        jerk: s * jerk,
        dur: dur.max(0.0),
    })
}

/// Phases A and C through peak velocity `vp` (no cruise): segments, distance covered, duration.
#[inline]
fn through(start: Kin, vp: f64, amax: f64, j: f64) -> ([Seg; 6], f64, f64) {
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
fn via_dip(start: Kin, dip: f64, amax: f64, j: f64) -> ([Seg; 4], f64, f64) {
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
const SAMPLES_PER_PIECE: usize = 3;
/// Most pieces: the breakpoints below plus the two bounds.
const MAX_BREAKS: usize = 10;

/// The time-optimal profile from `start` (relative to the target, which is at rest at 0) with
/// cruise velocities within `[vlo, vhi]` (the joint's limits shifted by the target's velocity).
pub fn plan(start: Kin, vlo: f64, vhi: f64, amax: f64, j: f64) -> Profile {
    let d = -start.p;
    let f = |vp: f64| through(start, vp, amax, j).1 - d;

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
    let mut consider = |vp: f64| {
        let (_, _, t) = through(start, vp, amax, j);
        if best.is_none_or(|(bt, _)| t < bt) {
            best = Some((t, vp));
        }
    };
    let mut prev_v = br[0];
    let mut prev_f = f(prev_v);
    if prev_f == 0.0 {
        consider(prev_v);
    }
    for w in 0..n - 1 {
        let (lo, hi) = (br[w], br[w + 1]);
        if hi - lo <= 0.0 {
            continue;
        }
        for s in 1..=SAMPLES_PER_PIECE {
            let v = lo + (hi - lo) * s as f64 / SAMPLES_PER_PIECE as f64;
            let fv = f(v);
            if fv == 0.0 {
                consider(v);
            } else if prev_f * fv < 0.0 {
                consider(illinois(&f, prev_v, prev_f, v, fv));
            }
            prev_v = v;
            prev_f = fv;
        }
    }
    // The dip family, over the whole acceleration range.
    let g = |dip: f64| via_dip(start, dip, amax, j).1 - d;
    let mut best_dip: Option<(f64, f64)> = None;
    {
        let mut consider_dip = |dip: f64| {
            let (segs, _, t) = via_dip(start, dip, amax, j);
            let within = dip_within(start, &segs, vlo, vhi);
            if within && best_dip.is_none_or(|(bt, _)| t < bt) {
                best_dip = Some((t, dip));
            }
        };
        const DIP_SAMPLES: usize = 8;
        let mut prev_x = -amax;
        let mut prev_g = g(prev_x);
        for s in 1..=DIP_SAMPLES {
            let x = -amax + 2.0 * amax * s as f64 / DIP_SAMPLES as f64;
            let gx = g(x);
            if gx == 0.0 {
                consider_dip(x);
            } else if prev_g * gx < 0.0 {
                consider_dip(illinois(&g, prev_x, prev_g, x, gx));
            }
            prev_x = x;
            prev_g = gx;
        }
    }
    // Cruise at a bound when even the fastest peak falls short.
    let mut cruise: Option<(f64, f64, f64)> = None; // (duration, vp, cruise time)
    for vb in [vhi, vlo] {
        if vb == 0.0 {
            continue;
        }
        let (_, s, t) = through(start, vb, amax, j);
        let tc = (d - s) / vb;
        if tc > 0.0 && cruise.is_none_or(|(ct, _, _)| t + tc < ct) {
            cruise = Some((t + tc, vb, tc));
        }
    }
    let (vp, tc) = match (best, cruise) {
        (Some((t, vp)), Some((ct, cv, tc))) => {
            if ct < t {
                (cv, tc)
            } else {
                (vp, 0.0)
            }
        }
        (Some((_, vp)), None) => (vp, 0.0),
        (None, Some((_, cv, tc))) => (cv, tc),
        // The target runs away faster than the limit allows: chase at the bound for ever.
        (None, None) => {
            let vb = if d >= 0.0 { vhi } else { vlo };
            let (segs, _, _) = through(start, vb, amax, j);
            return Profile {
                start,
                segs: [
                    segs[0],
                    segs[1],
                    segs[2],
                    Seg {
                        jerk: 0.0,
                        dur: f64::INFINITY,
                    },
                    Seg::default(),
                    Seg::default(),
                    Seg::default(),
                ],
                duration: f64::INFINITY,
            };
        }
    };
    let t_peak = through(start, vp, amax, j).2 + tc;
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

/// A root of `f` in `[a, b]` where `f(a)` and `f(b)` differ in sign (Illinois regula falsi:
/// superlinear, never leaves the bracket).
fn illinois(f: &impl Fn(f64) -> f64, mut a: f64, mut fa: f64, mut b: f64, mut fb: f64) -> f64 {
    for _ in 0..80 {
        let mut c = b - fb * (b - a) / (fb - fa);
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let fc = f(c);
        if fc == 0.0 {
            return c;
        }
        if fc * fb < 0.0 {
            a = b;
            fa = fb;
        } else {
            fa *= 0.5; // the retained end's value is halved: no one-sided stagnation
        }
        b = c;
        fb = fc;
        if abs(b - a) <= 4.0 * f64::EPSILON * (1.0 + abs(b)) {
            break;
        }
    }
    if abs(fa) < abs(fb) { a } else { b }
}
