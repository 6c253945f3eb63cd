//! One suspension corner in the chassis frame: the closed-form position solve and the
//! first-order (Davies circuit-law) velocity analysis of the push-rod double wishbone.
//!
//! The corner is the planar chain chassis → rocker (pivot) ← strut (prismatic, length ℓ) →
//! chassis; rocker → push rod → lower wishbone (LCA) → upright ← upper wishbone (UCA) ←
//! chassis. With the chassis held, it has one freedom, taken as the strut length ℓ. Positions
//! are solved exactly (three circle intersections, branch fixed by the static assembly), so
//! loop closure holds to round-off; velocities per unit ℓ̇ come from the loop equations
//! (ω × r for each revolute), which are the rows of the corner's circuit law [M̂N]·{Φ} = 0
//! solved for a unit primary. `tests/vehicle.rs` checks them against finite differences of
//! the position solve and against the generic Davies network.
//!
//! Coordinates: (y, z) of the left corner, chassis frame (coincides with the vehicle frame at
//! the static position). The right corner is the mirror image (y → −y).

use nalgebra::Vector2;

use super::spec::HardpointsSpec;

/// A point or vector in the (y, z) plane.
pub type P2 = Vector2<f64>;

/// ω × r for a unit rotation about +x: (−r_z, r_y).
#[inline]
pub fn perp(r: P2) -> P2 {
    P2::new(-r.y, r.x)
}

/// Rotate `r` by `angle` about +x.
#[inline]
pub fn rotate(r: P2, angle: f64) -> P2 {
    let (s, c) = angle.sin_cos();
    P2::new(c * r.x - s * r.y, s * r.x + c * r.y)
}

/// Rotate `r` by the rotation whose (cos, sin) is `rotation` (a unit vector), about +x: the
/// same as [`rotate`] by its angle, without evaluating a sine or cosine.
#[inline]
pub fn turn_by(r: P2, rotation: P2) -> P2 {
    let (c, s) = (rotation.x, rotation.y);
    P2::new(c * r.x - s * r.y, s * r.x + c * r.y)
}

/// The rotation (cos, sin) that turns `from` onto `to` when both have the length r, given
/// 1/r² (one point of a rigid body turning about a pivot, before and after; the solved point
/// lies on its circle to round-off): (from·to, from × to)/r².
#[inline]
fn rotation_between(from: P2, to: P2, inverse_r2: f64) -> P2 {
    P2::new(from.dot(&to), cross(from, to)) * inverse_r2
}

/// The angle of a rotation (cos, sin) \[rad\].
#[inline]
pub fn angle_of(rotation: P2) -> f64 {
    atan2(rotation.y, rotation.x)
}

/// atan2(y, x) \[rad\]: atan(y/x) where x > 0 (the same angle, and libm's `atan` costs about
/// half its `atan2`), else `atan2` itself.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    if x > 0.0 { (y / x).atan() } else { y.atan2(x) }
}

/// z-component of the planar cross product a × b (about +x).
#[inline]
pub fn cross(a: P2, b: P2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Intersection of the circle (c1, r1) with the circle (c2, r2) on the side `side` (+1: to the
/// left of c1→c2, i.e. cross(c2 − c1, x − c1) > 0). `None` when the circles do not meet.
#[inline]
fn circle_intersection(c1: P2, r1: f64, c2: P2, r2: f64, side: f64) -> Option<P2> {
    let d_vec = c2 - c1;
    let d = d_vec.norm();
    if d == 0.0 {
        return None;
    }
    let inverse_d = 1.0 / d;
    let a = (r1 * r1 - r2 * r2 + d * d) * (0.5 * inverse_d);
    intersection_at(c1, r1, d_vec * inverse_d, a, side)
}

/// The point of [`circle_intersection`] from its parts: the unit vector `e` from c1 towards
/// c2 and the distance `a` along it from c1 to the chord; `None` when the chord misses the
/// circle (c1, r1).
#[inline]
fn intersection_at(c1: P2, r1: f64, e: P2, a: f64, side: f64) -> Option<P2> {
    let h2 = r1 * r1 - a * a;
    if h2 < 0.0 {
        return None;
    }
    Some(c1 + e * a + perp(e) * (side * h2.sqrt()))
}

/// The left-corner linkage: its static hardpoints and the constant link dimensions.
#[derive(Debug, Clone)]
pub struct Corner {
    /// Static hardpoints (chassis frame).
    pub lca_inner: P2,
    /// Lower ball joint (LCA–upright) at static.
    pub lca_outer: P2,
    /// UCA pivot on the chassis.
    pub uca_inner: P2,
    /// Upper ball joint (UCA–upright) at static.
    pub uca_outer: P2,
    /// Tire contact point (on the upright) at static.
    pub contact: P2,
    /// Push rod on the LCA at static.
    pub pushrod_lca: P2,
    /// Push rod on the rocker at static.
    pub pushrod_rocker: P2,
    /// Rocker pivot on the chassis.
    pub rocker_pivot: P2,
    /// Strut eye on the rocker at static.
    pub strut_rocker: P2,
    /// Strut eye on the chassis.
    pub strut_chassis: P2,
    /// VSA eye on the rocker at static.
    pub vsa_rocker: P2,
    /// VSA eye on the chassis.
    pub vsa_chassis: P2,
    pushrod_length: f64,
    upright_length: f64,
    /// Radii of the three circles the pose solve intersects: strut eye about the rocker
    /// pivot, push-rod end about the LCA pivot, upper ball joint about the UCA pivot \[m\].
    radii: [f64; 3],
    /// The rocker circle's intersection with the strut's, both centres fixed: the unit vector
    /// e from the rocker pivot to the strut's chassis eye, 1/(2d) and r² + d² (d their
    /// distance, r the rocker radius), so a pose needs one square root for it.
    rocker_circle: (P2, f64, f64),
    /// 1/r² of the rocker, LCA and UCA radii and of the upright length, for the rotations.
    inverse_squares: [f64; 4],
    /// Static rigid lengths that `closure_error` checks \[m\].
    link_lengths: [f64; 10],
    side_rocker: f64,
    side_lca: f64,
    side_uca: f64,
}

/// Pose of a corner for one strut length, with its rates per unit strut rate.
///
/// The links' rotations from static are kept as (cos, sin) pairs, taken from the solved
/// points themselves; only the upright's is turned into an angle (one `atan2` per pose), the
/// others on request.
#[derive(Debug, Clone, Copy)]
pub struct CornerPose {
    /// Strut length ℓ \[m\].
    pub strut_length: f64,
    /// Rocker rotation from static, (cos, sin).
    pub rocker_rotation: P2,
    /// LCA rotation from static, (cos, sin).
    pub lca_rotation: P2,
    /// UCA rotation from static, (cos, sin).
    pub uca_rotation: P2,
    /// Upright rotation from static, relative to the chassis, (cos, sin).
    pub upright_rotation: P2,
    /// Upright rotation from static \[rad\], relative to the chassis.
    pub upright_angle: f64,
    /// Contact point (chassis frame) \[m\].
    pub contact: P2,
    /// d(contact)/dℓ [m/m].
    pub contact_rate: P2,
    /// d(upright angle)/dℓ [rad/m].
    pub upright_rate: f64,
    /// VSA length \[m\].
    pub vsa_length: f64,
    /// dℓ_VSA/dℓ.
    pub vsa_rate: f64,
    /// Moving joint centres, for closure checks and outputs.
    pub joints: CornerJoints,
}

impl CornerPose {
    /// Rocker rate dθ/dℓ [rad/m] of this pose on `corner`: the strut's unit vector against
    /// the strut eye's velocity per unit rocker rotation, 1/(u·perp(s − p)).
    #[inline]
    pub fn rocker_rate(&self, corner: &Corner) -> f64 {
        let sr = self.joints.strut_rocker;
        let strut_dir = (sr - corner.strut_chassis) / self.strut_length;
        1.0 / strut_dir.dot(&perp(sr - corner.rocker_pivot))
    }

    /// Rocker rotation from static \[rad\].
    pub fn rocker_angle(&self) -> f64 {
        angle_of(self.rocker_rotation)
    }

    /// LCA rotation from static \[rad\].
    pub fn lca_angle(&self) -> f64 {
        angle_of(self.lca_rotation)
    }

    /// UCA rotation from static \[rad\].
    pub fn uca_angle(&self) -> f64 {
        angle_of(self.uca_rotation)
    }
}

/// Positions of the moving joint centres of one corner (chassis frame).
#[derive(Debug, Clone, Copy)]
#[allow(missing_docs)]
pub struct CornerJoints {
    pub lca_outer: P2,
    pub uca_outer: P2,
    pub pushrod_lca: P2,
    pub pushrod_rocker: P2,
    pub strut_rocker: P2,
    pub vsa_rocker: P2,
}

/// Why a corner pose cannot be reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseFailure {
    /// No assembly exists for this strut length (a link cannot reach).
    NoClosure(&'static str),
    /// The linkage is at a toggle: the strut no longer drives it.
    Toggle(&'static str),
}

impl std::fmt::Display for PoseFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PoseFailure::NoClosure(loop_name) => {
                write!(f, "no closure of the {loop_name} loop at this strut length")
            }
            PoseFailure::Toggle(loop_name) => write!(f, "toggle of the {loop_name} loop"),
        }
    }
}

/// Relative size of a velocity-solve pivot below which the pose counts as a toggle.
const TOGGLE_TOLERANCE: f64 = 1e-6;

impl Corner {
    /// The corner from left-side hardpoints. Returns the name of a degenerate link if the
    /// static assembly is not a proper linkage.
    pub fn new(hp: &HardpointsSpec) -> Result<Self, String> {
        let p = |a: [f64; 2]| P2::new(a[0], a[1]);
        let mut corner = Self {
            lca_inner: p(hp.lca_inner),
            lca_outer: p(hp.lca_outer),
            uca_inner: p(hp.uca_inner),
            uca_outer: p(hp.uca_outer),
            contact: p(hp.contact),
            pushrod_lca: p(hp.pushrod_lca),
            pushrod_rocker: p(hp.pushrod_rocker),
            rocker_pivot: p(hp.rocker_pivot),
            strut_rocker: p(hp.strut_rocker),
            strut_chassis: p(hp.strut_chassis),
            vsa_rocker: p(hp.vsa_rocker),
            vsa_chassis: p(hp.vsa_chassis),
            pushrod_length: 0.0,
            upright_length: 0.0,
            radii: [0.0; 3],
            rocker_circle: (P2::zeros(), 0.0, 0.0),
            inverse_squares: [0.0; 4],
            link_lengths: [0.0; 10],
            side_rocker: 0.0,
            side_lca: 0.0,
            side_uca: 0.0,
        };
        let links = [
            (
                "lca (lca_inner–lca_outer)",
                corner.lca_inner,
                corner.lca_outer,
            ),
            (
                "uca (uca_inner–uca_outer)",
                corner.uca_inner,
                corner.uca_outer,
            ),
            (
                "upright (lca_outer–uca_outer)",
                corner.lca_outer,
                corner.uca_outer,
            ),
            (
                "push rod (pushrod_lca–pushrod_rocker)",
                corner.pushrod_lca,
                corner.pushrod_rocker,
            ),
            (
                "rocker arm (rocker_pivot–pushrod_rocker)",
                corner.rocker_pivot,
                corner.pushrod_rocker,
            ),
            (
                "rocker arm (rocker_pivot–strut_rocker)",
                corner.rocker_pivot,
                corner.strut_rocker,
            ),
            (
                "lca arm (lca_inner–pushrod_lca)",
                corner.lca_inner,
                corner.pushrod_lca,
            ),
            (
                "strut (strut_rocker–strut_chassis)",
                corner.strut_rocker,
                corner.strut_chassis,
            ),
        ];
        for (name, a, b) in links {
            if (a - b).norm() < 1e-6 {
                return Err(format!("the {name} has zero length"));
            }
        }
        corner.pushrod_length = (corner.pushrod_lca - corner.pushrod_rocker).norm();
        corner.upright_length = (corner.uca_outer - corner.lca_outer).norm();
        corner.radii = [
            (corner.strut_rocker - corner.rocker_pivot).norm(),
            (corner.pushrod_lca - corner.lca_inner).norm(),
            (corner.uca_outer - corner.uca_inner).norm(),
        ];
        let to_eye = corner.strut_chassis - corner.rocker_pivot;
        let d = to_eye.norm();
        if d < 1e-6 {
            return Err("the strut's chassis eye is at the rocker pivot".to_string());
        }
        let [r_rocker, r_lca, r_uca] = corner.radii;
        corner.inverse_squares =
            [r_rocker, r_lca, r_uca, corner.upright_length].map(|r| 1.0 / (r * r));
        corner.rocker_circle = (
            to_eye / d,
            0.5 / d,
            corner.radii[0] * corner.radii[0] + d * d,
        );
        let pairs = corner.link_pairs(&CornerJoints {
            lca_outer: corner.lca_outer,
            uca_outer: corner.uca_outer,
            pushrod_lca: corner.pushrod_lca,
            pushrod_rocker: corner.pushrod_rocker,
            strut_rocker: corner.strut_rocker,
            vsa_rocker: corner.vsa_rocker,
        });
        corner.link_lengths = pairs.map(|(a, b)| (a - b).norm());
        let side = |c1: P2, c2: P2, x: P2| cross(c2 - c1, x - c1).signum();
        corner.side_rocker = side(
            corner.rocker_pivot,
            corner.strut_chassis,
            corner.strut_rocker,
        );
        corner.side_lca = side(corner.lca_inner, corner.pushrod_rocker, corner.pushrod_lca);
        corner.side_uca = side(corner.uca_inner, corner.lca_outer, corner.uca_outer);
        if corner.side_rocker == 0.0 || corner.side_lca == 0.0 || corner.side_uca == 0.0 {
            return Err("the static assembly is at a toggle (collinear links)".to_string());
        }
        Ok(corner)
    }

    /// Static strut length \[m\].
    pub fn static_strut_length(&self) -> f64 {
        (self.strut_rocker - self.strut_chassis).norm()
    }

    /// Static VSA length \[m\].
    pub fn static_vsa_length(&self) -> f64 {
        (self.vsa_rocker - self.vsa_chassis).norm()
    }

    /// Solve the corner's pose for strut length `strut_length` and its rates per unit ℓ̇.
    #[inline]
    pub fn pose(&self, strut_length: f64) -> Result<CornerPose, PoseFailure> {
        self.pose_by(strut_length, angle_of)
    }

    /// [`Corner::pose`] with the upright's angle taken from its rotation (cos, sin) by `angle`
    /// (a caller that keeps the last angle reuses it: `vehicle::quasi_static::step`).
    #[inline(always)]
    pub fn pose_by(
        &self,
        strut_length: f64,
        angle: impl FnOnce(P2) -> f64,
    ) -> Result<CornerPose, PoseFailure> {
        let pr = self.rocker_pivot;
        // Rocker: strut eye on the circle about the pivot at distance ℓ from the chassis eye.
        let [r_rocker, r_lca, r_uca] = self.radii;
        // circle_intersection with the fixed centres' part precomputed.
        let (e, half_inverse_d, r2_plus_d2) = self.rocker_circle;
        let a = (r2_plus_d2 - strut_length * strut_length) * half_inverse_d;
        let strut_rocker = intersection_at(pr, r_rocker, e, a, self.side_rocker)
            .ok_or(PoseFailure::NoClosure("strut–rocker"))?;
        let [
            inverse_rocker2,
            inverse_lca2,
            inverse_uca2,
            inverse_upright2,
        ] = self.inverse_squares;
        let rocker_rotation =
            rotation_between(self.strut_rocker - pr, strut_rocker - pr, inverse_rocker2);
        let pushrod_rocker = pr + turn_by(self.pushrod_rocker - pr, rocker_rotation);
        let vsa_rocker = pr + turn_by(self.vsa_rocker - pr, rocker_rotation);
        // LCA: push-rod end on the circle about the LCA pivot at push-rod length.
        let al = self.lca_inner;
        let pushrod_lca = circle_intersection(
            al,
            r_lca,
            pushrod_rocker,
            self.pushrod_length,
            self.side_lca,
        )
        .ok_or(PoseFailure::NoClosure("push rod–LCA"))?;
        let lca_rotation = rotation_between(self.pushrod_lca - al, pushrod_lca - al, inverse_lca2);
        let lca_outer = al + turn_by(self.lca_outer - al, lca_rotation);
        // UCA: upper ball joint on the circle about the UCA pivot at upright length.
        let au = self.uca_inner;
        let uca_outer =
            circle_intersection(au, r_uca, lca_outer, self.upright_length, self.side_uca)
                .ok_or(PoseFailure::NoClosure("wishbone–upright"))?;
        let uca_rotation = rotation_between(self.uca_outer - au, uca_outer - au, inverse_uca2);
        let upright_rotation = rotation_between(
            self.uca_outer - self.lca_outer,
            uca_outer - lca_outer,
            inverse_upright2,
        );
        let upright_angle = angle(upright_rotation);
        let contact = lca_outer + turn_by(self.contact - self.lca_outer, upright_rotation);

        // Velocities per unit strut rate (circuit law of each loop, closed form).
        let strut_dir = (strut_rocker - self.strut_chassis) / strut_length;
        let arm_e = perp(strut_rocker - pr);
        let pivot_e = strut_dir.dot(&arm_e);
        // |pivot| < TOGGLE_TOLERANCE·|arm|, compared squared (|arm| is the circle's radius).
        if pivot_e * pivot_e < TOGGLE_TOLERANCE * TOGGLE_TOLERANCE * r_rocker * r_rocker {
            return Err(PoseFailure::Toggle("strut–rocker"));
        }
        let omega_rocker = 1.0 / pivot_e;
        let v_pushrod_rocker = perp(pushrod_rocker - pr) * omega_rocker;
        let rod_dir = (pushrod_lca - pushrod_rocker) / self.pushrod_length;
        let arm_l = perp(pushrod_lca - al);
        let pivot_l = rod_dir.dot(&arm_l);
        if pivot_l * pivot_l < TOGGLE_TOLERANCE * TOGGLE_TOLERANCE * r_lca * r_lca {
            return Err(PoseFailure::Toggle("push rod–LCA"));
        }
        let omega_lca = rod_dir.dot(&v_pushrod_rocker) / pivot_l;
        let v_lca_outer = perp(lca_outer - al) * omega_lca;
        // ω_uca·perp(B_u − A_u) − ω_up·perp(B_u − B_l) = v(B_l)
        let a = perp(uca_outer - au);
        let b = -perp(uca_outer - lca_outer);
        let det = cross(a, b);
        let (ra, rb) = (r_uca, self.upright_length);
        if det * det < TOGGLE_TOLERANCE * TOGGLE_TOLERANCE * ra * ra * rb * rb {
            return Err(PoseFailure::Toggle("wishbone–upright"));
        }
        let omega_upright = cross(a, v_lca_outer) / det;
        let contact_rate = v_lca_outer + perp(contact - lca_outer) * omega_upright;
        let vsa = vsa_rocker - self.vsa_chassis;
        let vsa_length = vsa.norm();
        let vsa_rate = if vsa_length > 0.0 {
            (vsa / vsa_length).dot(&(perp(vsa_rocker - pr) * omega_rocker))
        } else {
            0.0
        };
        Ok(CornerPose {
            strut_length,
            rocker_rotation,
            lca_rotation,
            uca_rotation,
            upright_rotation,
            upright_angle,
            contact,
            contact_rate,
            upright_rate: omega_upright,
            vsa_length,
            vsa_rate,
            joints: CornerJoints {
                lca_outer,
                uca_outer,
                pushrod_lca,
                pushrod_rocker,
                strut_rocker,
                vsa_rocker,
            },
        })
    }

    /// The pairs of points whose distances are the corner's rigid lengths, at joint
    /// positions `j` (the static ones give the lengths themselves).
    fn link_pairs(&self, j: &CornerJoints) -> [(P2, P2); 10] {
        [
            (self.lca_inner, j.lca_outer),
            (self.lca_inner, j.pushrod_lca),
            (j.pushrod_lca, j.lca_outer),
            (self.uca_inner, j.uca_outer),
            (j.lca_outer, j.uca_outer),
            (j.pushrod_lca, j.pushrod_rocker),
            (self.rocker_pivot, j.pushrod_rocker),
            (self.rocker_pivot, j.strut_rocker),
            (j.strut_rocker, j.pushrod_rocker),
            (self.rocker_pivot, j.vsa_rocker),
        ]
    }

    /// Largest violation of the corner's rigid-link lengths at `pose` \[m\] (loop closure).
    pub fn closure_error(&self, pose: &CornerPose) -> f64 {
        let j = &pose.joints;
        let mut worst = ((j.strut_rocker - self.strut_chassis).norm() - pose.strut_length).abs();
        for ((a, b), length) in self.link_pairs(j).into_iter().zip(self.link_lengths) {
            worst = worst.max(((a - b).norm() - length).abs());
        }
        let contact_arm = (self.contact - self.lca_outer).norm();
        worst.max(((pose.contact - j.lca_outer).norm() - contact_arm).abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_intersection_on_the_requested_side() {
        let x = circle_intersection(P2::zeros(), 5.0, P2::new(8.0, 0.0), 5.0, 1.0).unwrap();
        assert!((x - P2::new(4.0, 3.0)).norm() < 1e-12);
        let x = circle_intersection(P2::zeros(), 5.0, P2::new(8.0, 0.0), 5.0, -1.0).unwrap();
        assert!((x - P2::new(4.0, -3.0)).norm() < 1e-12);
        assert!(circle_intersection(P2::zeros(), 1.0, P2::new(8.0, 0.0), 1.0, 1.0).is_none());
    }
}
