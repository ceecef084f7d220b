use super::*;
use crate::rng::SplitMix64;

fn limits(rng: &mut SplitMix64) -> Limits {
    Limits {
        vmax: rng.range(0.5, 3.0),
        amax: rng.range(0.5, 6.0),
        jmax: rng.range(2.0, 40.0),
    }
}

#[test]
fn rest_to_rest_ends_on_target_within_limits() {
    let mut rng = SplitMix64::new(1);
    for _ in 0..2000 {
        let l = limits(&mut rng);
        let start = Kin {
            p: rng.range(-3.0, 3.0),
            v: 0.0,
            a: 0.0,
        };
        let prof = plan(start, -l.vmax, l.vmax, l.amax, l.jmax);
        assert!(prof.duration.is_finite());
        let end = prof.at(prof.duration - 1e-12);
        assert!(
            end.p.abs() < 1e-9 && end.v.abs() < 1e-9 && end.a.abs() < 1e-8,
            "{end:?}"
        );
        let (vm, am) = prof.extremes();
        assert!(vm <= l.vmax * (1.0 + 1e-12) && am <= l.amax * (1.0 + 1e-12));
    }
}

#[test]
fn moving_starts_end_on_target_within_limits() {
    let mut rng = SplitMix64::new(2);
    let mut n = 0;
    while n < 5000 {
        let l = limits(&mut rng);
        let start = Kin {
            p: rng.range(-3.0, 3.0),
            v: rng.range(-l.vmax, l.vmax),
            a: rng.range(-l.amax, l.amax),
        };
        // Only states from which the velocity limit can still be kept.
        let vz = start.v + start.a * start.a.abs() / (2.0 * l.jmax);
        if vz.abs() > l.vmax {
            continue;
        }
        n += 1;
        let prof = plan(start, -l.vmax, l.vmax, l.amax, l.jmax);
        let mut k = prof.start;
        let mut t = 0.0;
        for s in &prof.segs {
            k = profile::advance(k, s.jerk, s.dur);
            t += s.dur;
        }
        assert!((t - prof.duration).abs() < 1e-9);
        assert!(
            k.p.abs() < 1e-9 && k.v.abs() < 1e-9 && k.a.abs() < 1e-8,
            "{start:?} {l:?} -> {k:?}"
        );
        let (vm, am) = prof.extremes();
        assert!(
            vm <= l.vmax * (1.0 + 1e-9),
            "v {vm} > {}: {start:?}",
            l.vmax
        );
        assert!(am <= l.amax * (1.0 + 1e-9), "a {am} > {}", l.amax);
    }
}

#[test]
fn streaming_settles_exactly_and_allocates_nothing_is_tested_elsewhere() {
    // Streaming a fixed target: the limiter settles on it exactly and stays.
    let l = Limits {
        vmax: 1.0,
        amax: 2.0,
        jmax: 10.0,
    };
    let mut lim = JerkLimiter::new([l; 2], [Kin::default(); 2], 0.002).unwrap();
    let target = [
        JointTarget { p: 1.0, v: 0.0 },
        JointTarget { p: -0.3, v: 0.0 },
    ];
    let planned = lim.plan(&target).map(|p| p.duration);
    let cycles = (planned[0].max(planned[1]) / 0.002).ceil() as usize;
    for _ in 0..cycles + 1 {
        lim.update(&target);
    }
    assert_eq!(
        lim.state()[0],
        Kin {
            p: 1.0,
            v: 0.0,
            a: 0.0
        }
    );
    assert_eq!(
        lim.state()[1],
        Kin {
            p: -0.3,
            v: 0.0,
            a: 0.0
        }
    );
}

#[test]
fn a_moving_target_is_intercepted_and_followed() {
    let l = Limits {
        vmax: 1.0,
        amax: 2.0,
        jmax: 10.0,
    };
    let mut lim = JerkLimiter::new([l], [Kin::default()], 0.002).unwrap();
    let vt = 0.4;
    let mut pt = 0.5;
    let mut last_err = f64::MAX;
    for cycle in 0..3000 {
        let s = *lim.update(&[JointTarget { p: pt, v: vt }]);
        pt += vt * 0.002;
        assert!(s[0].v.abs() <= l.vmax + 1e-12 && s[0].a.abs() <= l.amax + 1e-12);
        if cycle > 2000 {
            assert!((s[0].p - pt).abs() < 1e-9, "following");
            assert!((s[0].v - vt).abs() < 1e-9);
        }
        last_err = (s[0].p - pt).abs();
    }
    assert!(last_err < 1e-9);
}

#[test]
fn a_target_faster_than_the_limit_is_chased_at_the_limit() {
    let l = Limits {
        vmax: 0.5,
        amax: 2.0,
        jmax: 10.0,
    };
    let mut lim = JerkLimiter::new([l], [Kin::default()], 0.002).unwrap();
    let mut pt = 0.1;
    for _ in 0..2000 {
        let s = lim.update(&[JointTarget { p: pt, v: 1.0 }])[0];
        pt += 0.002;
        assert!(s.v <= l.vmax + 1e-12 && s.a.abs() <= l.amax + 1e-12 && s.v.is_finite());
    }
    assert!((lim.state()[0].v - l.vmax).abs() < 1e-9);
}

#[test]
fn bad_limits_are_refused() {
    let good = Limits {
        vmax: 1.0,
        amax: 1.0,
        jmax: 1.0,
    };
    let bad = Limits {
        amax: f64::NAN,
        ..good
    };
    assert_eq!(
        JerkLimiter::new([good, bad], [Kin::default(); 2], 0.002).err(),
        Some(LimiterError::BadLimit { joint: 1 })
    );
    assert_eq!(
        JerkLimiter::new([good], [Kin::default()], 0.0).err(),
        Some(LimiterError::BadCycle)
    );
}

#[test]
fn stretched_profiles_take_exactly_the_time_asked_and_stay_within_limits() {
    let mut rng = SplitMix64::new(9);
    let (mut asked, mut found) = (0, 0);
    while asked < 5000 {
        let l = limits(&mut rng);
        let start = Kin {
            p: rng.range(-3.0, 3.0),
            v: rng.range(-l.vmax, l.vmax) * 0.3,
            a: 0.0,
        };
        let opt = plan(start, -l.vmax, l.vmax, l.amax, l.jmax);
        let want = opt.duration * rng.range(1.01, 3.0);
        asked += 1;
        let Some(p) = stretch(start, want, -l.vmax, l.vmax, l.amax, l.jmax) else {
            continue;
        };
        found += 1;
        assert!((p.duration - want).abs() < 1e-9);
        let end = p.at(p.duration - 1e-13);
        assert!(end.p.abs() < 1e-8 && end.v.abs() < 1e-8, "{end:?}");
        let (vm, am) = p.extremes();
        assert!(vm <= l.vmax * (1.0 + 1e-9) && am <= l.amax * (1.0 + 1e-9));
    }
    assert!(found * 10 > asked * 9, "{found} of {asked} stretched");
}

#[test]
fn synchronised_joints_arrive_together() {
    let mut rng = SplitMix64::new(13);
    for _ in 0..50 {
        let l: [Limits; 6] = core::array::from_fn(|_| limits(&mut rng));
        let target: [JointTarget; 6] = core::array::from_fn(|_| JointTarget {
            p: rng.range(-2.0, 2.0),
            v: 0.0,
        });
        let mut lim = JerkLimiter::new(l, [Kin::default(); 6], 0.002)
            .unwrap()
            .with_sync(true);
        let d = lim.plan(&target).map(|p| p.duration);
        let slowest = d.iter().copied().fold(0.0, f64::max);
        for di in d {
            assert!((di - slowest).abs() < 1e-9, "{d:?}");
        }
        // Streamed, every joint reaches its target in the same cycle.
        let mut arrived = [usize::MAX; 6];
        for cycle in 0..20_000 {
            let s = *lim.update(&target);
            for i in 0..6 {
                if arrived[i] == usize::MAX && s[i].p == target[i].p && s[i].v == 0.0 {
                    arrived[i] = cycle;
                }
                assert!(s[i].v.abs() <= l[i].vmax * (1.0 + 1e-9));
                assert!(s[i].a.abs() <= l[i].amax * (1.0 + 1e-9));
            }
            if arrived.iter().all(|&a| a != usize::MAX) {
                break;
            }
        }
        let (lo, hi) = (arrived.iter().min().unwrap(), arrived.iter().max().unwrap());
        assert!(hi - lo <= 1, "arrivals {arrived:?}");
    }
}

#[test]
fn the_lean_evaluator_agrees_with_the_segment_builder() {
    let mut rng = SplitMix64::new(21);
    for _ in 0..100_000 {
        let l = limits(&mut rng);
        let start = Kin {
            p: 0.0,
            v: rng.range(-l.vmax, l.vmax),
            a: rng.range(-l.amax, l.amax) * 1.2,
        };
        let vp = rng.range(-l.vmax, l.vmax);
        let (_, s, t) = profile::through(start, vp, l.amax, l.jmax);
        let (s2, t2) = profile::through_pt(start, vp, l.amax, l.jmax);
        assert!((s - s2).abs() <= 1e-12 * (1.0 + s.abs()), "{s} vs {s2}");
        assert!((t - t2).abs() <= 1e-12 * (1.0 + t), "{t} vs {t2}");
        let dip = rng.range(-l.amax, l.amax);
        let (_, s, t) = profile::via_dip(start, dip, l.amax, l.jmax);
        let (s2, t2) = profile::via_dip_pt(start, dip, l.amax, l.jmax);
        assert!((s - s2).abs() <= 1e-12 * (1.0 + s.abs()), "{s} vs {s2}");
        assert!((t - t2).abs() <= 1e-12 * (1.0 + t), "{t} vs {t2}");
    }
}
