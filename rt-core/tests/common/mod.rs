//! A small quasi-static pushing plant shared by the controller tests: a disc on a table with
//! Coulomb friction, pushed by the tool's bar (segments of width `w`), using the limit-surface
//! point-push model (the block twist follows the contact force; sticking inside the motion cone,
//! sliding along its nearer edge outside it).

use core::ops::{Add, Sub};

use rt_core::{Pose2, ToolModel, Vec2};

pub struct Plant {
    pub block: Vec2,
    pub radius: f64,
    /// Tool–block friction coefficient.
    pub mu: f64,
}

fn closest_on_segment(p: Vec2, a: Vec2, b: Vec2) -> Vec2 {
    let d = b.sub(a);
    let t = (p.sub(a).dot(d) / d.dot(d)).clamp(0.0, 1.0);
    a.add(d.scale(t))
}

impl Plant {
    /// The tool moved from `prev` to `now`: the block moves as the contact pushes it.
    pub fn step(&mut self, model: &ToolModel, prev: &Pose2, now: &Pose2) {
        let hw = 0.5 * model.width;
        // Several sub-steps keep contact resolution accurate when the tool moves fast.
        for k in 1..=4 {
            let f = k as f64 / 4.0;
            let at = Pose2::new(
                prev.x + (now.x - prev.x) * f,
                prev.y + (now.y - prev.y) * f,
                prev.yaw + rt_core::math::wrap_angle(now.yaw - prev.yaw) * f,
            );
            let before = Pose2::new(
                prev.x + (now.x - prev.x) * (f - 0.25),
                prev.y + (now.y - prev.y) * (f - 0.25),
                prev.yaw + rt_core::math::wrap_angle(now.yaw - prev.yaw) * (f - 0.25),
            );
            self.resolve(model, &before, &at, hw);
        }
    }

    fn resolve(&mut self, model: &ToolModel, before: &Pose2, at: &Pose2, hw: f64) {
        for s in model.segments.iter() {
            let (a, b) = (at.apply(s.a), at.apply(s.b));
            let q = closest_on_segment(self.block, a, b);
            let d = self.block.distance(q);
            let pen = self.radius + hw - d;
            if pen <= 0.0 || d < 1e-12 {
                continue;
            }
            let n = self.block.sub(q).scale(1.0 / d); // tool → block
            // Pusher displacement at the contact: the same material point of the tool before.
            let local = at.inverse_apply(q);
            let u = q.sub(before.apply(local));
            let un = u.dot(n);
            let mut moved = Vec2::ZERO;
            if un > 0.0 {
                moved = self.push(n, u);
            }
            self.block = self.block.add(moved);
            // Whatever penetration is left (rounding, rotation of the tool): out along n.
            let d2 = self.block.distance(closest_on_segment(self.block, a, b));
            let left = self.radius + hw - d2;
            if left > 0.0 {
                self.block = self.block.add(n.scale(left));
            }
        }
    }

    /// Quasi-static point push of a disc: contact at p = −R n (block frame = table frame here).
    fn push(&self, n: Vec2, u: Vec2) -> Vec2 {
        let c = 2.0 / 3.0 * self.radius; // mmax/fmax of a uniform disc
        let c2 = c * c;
        let p = n.scale(-self.radius);
        let t = n.perp();
        // Block twist for a force f at p, and the contact point's velocity under it.
        let twist = |f: Vec2| {
            let m = p.cross(f);
            let (vx, vy, w) = (f.x, f.y, m / c2);
            (Vec2::new(vx, vy), Vec2::new(vx - w * p.y, vy + w * p.x))
        };
        // Sticking: the block's contact point moves with the pusher.
        let denom = c2 + p.x * p.x + p.y * p.y;
        let vx = ((c2 + p.x * p.x) * u.x + p.x * p.y * u.y) / denom;
        let vy = ((c2 + p.y * p.y) * u.y + p.x * p.y * u.x) / denom;
        let stick = Vec2::new(vx, vy);
        let (_, e1) = twist(n.add(t.scale(self.mu)));
        let (_, e2) = twist(n.sub(t.scale(self.mu)));
        let inside = e1.cross(u) * e1.cross(e2) >= 0.0 && e2.cross(u) * e2.cross(e1) >= 0.0;
        if inside {
            return stick;
        }
        // Sliding along the nearer cone edge: its force, scaled to the normal progress.
        let f = if e1.cross(u).abs() / e1.norm() < e2.cross(u).abs() / e2.norm() {
            n.add(t.scale(self.mu))
        } else {
            n.sub(t.scale(self.mu))
        };
        let (v, vc) = twist(f);
        let k = u.dot(n) / vc.dot(n);
        v.scale(k)
    }
}

pub fn tools() -> [(&'static str, ToolModel); 3] {
    let stick = ToolModel::from_polyline(
        &[Vec2::new(0.0, 0.0), Vec2::new(0.28, 0.0)],
        &[],
        0.02,
        0.025,
    )
    .unwrap();
    let hook = ToolModel::from_polyline(
        &[
            Vec2::new(0.0, 0.0),
            Vec2::new(0.24, 0.0),
            Vec2::new(0.24, 0.09),
        ],
        &[],
        0.02,
        0.025,
    )
    .unwrap();
    let up = [Vec2::new(0.18, 0.0), Vec2::new(0.24, 0.05)];
    let down = [Vec2::new(0.18, 0.0), Vec2::new(0.24, -0.05)];
    let y = ToolModel::from_polyline(
        &[Vec2::new(0.0, 0.0), Vec2::new(0.18, 0.0)],
        &[&up, &down],
        0.02,
        0.025,
    )
    .unwrap();
    [("stick", stick), ("hook", hook), ("y-hook", y)]
}
