//! Choosing the contact point `p*` (method section 3), and the ablation strategies the paper
//! compares it against (method section 6), selectable so that the ablation can be rerun.
//!
//! The paper's metric adds a dimensionless term to a length: `p* = argmin (1 − M[p]) + ‖p − a*‖`.
//! corvid normalises the distance by the tool's length: `p* = argmin (1 − M[p]) + ‖p − a*‖ / L`,
//! where `a*` is the point the chosen affordance vector points at.

use core::ops::{Add, Sub};

use crate::affordance::{Choice, Side};
use crate::{ToolModel, Vec2};

/// How the contact point is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PointStrategy {
    /// The paper's: manoeuvrability and closeness to `a*`.
    Manoeuvrability,
    /// (a) A predefined point of the tool frame.
    FixedPoint(Vec2),
    /// (b) A fixed distance (m) from the tool's end, along the tip segment, on the `a*` side.
    FixedDistanceFromEnd(f64),
    /// (c) "Side picker": wherever the block is along `s*`, only on the correct side.
    SidePicker,
    /// (d) The tool's geometric centre, moved out to the `a*` side.
    GeometricCentre,
}

/// The block-centre position, tool frame, at which the tool should meet the block.
/// `block` is the block's current centre in the tool frame (the side picker needs it).
pub fn select_point(
    model: &ToolModel,
    choice: &Choice,
    strategy: PointStrategy,
    block: Vec2,
) -> Option<Vec2> {
    let reach = 0.5 * model.width + model.block_radius;
    let seg = model.segments.get(choice.segment)?;
    let normal = match choice.side {
        Side::Left => seg.affordance_left,
        Side::Right => seg.affordance_right,
    }
    .normalized()?;
    match strategy {
        PointStrategy::Manoeuvrability => {
            let l = model.length.max(1e-9);
            model
                .key_points
                .iter()
                .map(|k| {
                    (
                        (1.0 - k.manoeuvrability) + k.point.distance(choice.tip) / l,
                        k.point,
                    )
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, p)| p)
        }
        PointStrategy::FixedPoint(p) => Some(p),
        PointStrategy::FixedDistanceFromEnd(d) => {
            let tip = model.segments.get(model.tip_segment as usize)?;
            let back = tip.a.sub(tip.b).normalized()?;
            let along = tip.b.add(back.scale(d.min(tip.a.distance(tip.b))));
            Some(along.add(normal.scale(reach)))
        }
        PointStrategy::SidePicker => {
            let d = seg.b.sub(seg.a);
            let t = (block.sub(seg.a).dot(d) / d.dot(d)).clamp(0.0, 1.0);
            Some(seg.a.add(d.scale(t)).add(normal.scale(reach)))
        }
        PointStrategy::GeometricCentre => {
            let (mut c, mut w) = (Vec2::ZERO, 0.0);
            for s in model.segments.iter() {
                let len = s.a.distance(s.b);
                c = c.add(s.a.add(s.b).scale(0.5 * len));
                w += len;
            }
            Some(c.scale(1.0 / w.max(1e-12)).add(normal.scale(reach)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Pose2;
    use crate::affordance::select;

    fn stick() -> ToolModel {
        ToolModel::from_polyline(
            &[Vec2::new(0.0, 0.0), Vec2::new(0.28, 0.0)],
            &[],
            0.02,
            0.025,
        )
        .unwrap()
    }
    fn hook() -> ToolModel {
        ToolModel::from_polyline(
            &[
                Vec2::new(0.0, 0.0),
                Vec2::new(0.24, 0.0),
                Vec2::new(0.24, 0.09),
            ],
            &[],
            0.02,
            0.025,
        )
        .unwrap()
    }
    fn y_hook() -> ToolModel {
        let up = [Vec2::new(0.18, 0.0), Vec2::new(0.24, 0.05)];
        let down = [Vec2::new(0.18, 0.0), Vec2::new(0.24, -0.05)];
        ToolModel::from_polyline(
            &[Vec2::new(0.0, 0.0), Vec2::new(0.18, 0.0)],
            &[&up, &down],
            0.02,
            0.025,
        )
        .unwrap()
    }

    #[test]
    fn tool_models_from_the_cell_polylines() {
        let s = stick();
        assert_eq!(
            (s.segments.len(), s.key_points.len(), s.tip_segment),
            (1, 2, 0)
        );
        assert!((s.length - 0.28).abs() < 1e-12);
        assert!(s.key_points.iter().all(|k| k.manoeuvrability == 1.0));
        let h = hook();
        assert_eq!(h.segments.len(), 2);
        // The inside corner of the hook is the most manoeuvrable point, and the only one at 1.
        let best: Vec<_> = h
            .key_points
            .iter()
            .filter(|k| k.manoeuvrability == 1.0)
            .collect();
        assert_eq!(best.len(), 1);
        let c = best[0].point;
        assert!(c.x < 0.24 && c.y > 0.0, "inside the L: {c:?}");
        let y = y_hook();
        assert_eq!(y.segments.len(), 3);
        assert!(
            y.key_points
                .iter()
                .filter(|k| k.manoeuvrability == 1.0)
                .count()
                >= 1
        );
        // Every key point is clear of the bar by the block's radius.
        for m in [s, h, y] {
            for k in m.key_points.iter() {
                for seg in m.segments.iter() {
                    assert!(
                        super::super::tool_model::tests_support::dist(k.point, seg.a, seg.b)
                            >= 0.035 - 1e-9
                    );
                }
            }
        }
        assert!(ToolModel::from_polyline(&[Vec2::ZERO], &[], 0.02, 0.025).is_err());
        assert!(ToolModel::from_polyline(&[Vec2::ZERO, Vec2::ZERO], &[], 0.02, 0.025).is_err());
        assert!(
            ToolModel::from_polyline(&[Vec2::ZERO, Vec2::new(1.0, 0.0)], &[], 0.0, 0.025).is_err()
        );
    }

    #[test]
    fn p_star_is_the_stick_midpoint_and_the_hook_corner() {
        let s = stick();
        let push_up = select(&s, &Pose2::IDENTITY, Vec2::new(0.0, 1.0)).unwrap();
        let p = select_point(&s, &push_up, PointStrategy::Manoeuvrability, Vec2::ZERO).unwrap();
        assert!(
            (p.x - 0.14).abs() < 1e-12 && (p.y - 0.035).abs() < 1e-12,
            "{p:?}"
        );
        let h = hook();
        let drag = select(&h, &Pose2::IDENTITY, Vec2::new(-1.0, 0.0)).unwrap();
        let p = select_point(&h, &drag, PointStrategy::Manoeuvrability, Vec2::ZERO).unwrap();
        assert!(
            p.x < 0.24 && p.y > 0.0 && p.y < 0.05,
            "the inside corner: {p:?}"
        );
    }

    #[test]
    fn the_ablation_strategies_choose_what_their_names_say() {
        let s = stick();
        let c = select(&s, &Pose2::IDENTITY, Vec2::new(0.0, 1.0)).unwrap();
        let fixed = select_point(
            &s,
            &c,
            PointStrategy::FixedPoint(Vec2::new(0.05, 0.03)),
            Vec2::ZERO,
        );
        assert_eq!(fixed, Some(Vec2::new(0.05, 0.03)));
        let end = select_point(
            &s,
            &c,
            PointStrategy::FixedDistanceFromEnd(0.03),
            Vec2::ZERO,
        )
        .unwrap();
        assert!(
            (end.x - 0.25).abs() < 1e-12 && (end.y - 0.035).abs() < 1e-12,
            "{end:?}"
        );
        // The side picker follows the block along the stick: no control of where it sits.
        let a = select_point(&s, &c, PointStrategy::SidePicker, Vec2::new(0.05, 0.04)).unwrap();
        let b = select_point(&s, &c, PointStrategy::SidePicker, Vec2::new(0.20, 0.04)).unwrap();
        assert!((a.x - 0.05).abs() < 1e-12 && (b.x - 0.20).abs() < 1e-12);
        let centre = select_point(&s, &c, PointStrategy::GeometricCentre, Vec2::ZERO).unwrap();
        assert!((centre.x - 0.14).abs() < 1e-12 && (centre.y - 0.035).abs() < 1e-12);
        // On the hook the geometric centre is not the corner.
        let h = hook();
        let drag = select(&h, &Pose2::IDENTITY, Vec2::new(-1.0, 0.0)).unwrap();
        let g = select_point(&h, &drag, PointStrategy::GeometricCentre, Vec2::ZERO).unwrap();
        let m = select_point(&h, &drag, PointStrategy::Manoeuvrability, Vec2::ZERO).unwrap();
        assert!(g.distance(m) > 0.05, "{g:?} vs {m:?}");
    }
}
