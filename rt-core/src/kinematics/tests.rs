use core::f64::consts::PI;

use super::planar::{ArmMount, ToolOffset};
use super::*;
use crate::Pose2;
use crate::rng::SplitMix64;

fn random_q(rng: &mut SplitMix64) -> Joints {
    core::array::from_fn(|_| rng.range(-PI, PI))
}

/// Distance of `q` from every singular set, in the measures of [`SingularityMargins`].
fn clear_of_singularities(dh: &DhParams, q: &Joints, margin: f64) -> bool {
    let t = dh.forward(q);
    let p5 = t.pos - t.rot.column(2) * dh.d6;
    let r2 = p5.x * p5.x + p5.y * p5.y;
    r2 > dh.d4 * dh.d4
        && (r2 - dh.d4 * dh.d4).sqrt() > margin
        && q[4].sin().abs() > margin
        && q[2].sin().abs() > margin
}

fn angle_diff(a: f64, b: f64) -> f64 {
    wrap_angle(a - b).abs()
}

#[test]
fn fk_matches_known_home_poses() {
    // All joints zero: the arm lies stretched along −x of the base, flange pointing along −y...
    // For UR's DH, q = 0 puts the flange at (a2 + a3, −(d4 + d6), d1 − d5).
    for model in [UrModel::Ur3, UrModel::Ur3e] {
        let dh = model.dh();
        let t = dh.forward(&[0.0; 6]);
        let want = Vector3::new(dh.a2 + dh.a3, -(dh.d4 + dh.d6), dh.d1 - dh.d5);
        assert!((t.pos - want).amax() < 1e-15, "{model:?}: {:?}", t.pos);
        // Rotation stays orthonormal for any joints.
        let mut rng = SplitMix64::new(3);
        for _ in 0..100 {
            let r = dh.forward(&random_q(&mut rng)).rot;
            assert!((r * r.transpose() - Matrix3::identity()).amax() < 1e-14);
            assert!((r.determinant() - 1.0).abs() < 1e-14);
        }
    }
}

#[test]
fn fk_ik_round_trip_over_100k_seeded_configurations() {
    let margins = SingularityMargins::default();
    for model in [UrModel::Ur3, UrModel::Ur3e] {
        let dh = model.dh();
        let mut rng = SplitMix64::new(0xC0FFEE ^ model as u64);
        let (mut tested, mut worst_q, mut worst_p, mut worst_r) = (0, 0.0f64, 0.0f64, 0.0f64);
        while tested < 100_000 {
            let q = random_q(&mut rng);
            if !clear_of_singularities(&dh, &q, 0.05) {
                continue;
            }
            tested += 1;
            let t = dh.forward(&q);
            let all = dh.inverse_all(&t, &margins);
            // The original joints are one of the eight branches.
            let mut found = false;
            for (i, sol) in all.q.iter().enumerate() {
                if all.status[i].is_err() {
                    continue;
                }
                let back = dh.forward(sol);
                let (dp, dr) = back.distance(&t);
                worst_p = worst_p.max(dp);
                worst_r = worst_r.max(dr);
                let e = (0..6).map(|j| angle_diff(sol[j], q[j])).fold(0.0, f64::max);
                if e < 1e-6 {
                    found = true;
                    worst_q = worst_q.max(e);
                }
            }
            assert!(found, "{model:?}: q = {q:?} not among the branches {all:?}");
            // The nearest branch to q itself is q.
            let near = dh.inverse_nearest(&t, &q, &margins).unwrap();
            for j in 0..6 {
                assert!(
                    (near[j] - q[j]).abs() < 1e-9,
                    "{model:?} joint {j}: {near:?} vs {q:?}"
                );
            }
        }
        assert!(worst_q <= 1e-9, "{model:?}: joint error {worst_q:e}");
        assert!(worst_p <= 1e-9, "{model:?}: position error {worst_p:e}");
        assert!(worst_r <= 1e-9, "{model:?}: rotation error {worst_r:e}");
    }
}

#[test]
fn singular_configurations_give_the_typed_error_never_nan() {
    let dh = UrModel::Ur3e.dh();
    let m = SingularityMargins::default();
    let base = [0.3, -1.2, 1.4, -1.7, -1.2, 0.4];
    // Wrist: q5 = 0 (and nearly).
    for q5 in [0.0, 1e-4, PI, PI - 1e-3] {
        let mut q = base;
        q[4] = q5;
        let t = dh.forward(&q);
        assert_eq!(
            dh.inverse_nearest(&t, &q, &m),
            Err(IkError::WristSingular),
            "q5 = {q5}"
        );
    }
    // Elbow: q3 = 0 (stretched) and nearly.
    for q3 in [0.0, 1e-3] {
        let mut q = base;
        q[2] = q3;
        let t = dh.forward(&q);
        assert_eq!(
            dh.inverse_nearest(&t, &q, &m),
            Err(IkError::ElbowSingular),
            "q3 = {q3}"
        );
    }
    // Shoulder: find joints that put the wrist centre on the singular cylinder, by bisection on q2.
    let margin_of = |q: &Joints| {
        let t = dh.forward(q);
        let p5 = t.pos - t.rot.column(2) * dh.d6;
        (p5.x * p5.x + p5.y * p5.y - dh.d4 * dh.d4).max(0.0).sqrt()
    };
    let mut q = [0.0, -PI / 2.0, 0.6, -1.0, 1.2, 0.0];
    let (mut lo, mut hi) = (-PI / 2.0 - 0.8, -PI / 2.0 + 0.8);
    let signed = |q2: f64| {
        let mut q = q;
        q[1] = q2;
        let t = dh.forward(&q);
        let p5 = t.pos - t.rot.column(2) * dh.d6;
        // Signed in-plane offset of the wrist centre from joint 1's axis, across the arm plane.
        let z1 = Vector3::new(q[0].sin(), -q[0].cos(), 0.0);
        let inplane = p5 - z1 * p5.dot(&z1);
        inplane.x * q[0].cos() + inplane.y * q[0].sin()
    };
    assert!(signed(lo).signum() != signed(hi).signum());
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if signed(mid).signum() == signed(lo).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    q[1] = lo;
    assert!(margin_of(&q) < 1e-6);
    let t = dh.forward(&q);
    assert_eq!(
        dh.inverse_nearest(&t, &q, &m),
        Err(IkError::ShoulderSingular)
    );

    // Out of reach, and non-finite input.
    let far = Transform {
        pos: Vector3::new(2.0, 0.0, 0.2),
        ..Transform::IDENTITY
    };
    assert_eq!(
        dh.inverse_nearest(&far, &base, &m),
        Err(IkError::Unreachable)
    );
    let nan = Transform {
        pos: Vector3::new(f64::NAN, 0.0, 0.2),
        ..Transform::IDENTITY
    };
    assert_eq!(dh.inverse_nearest(&nan, &base, &m), Err(IkError::NotFinite));
    // Whatever the pose, no branch holds NaN.
    let mut rng = SplitMix64::new(11);
    for _ in 0..10_000 {
        let t = Transform {
            pos: Vector3::new(
                rng.range(-0.6, 0.6),
                rng.range(-0.6, 0.6),
                rng.range(-0.3, 0.7),
            ),
            rot: rotation_from_vector(Vector3::new(
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
            )),
        };
        let all = dh.inverse_all(&t, &m);
        assert!(all.q.iter().flatten().all(|v| v.is_finite()));
    }
}

#[test]
fn nearest_branch_follows_the_current_joints_across_turns() {
    let dh = UrModel::Ur3.dh();
    let m = SingularityMargins::default();
    let q = [0.4, -1.0, 1.2, -1.8, -1.5, 0.7];
    let t = dh.forward(&q);
    // The same pose, reached from a current state one turn further on joint 6 and joint 1.
    let mut current = q;
    current[5] -= 2.0 * PI; // still within UR's ±2π
    current[0] -= 2.0 * PI;
    let near = dh.inverse_nearest(&t, &current, &m).unwrap();
    assert!((near[5] - current[5]).abs() < 1e-9 && (near[0] - current[0]).abs() < 1e-9);
}

#[test]
fn rotation_vectors_round_trip_including_near_pi() {
    let mut rng = SplitMix64::new(5);
    for i in 0..20_000 {
        let angle = match i % 4 {
            0 => rng.range(0.0, 1e-7),
            1 => PI - rng.range(0.0, 1e-7),
            _ => rng.range(0.0, PI),
        };
        let axis = Vector3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        if axis.norm() < 0.1 {
            continue;
        }
        let v = axis.normalize() * angle;
        let r = rotation_from_vector(v);
        let back = rotation_to_vector(&r);
        let r2 = rotation_from_vector(back);
        assert!((r - r2).amax() < 1e-9, "angle {angle}: {v:?} -> {back:?}");
    }
}

#[test]
fn planar_pose_maps_to_a_flange_target_and_back() {
    let dh = UrModel::Ur3e.dh();
    let mount = ArmMount {
        base: Pose2::new(0.40, -0.42, 0.0),
    };
    let offset = ToolOffset {
        pos: [0.0, 0.0, 0.15],
        yaw: 0.0,
    };
    let m = SingularityMargins::default();
    let home = [0.0, -1.9, -1.6, -1.2, 1.57, 0.0];
    let mut rng = SplitMix64::new(17);
    let mut solved = 0;
    for _ in 0..2000 {
        let pose = Pose2::new(
            rng.range(0.1, 0.6),
            rng.range(-0.2, 0.05),
            rng.range(-PI, PI),
        );
        let height = rng.range(0.02, 0.1);
        let flange = mount.flange_target(&offset, &pose, height);
        let Ok(q) = dh.inverse_nearest(&flange, &home, &m) else {
            continue;
        };
        solved += 1;
        let tcp = mount.tcp_from_flange(&offset, &dh.forward(&q));
        let (back, h) = ArmMount::planar(&tcp);
        assert!((back.x - pose.x).abs() < 1e-9 && (back.y - pose.y).abs() < 1e-9);
        assert!(angle_diff(back.yaw, pose.yaw) < 1e-9 && (h - height).abs() < 1e-9);
        // Pointing down.
        assert!((tcp.rot[(2, 2)] + 1.0).abs() < 1e-9);
    }
    assert!(
        solved > 1000,
        "most poses in front of the arm are reachable: {solved}"
    );
}
