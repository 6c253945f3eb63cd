//! Planar screw primitives (λ = 3): twists, wrenches, unit screws and virtual power.
//!
//! Plane coordinates are (u, v) with the rotation axis u × v: the same code serves mechanism
//! files in (x, y) with axis z and the vehicle's roll plane in (y, z) with axis x.
//! Screws are written at the origin O (docs/model.md, the Davies method):
//! - twist `[ω; v_u; v_v]`, v the velocity of the body point momentarily at O;
//! - wrench `[M; F_u; F_v]`, moment about O first;
//! - power of a wrench on a twist is the plain dot product.
//!
//! Unit screws: revolute at p = (u, v) → `[1; v; −u]`; prismatic along unit d → `[0; d_u; d_v]`;
//! force along unit d through p → `[u·d_v − v·d_u; d_u; d_v]`; pure moment → `[1; 0; 0]`.
//! The spatial case (λ = 6) would add `Twist6`/`Wrench6` with the same method names; the Davies
//! engine only uses [`LAMBDA`], the constructors, [`Wrench::power`] and plain vector storage.

use nalgebra::{Vector2, Vector3};

/// Screw dimension of the planar case.
pub const LAMBDA: usize = 3;

/// A planar twist `[ω; v_u; v_v]` at the origin (rad/s, m/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist(pub Vector3<f64>);

/// A planar wrench `[M; F_u; F_v]` about the origin (N·m, N).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench(pub Vector3<f64>);

impl Twist {
    /// Unit twist of a revolute at `at`: `[1; v; −u]`.
    pub fn revolute(at: [f64; 2]) -> Self {
        Twist(Vector3::new(1.0, at[1], -at[0]))
    }

    /// Unit twist of a prismatic along `direction` (normalised here): `[0; d_u; d_v]`.
    pub fn prismatic(direction: [f64; 2]) -> Self {
        let d = unit(direction);
        Twist(Vector3::new(0.0, d[0], d[1]))
    }

    /// Angular rate ω (rad/s).
    pub fn omega(&self) -> f64 {
        self.0[0]
    }

    /// Velocity of the body point at `p` (m/s): v_O + ω × p.
    pub fn velocity_at(&self, p: [f64; 2]) -> [f64; 2] {
        let w = self.0[0];
        [self.0[1] - w * p[1], self.0[2] + w * p[0]]
    }

    /// This twist scaled by `k`.
    pub fn scaled(&self, k: f64) -> Self {
        Twist(self.0 * k)
    }
}

impl Wrench {
    /// Unit wrench of a force along `direction` (normalised here) whose line passes through
    /// `at`: `[u·d_v − v·d_u; d_u; d_v]`.
    pub fn force(at: [f64; 2], direction: [f64; 2]) -> Self {
        let d = unit(direction);
        Wrench(Vector3::new(at[0] * d[1] - at[1] * d[0], d[0], d[1]))
    }

    /// Wrench of the force vector `f` (N, not normalised) acting on a line through `at`.
    pub fn of_force(at: [f64; 2], f: [f64; 2]) -> Self {
        Wrench(Vector3::new(at[0] * f[1] - at[1] * f[0], f[0], f[1]))
    }

    /// Unit pure moment `[1; 0; 0]`.
    pub fn moment() -> Self {
        Wrench(Vector3::new(1.0, 0.0, 0.0))
    }

    /// Virtual power of this wrench on `twist` (W): the plain dot product.
    pub fn power(&self, twist: &Twist) -> f64 {
        self.0.dot(&twist.0)
    }
}

/// `d / |d|`; callers validate that `d` is not zero (a zero vector stays zero).
pub fn unit(d: [f64; 2]) -> [f64; 2] {
    let n = Vector2::new(d[0], d[1]).norm();
    if n > 0.0 { [d[0] / n, d[1] / n] } else { d }
}

/// A planar rigid displacement: rotation by `angle` (rad) then translation `t` (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Displacement {
    /// cos of the rotation angle.
    pub c: f64,
    /// sin of the rotation angle.
    pub s: f64,
    /// Translation (m).
    pub t: [f64; 2],
}

impl Default for Displacement {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Displacement {
    /// The identity.
    pub const IDENTITY: Displacement = Displacement {
        c: 1.0,
        s: 0.0,
        t: [0.0, 0.0],
    };

    /// Rotation angle (rad) in (−π, π].
    pub fn angle(&self) -> f64 {
        self.s.atan2(self.c)
    }

    /// The displacement reached by following `twist` for unit time (the exponential map).
    pub fn exp(twist: &Twist) -> Self {
        let (w, vx, vy) = (twist.0[0], twist.0[1], twist.0[2]);
        let (s, c) = w.sin_cos();
        // t = V·v with V = [[sin w / w, −(1 − cos w)/w], [(1 − cos w)/w, sin w / w]].
        let (a, b) = if w.abs() < 1e-9 {
            (1.0 - w * w / 6.0, w / 2.0)
        } else {
            (s / w, (1.0 - c) / w)
        };
        Displacement {
            c,
            s,
            t: [a * vx - b * vy, b * vx + a * vy],
        }
    }

    /// The twist whose exponential is this displacement (angle in (−π, π]).
    pub fn log(&self) -> Twist {
        let w = self.angle();
        let (a, b) = if w.abs() < 1e-9 {
            (1.0 - w * w / 6.0, w / 2.0)
        } else {
            (w.sin() / w, (1.0 - w.cos()) / w)
        };
        let det = a * a + b * b;
        let (tx, ty) = (self.t[0], self.t[1]);
        Twist(Vector3::new(
            w,
            (a * tx + b * ty) / det,
            (-b * tx + a * ty) / det,
        ))
    }

    /// Composition `self ∘ other` (apply `other` first).
    pub fn then_after(&self, other: &Displacement) -> Displacement {
        Displacement {
            c: self.c * other.c - self.s * other.s,
            s: self.s * other.c + self.c * other.s,
            t: self.apply(other.t),
        }
    }

    /// The inverse displacement.
    pub fn inverse(&self) -> Displacement {
        let t = [
            -(self.c * self.t[0] + self.s * self.t[1]),
            -(-self.s * self.t[0] + self.c * self.t[1]),
        ];
        Displacement {
            c: self.c,
            s: -self.s,
            t,
        }
    }

    /// The image of point `p`.
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        [
            self.c * p[0] - self.s * p[1] + self.t[0],
            self.s * p[0] + self.c * p[1] + self.t[1],
        ]
    }

    /// The image of direction `d` (rotation only).
    pub fn rotate(&self, d: [f64; 2]) -> [f64; 2] {
        [self.c * d[0] - self.s * d[1], self.s * d[0] + self.c * d[1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn revolute_twist_moves_points_about_its_centre() {
        let t = Twist::revolute([2.0, 1.0]);
        assert_eq!(t.velocity_at([2.0, 1.0]), [0.0, 0.0]);
        // ω = 1 about (2, 1): the point (3, 1) moves in +v.
        assert_eq!(t.velocity_at([3.0, 1.0]), [0.0, 1.0]);
    }

    #[test]
    fn force_through_revolute_does_no_work_and_moment_does() {
        let t = Twist::revolute([0.3, -0.7]);
        assert!(Wrench::force([0.3, -0.7], [0.6, 0.8]).power(&t).abs() < 1e-15);
        assert_eq!(Wrench::moment().power(&t), 1.0);
        let p = Twist::prismatic([3.0, 4.0]);
        assert!((Wrench::force([5.0, 5.0], [3.0, 4.0]).power(&p) - 1.0).abs() < 1e-15);
        assert_eq!(Wrench::moment().power(&p), 0.0);
    }

    #[test]
    fn exp_and_log_are_inverse_and_match_a_rotation_about_the_centre() {
        let tw = Twist::revolute([1.0, 2.0]).scaled(0.7);
        let g = Displacement::exp(&tw);
        assert!((g.apply([1.0, 2.0])[0] - 1.0).abs() < 1e-15);
        let back = g.log();
        assert!((back.0 - tw.0).norm() < 1e-14);
        let h = g.then_after(&g.inverse());
        assert!((h.c - 1.0).abs() < 1e-15 && h.t[0].abs() < 1e-15 && h.t[1].abs() < 1e-15);
    }
}
