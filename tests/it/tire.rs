//! Tyre model: Magic Formula against the oracle table and closed-form properties, the
//! inverse against the forward model, `.tir` parsing, and the vehicle sign convention.

use approx::assert_relative_eq;
use proptest::prelude::*;
use pushrod::numerics::{MinimizeSettings, minimize_bounded};
use pushrod::tire::{
    self, LateralTire, MagicFormula, SimpleMagicFormula, invert_lateral_force, parse_tir,
    random_search, slip,
};

/// Closed-form algebra evaluated twice in floating point: agreement to ~1e-12 relative.
const ALGEBRA_REL: f64 = 1e-12;
/// Central finite difference with step h ≈ ∛ε·scale: truncation + rounding ≈ 1e-9 relative.
const FD_REL: f64 = 1e-6;
/// Inverse ∘ forward: the accuracy bar for the slip angle [rad].
const INVERSE_RAD: f64 = 1e-9;

const TIR: &str = include_str!("../../studies/base/tire_205_60R15.tir");

fn book() -> MagicFormula {
    MagicFormula::pacejka_205_60r15()
}

/// The book's set with every shift and asymmetry term removed: Fy(0) = 0 and Fy odd in α.
fn symmetric() -> MagicFormula {
    let mut tire = book();
    let p = &mut tire.lateral;
    p.phy1 = 0.0;
    p.phy2 = 0.0;
    p.phy3 = 0.0;
    p.pvy1 = 0.0;
    p.pvy2 = 0.0;
    p.pvy3 = 0.0;
    p.pvy4 = 0.0;
    p.pey3 = 0.0;
    p.pey4 = 0.0;
    tire
}

fn central_difference(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (f(x + h) - f(x - h)) / (2.0 * h)
}

/// Reference Fy [N] at γ = 0 from `tests/data/tire.md` (a third-party MF 5.2 evaluation
/// of the 205/60R15 set of Pacejka 2006, Appendix 3): (α [rad], Fy at 2000 N, Fy at 4000 N).
const ORACLE: [(f64, f64, f64); 13] = [
    (-0.21, 2228.79166, 4120.387869),
    (-0.105, 1968.613857, 3593.292118),
    (-0.0525, 1298.737165, 2299.63952),
    (-0.021, 574.1905794, 1001.261471),
    (0.0, 20.90991048, 42.00044636),
    (0.021, -524.3819751, -910.5073904),
    (0.042, -1007.626856, -1787.245403),
    (0.0525, -1210.487715, -2170.099672),
    (0.063, -1383.005814, -2504.1651),
    (0.084, -1639.609431, -3016.577643),
    (0.105, -1799.707597, -3345.177799),
    (0.147, -1949.290859, -3655.379973),
    (0.21, -2006.056707, -3770.833167),
];

#[test]
fn oracle_table_matches() {
    let tire = book();
    for (alpha, fy_2000, fy_4000) in ORACLE {
        // The oracle states 1e-3 N at α ≠ 0 and 0.01 N at α = 0.
        let tol = if alpha == 0.0 { 0.01 } else { 1e-3 };
        for (fz, expected) in [(2000.0, fy_2000), (4000.0, fy_4000)] {
            let fy = tire.lateral_force(fz, alpha, 0.0);
            assert!(
                (fy - expected).abs() < tol,
                "Fz {fz} α {alpha}: {fy} vs {expected}"
            );
        }
    }
}

#[test]
fn zero_slip_gives_zero_force_and_force_is_odd_without_shifts() {
    let tire = symmetric();
    for fz in [300.0, 2000.0, 4000.0, 7000.0] {
        assert_eq!(tire.lateral_force(fz, 0.0, 0.0), 0.0);
        for alpha in [1e-6, 0.01, 0.05, 0.2, 0.6, 1.4] {
            let right = tire.lateral_force(fz, alpha, 0.0);
            assert_eq!(tire.lateral_force(fz, -alpha, 0.0), -right);
            assert!(
                right < 0.0,
                "ISO sign: positive slip gives a negative force"
            );
        }
    }
}

#[test]
fn shifted_origin_gives_exactly_the_vertical_shift() {
    // αy = α + SHy = 0 makes the sine's argument 0, so Fy = SVy exactly.
    let tire = book();
    for (fz, gamma) in [(2000.0, 0.0), (4000.0, 0.03), (6000.0, -0.05)] {
        let f = tire.factors(fz, gamma);
        assert_eq!(tire.lateral_force(fz, -f.shy, gamma), f.svy);
    }
}

#[test]
fn slope_at_origin_is_by_cy_dy() {
    for tire in [book(), symmetric()] {
        for fz in [1000.0, 4000.0, 7000.0] {
            for gamma in [0.0, 0.04, -0.06] {
                let f = tire.factors(fz, gamma);
                let origin = -f.shy;
                let slope = central_difference(|a| tire.lateral_force(fz, a, gamma), origin, 1e-6);
                let bcd = tire.cornering_stiffness(fz, gamma);
                assert_relative_eq!(bcd, f.by * f.cy * f.dy, max_relative = ALGEBRA_REL);
                assert_relative_eq!(slope, bcd, max_relative = FD_REL);
            }
        }
    }
}

#[test]
fn cornering_stiffness_matches_pky_closed_form() {
    // At γ = 0: Kya = PKY1·FNOMIN·sin(2·atan(Fz/(PKY2·FNOMIN))), independent of μy.
    let tire = book();
    for fz in [1000.0, 4000.0, 8520.0] {
        let expected = -14.95 * 4000.0 * (2.0 * (fz / (2.130f64 * 4000.0)).atan()).sin();
        assert_relative_eq!(
            tire.cornering_stiffness(fz, 0.0),
            expected,
            max_relative = ALGEBRA_REL
        );
    }
    // The maximum of Kya over load is at Fz = PKY2·FNOMIN, where it equals PKY1·FNOMIN.
    assert_relative_eq!(
        tire.cornering_stiffness(2.130 * 4000.0, 0.0),
        -14.95 * 4000.0,
        max_relative = ALGEBRA_REL
    );
}

#[test]
fn peak_equals_dy_and_no_sample_exceeds_it() {
    let tire = book();
    for fz in [800.0, 2000.0, 4000.0, 7000.0] {
        for gamma in [0.0, 0.05, -0.05] {
            let f = tire.factors(fz, gamma);
            for positive in [true, false] {
                let (alpha_peak, fy_peak) = tire.peak(fz, gamma, positive);
                // Dy < 0 in ISO sign, so the αy > 0 side peaks at SVy + Dy.
                let expected = if positive { f.svy + f.dy } else { f.svy - f.dy };
                assert_relative_eq!(fy_peak, expected, max_relative = ALGEBRA_REL);
                assert_eq!(alpha_peak + f.shy > 0.0, positive);
                // Dense sampling of the side never goes beyond the peak.
                let sign = if positive { -1.0 } else { 1.0 };
                for i in 1..=4000 {
                    let alpha = -f.shy + sign * -(i as f64) * 1.5 / 4000.0;
                    let fy = tire.lateral_force(fz, alpha, gamma);
                    assert!(
                        (fy - fy_peak) * sign <= 1e-9 * fy_peak.abs(),
                        "{fz} {gamma} {alpha}: {fy} beyond {fy_peak}"
                    );
                }
                // Brent's minimiser on −|Fy| finds the same slip angle (to its √ε accuracy).
                let (lo, hi) = if positive { (0.0, 1.0) } else { (-1.0, 0.0) };
                let min = minimize_bounded(
                    |a| -sign * tire.lateral_force(fz, a - f.shy, gamma),
                    lo,
                    hi,
                    &MinimizeSettings::default(),
                )
                .unwrap();
                assert!(
                    (min.x - f.shy - alpha_peak).abs() < 1e-6,
                    "{min:?} vs {alpha_peak}"
                );
            }
        }
    }
}

#[test]
fn force_vanishes_continuously_as_load_goes_to_zero() {
    let tire = book();
    for alpha in [-0.2, -0.03, 0.0, 0.05, 0.3] {
        assert_eq!(tire.lateral_force(0.0, alpha, 0.02), 0.0);
        assert_eq!(tire.lateral_force(-50.0, alpha, 0.02), 0.0);
        // Dy and SVy are proportional to Fz and By tends to 2·PKY1/(PKY2·Cy·μy(dfz = −1)),
        // so Fy/Fz has a finite limit: Fy is O(Fz) near 0.
        let per_newton_a = tire.lateral_force(1e-3, alpha, 0.02) / 1e-3;
        let per_newton_b = tire.lateral_force(1e-6, alpha, 0.02) / 1e-6;
        assert!(per_newton_a.abs() < 2.0, "{per_newton_a}");
        assert_relative_eq!(
            per_newton_a,
            per_newton_b,
            max_relative = 1e-3,
            epsilon = 1e-9
        );
    }
    assert_eq!(tire.cornering_stiffness(0.0, 0.0), 0.0);
    assert_eq!(tire.peak(0.0, 0.0, true), (0.0, 0.0));
}

#[test]
fn simple_magic_formula_slope_and_peak() {
    let tire = SimpleMagicFormula {
        b: 10.0,
        c: 1.4,
        d: -0.95,
        e: -0.5,
    };
    let fz = 3500.0;
    assert_eq!(tire.lateral_force(fz, 0.0, 0.0), 0.0);
    assert_eq!(tire.lateral_force(0.0, 0.1, 0.0), 0.0);
    let slope = central_difference(|a| tire.lateral_force(fz, a, 0.0), 0.0, 1e-6);
    assert_relative_eq!(slope, 10.0 * 1.4 * -0.95 * fz, max_relative = FD_REL);
    let peak = (1..=10_000)
        .map(|i| tire.lateral_force(fz, i as f64 * 1e-4, 0.0))
        .fold(f64::INFINITY, f64::min);
    assert_relative_eq!(peak, -0.95 * fz, max_relative = 1e-7);
}

#[test]
fn both_tyre_laws_work_behind_the_trait() {
    let tires: Vec<Box<dyn LateralTire>> = vec![
        Box::new(book()),
        Box::new(SimpleMagicFormula {
            b: 10.0,
            c: 1.3,
            d: -1.0,
            e: 0.0,
        }),
    ];
    for t in &tires {
        assert!(t.lateral_force(4000.0, 0.05, 0.0) < 0.0);
        assert_eq!(t.lateral_force(0.0, 0.05, 0.0), 0.0);
    }
}

#[test]
fn left_turn_gives_leftward_force_on_both_tyres() {
    // In a left turn both front wheels head to the left of their velocity: α_vehicle > 0,
    // and the tyres must push the car to the left (+y), toward the turn centre.
    let tire = book();
    assert_eq!(slip::iso_slip(0.03), -0.03);
    assert_eq!(slip::vehicle_slip(slip::iso_slip(0.03)), 0.03);
    for (fz, alpha) in [(1500.0, 0.02), (5500.0, 0.035), (4000.0, 0.2)] {
        assert!(slip::vehicle_lateral_force(&tire, fz, alpha, 0.0) > 0.0);
        assert!(slip::vehicle_lateral_force(&tire, fz, -alpha, 0.0) < 0.0);
        assert_eq!(
            slip::vehicle_lateral_force(&tire, fz, alpha, 0.01),
            tire.lateral_force(fz, -alpha, 0.01)
        );
    }
}

/// The ISO slip angle `fraction` of the way from αy = 0 to the peak (negative fractions: the
/// αy < 0 side).
fn alpha_at(tire: &MagicFormula, fz: f64, gamma: f64, fraction: f64) -> f64 {
    let (alpha_peak, _) = tire.peak(fz, gamma, fraction >= 0.0);
    let shy = tire.factors(fz, gamma).shy;
    -shy + fraction.abs() * (alpha_peak + shy)
}

fn check_round_trip(tire: &MagicFormula, fz: f64, gamma: f64, fraction: f64) {
    let alpha = alpha_at(tire, fz, gamma, fraction);
    let target = tire.lateral_force(fz, alpha, gamma);
    let inv = invert_lateral_force(tire, fz, gamma, target);
    assert!(!inv.saturated, "{fz} {gamma} {alpha}: {inv:?}");
    assert_eq!(inv.shortfall_n, 0.0);
    assert!(
        (inv.alpha_iso_rad - alpha).abs() < INVERSE_RAD,
        "Fz {fz} γ {gamma} α {alpha}: got {inv:?}"
    );
    // The root is solved to 1e-12 rad; times a slope below 1e5 N/rad that is 1e-7 N.
    assert!(inv.residual_n.abs() < 1e-7, "{inv:?}");
}

#[test]
fn inverse_of_oracle_rows() {
    let tire = book();
    for (alpha, fy_2000, fy_4000) in ORACLE.iter().copied().filter(|r| r.0.abs() < 0.2) {
        for (fz, fy) in [(2000.0, fy_2000), (4000.0, fy_4000)] {
            let inv = invert_lateral_force(&tire, fz, 0.0, fy);
            // The oracle's forces are given to ~1e-7 relative; the slope is ≥ 2000 N/rad here.
            assert!(
                (inv.alpha_iso_rad - alpha).abs() < 1e-6,
                "{fz} {alpha}: {inv:?}"
            );
        }
    }
}

#[test]
fn inverse_near_and_at_the_peak() {
    let tire = book();
    for fraction in [1e-12, 0.5, 0.99, 0.999999, -0.999999, -1e-12] {
        check_round_trip(&tire, 4000.0, 0.0, fraction);
    }
}

/// Shapes off the usual path: Cy < 1 (no interior peak: the extremum is the end of the slip
/// range), 0 < Ey < 1, and Ey clamped to 1 (g = atan, where the bracket narrowing is skipped).
fn unusual_tyres() -> Vec<MagicFormula> {
    let mut low_c = book();
    low_c.lateral.pcy1 = 0.9;
    let mut positive_e = book();
    positive_e.lateral.pey1 = 0.6;
    positive_e.lateral.pey2 = 0.0;
    let mut unit_e = book();
    unit_e.lateral.pey1 = 1.5;
    unit_e.lateral.pey2 = 0.0;
    unit_e.lateral.pey3 = 0.0;
    unit_e.lateral.pey4 = 0.0;
    vec![low_c, positive_e, unit_e]
}

#[test]
fn inverse_of_forward_for_unusual_shapes() {
    for (k, tire) in unusual_tyres().iter().enumerate() {
        for fz in [1500.0, 4000.0, 6500.0] {
            for fraction in [1e-9, 0.01, 0.3, 0.7, 0.99, -0.5, -0.999] {
                check_round_trip(tire, fz, 0.02, fraction);
            }
            // Beyond the extremum: saturated at that extremum's slip angle.
            let (alpha_peak, fy_peak) = tire.peak(fz, 0.02, true);
            let f = tire.factors(fz, 0.02);
            let inv = invert_lateral_force(tire, fz, 0.02, fy_peak + 0.1 * (fy_peak - f.svy));
            assert!(inv.saturated, "tyre {k} {fz}: {inv:?}");
            assert!(
                (inv.alpha_iso_rad - alpha_peak).abs() < 1e-7,
                "tyre {k}: {inv:?} vs {alpha_peak}"
            );
        }
    }
    // Cy < 1: the curve rises all the way to 90°.
    let (alpha_end, _) = unusual_tyres()[0].peak(4000.0, 0.0, true);
    let shy = unusual_tyres()[0].factors(4000.0, 0.0).shy;
    assert_eq!(alpha_end + shy, tire::SLIP_LIMIT_RAD);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// inverse ∘ forward is the identity over the whole unsaturated range, at loads from
    /// 300 N to 8 kN and cambers of ±6°, on both sides of the curve.
    #[test]
    fn inverse_of_forward_is_identity(
        fz in 300.0..8000.0f64,
        gamma in -0.1..0.1f64,
        fraction in -0.999999..0.999999f64,
    ) {
        check_round_trip(&book(), fz, gamma, fraction);
    }

    /// The inverse is continuous in the target where not saturated: close targets give close
    /// slip angles, with the slope 1/Fy'(α).
    #[test]
    fn inverse_is_continuous_in_target(
        fz in 500.0..8000.0f64,
        fraction in -0.95..0.95f64,
    ) {
        let tire = book();
        let alpha = alpha_at(&tire, fz, 0.0, fraction);
        let target = tire.lateral_force(fz, alpha, 0.0);
        let slope = central_difference(|a| tire.lateral_force(fz, a, 0.0), alpha, 1e-6);
        // Central difference of the inverse: its error is O(df²·α'''), far below 1e-3 here.
        let df = 1e-6 * fz; // small enough for the curvature of α(Fy) near the peak
        let a = invert_lateral_force(&tire, fz, 0.0, target - df);
        let b = invert_lateral_force(&tire, fz, 0.0, target + df);
        let expected = 2.0 * df / slope;
        let got = b.alpha_iso_rad - a.alpha_iso_rad;
        prop_assert!((got - expected).abs() < 1e-3 * expected.abs(), "{} vs {}", got, expected);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The inverse is continuous in load and camber where not saturated: shrinking the
    /// perturbation tenfold shrinks the change of slip angle about tenfold (no jumps).
    #[test]
    fn inverse_is_continuous_in_load_and_camber(
        fz in 500.0..8000.0f64,
        gamma in -0.08..0.08f64,
        fraction in -0.9..0.9f64,
    ) {
        let tire = book();
        let target = tire.lateral_force(fz, alpha_at(&tire, fz, gamma, fraction), gamma);
        let at = |dfz: f64, dgamma: f64| {
            invert_lateral_force(&tire, fz + dfz, gamma + dgamma, target).alpha_iso_rad
        };
        let base = at(0.0, 0.0);
        // The inverse is exact to a few ulp of the force; in slip that is those ulp over the
        // curve's slope, which grows toward the peak where the slope vanishes (a case at
        // 76 % of the peak slip differed by 3e-12 rad, beyond a fixed 1e-12).
        let slope = tire.factors(fz, gamma).slope(base).abs();
        let noise = 1e-12 + 16.0 * f64::EPSILON * target.abs().max(1.0) / slope;
        for (dfz, dgamma) in [(1e-2, 0.0), (0.0, 1e-6)] {
            let big = (at(dfz, dgamma) - base).abs();
            let small = (at(dfz / 10.0, dgamma / 10.0) - base).abs();
            prop_assert!(big.is_finite() && big < 1e-2, "{}", big);
            prop_assert!(small <= 0.12 * big + noise, "{} vs {} (noise {})", small, big, noise);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Any finite input, however far outside the tyre's range, gives an answer without a
    /// panic: a finite slip angle within 90° of αy = 0 and a consistent residual.
    #[test]
    fn inverse_never_panics(
        fz in -1e3..1e6f64,
        gamma in -1.0..1.0f64,
        target in -1e6..1e6f64,
    ) {
        let tire = book();
        let inv = invert_lateral_force(&tire, fz, gamma, target);
        prop_assert!(inv.alpha_iso_rad.is_finite(), "{:?}", inv);
        let shy = tire.factors(fz, gamma).shy;
        prop_assert!((inv.alpha_iso_rad + shy).abs() <= tire::SLIP_LIMIT_RAD + 1e-12);
        let fy = tire.lateral_force(fz, inv.alpha_iso_rad, gamma);
        prop_assert_eq!(inv.residual_n, fy - target);
    }
}

#[test]
fn saturation_beyond_the_peak() {
    let tire = book();
    for (fz, gamma) in [(2000.0, 0.0), (4000.0, 0.0), (6000.0, 0.05)] {
        for positive in [true, false] {
            let (alpha_peak, fy_peak) = tire.peak(fz, gamma, positive);
            let f = tire.factors(fz, gamma);
            let beyond = fy_peak + (fy_peak - f.svy) * 0.25;
            let inv = invert_lateral_force(&tire, fz, gamma, beyond);
            assert!(inv.saturated, "{inv:?}");
            // Least squares by Brent's minimiser: √ε-level accuracy on a flat maximum.
            assert!(
                (inv.alpha_iso_rad - alpha_peak).abs() < 1e-7,
                "{inv:?} vs {alpha_peak}"
            );
            assert_relative_eq!(
                inv.shortfall_n,
                (beyond - fy_peak).abs(),
                max_relative = 1e-9
            );
            assert_relative_eq!(inv.residual_n, fy_peak - beyond, max_relative = 1e-9);
        }
    }
    let off = invert_lateral_force(&tire, 0.0, 0.0, 100.0);
    assert!(off.saturated && off.alpha_iso_rad == 0.0 && off.shortfall_n == 100.0);
    assert!(!invert_lateral_force(&tire, 0.0, 0.0, 0.0).saturated);
}

#[test]
fn inverse_is_continuous_across_the_peak() {
    // Fy(α) ≈ Fpeak + ½·Fy''·(α − αpeak)² near the peak, so a target ε below the peak is met
    // at |α − αpeak| ≈ √(2ε/|Fy''|); just above it the answer is αpeak itself.
    let tire = book();
    let fz = 4000.0;
    let (alpha_peak, fy_peak) = tire.peak(fz, 0.0, true);
    let h = 1e-4;
    let curvature = (tire.lateral_force(fz, alpha_peak + h, 0.0) - 2.0 * fy_peak
        + tire.lateral_force(fz, alpha_peak - h, 0.0))
        / (h * h);
    let above = invert_lateral_force(&tire, fz, 0.0, fy_peak * (1.0 + 1e-12));
    assert!(above.saturated);
    for eps in [1e-2, 1e-4, 1e-6] {
        let below = invert_lateral_force(&tire, fz, 0.0, fy_peak + eps); // Fy < 0 on this side
        assert!(!below.saturated);
        let predicted = (2.0 * eps / curvature.abs()).sqrt();
        let gap = (below.alpha_iso_rad - above.alpha_iso_rad).abs();
        assert!(
            (gap - predicted).abs() < 0.05 * predicted + 1e-7,
            "ε {eps}: gap {gap} vs {predicted}"
        );
        assert!(below.alpha_iso_rad < alpha_peak);
    }
}

#[test]
fn random_search_is_seeded_and_converges_slowly() {
    let tire = book();
    let (fz, target) = (4000.0, -2170.099672);
    let exact = invert_lateral_force(&tire, fz, 0.0, target).alpha_iso_rad;
    let a = random_search(&tire, fz, 0.0, target, 1000, (-0.3, 0.3), 42);
    assert_eq!(
        a,
        random_search(&tire, fz, 0.0, target, 1000, (-0.3, 0.3), 42)
    );
    assert!((-0.3..0.3).contains(&a));
    // Mean error over seeds shrinks roughly like range/N.
    let mean_error = |n: usize| {
        (0..50)
            .map(|seed| (random_search(&tire, fz, 0.0, target, n, (-0.3, 0.3), seed) - exact).abs())
            .sum::<f64>()
            / 50.0
    };
    let (e100, e10000) = (mean_error(100), mean_error(10_000));
    assert!(e100 > 20.0 * e10000, "{e100} vs {e10000}");
    assert!(e10000 < 1e-4 && e10000 > 1e-9, "{e10000}");
    assert!(random_search(&tire, fz, 0.0, target, 0, (-0.3, 0.3), 1).is_nan());
}

// ---------------------------------------------------------------- .tir files

#[test]
fn project_tir_file_is_the_book_set() {
    let props = parse_tir(TIR, "tire_205_60R15.tir").unwrap();
    assert_eq!(props.magic_formula, book());
    assert_eq!(props.fnomin_n, 4000.0);
    assert_eq!(props.vertical_stiffness_n_per_m, Some(200_000.0));
    assert_eq!(props.unloaded_radius_m, Some(0.313));
    let read = tire::read_tir(std::path::Path::new("studies/base/tire_205_60R15.tir")).unwrap();
    assert_eq!(read, props);
}

/// A minimal valid file in the given units, with the lateral keys of the book.
fn tir_with(units: &str, vertical: &str, extra_lateral: &str) -> String {
    format!(
        "[MDI_HEADER]\nFILE_TYPE = 'tir'\n[UNITS]\n{units}\n[MODEL]\nFITTYP = 61\n\
         [VERTICAL]\n{vertical}\n[LATERAL_COEFFICIENTS]\nPCY1 = 1.193\nPDY1 = -0.990\n\
         PDY2 = 0.145\nPDY3 = -11.23\nPEY1 = -1.003\nPEY2 = -0.537\nPEY3 = -0.083\n\
         PEY4 = -4.787\nPKY1 = -14.95\nPKY2 = 2.130\nPKY3 = -0.028\nPHY1 = 0.003\n\
         PHY2 = -0.001\nPVY1 = 0.045\nPVY2 = -0.024\nPVY3 = -0.532\nPVY4 = 0.039\n{extra_lateral}"
    )
}

#[test]
fn units_are_applied() {
    let text = tir_with(
        "LENGTH = 'mm'\nFORCE = 'kN'\nANGLE = 'radian'",
        "FNOMIN = 4.0\nVERTICAL_STIFFNESS = 0.2 $ kN/mm",
        "[DIMENSION]\nUNLOADED_RADIUS = 313",
    );
    let props = parse_tir(&text, "units.tir").unwrap();
    assert_relative_eq!(props.fnomin_n, 4000.0, max_relative = ALGEBRA_REL);
    assert_relative_eq!(
        props.magic_formula.fnomin,
        4000.0,
        max_relative = ALGEBRA_REL
    );
    assert_relative_eq!(
        props.vertical_stiffness_n_per_m.unwrap(),
        200_000.0,
        max_relative = ALGEBRA_REL
    );
    assert_relative_eq!(
        props.unloaded_radius_m.unwrap(),
        0.313,
        max_relative = ALGEBRA_REL
    );
    // Same force curve as the SI file.
    assert_relative_eq!(
        props.magic_formula.lateral_force(3000.0, 0.04, 0.0),
        book().lateral_force(3000.0, 0.04, 0.0),
        max_relative = ALGEBRA_REL
    );
}

#[test]
fn comments_quotes_case_and_unknown_entries() {
    let text = "$ header comment\n! another\n[MDI_HEADER]\nFILE_TYPE ='tir' $ trailing\n\
        COMMENT = 'costs $5 ! really'\n[model]\nProperty_File_Format = 'PAC2002' ! c\n\
        [SHAPE]\n{radial width}\n 1.0 0.0\n[UNKNOWN_STUFF]\nWHATEVER = not a number\n\
        [VERTICAL]\nfnomin = 4000$no space before comment\n\
        [SCALING_COEFFICIENTS]\nLMUY = 0.5\nLXAL = junk-but-unused\n\
        [LATERAL_COEFFICIENTS]\nPCY1=1.193\nPDY1 = -0.990\nPDY2 = 0.145\nPDY3 = -11.23\n\
        PEY1 = -1.003\nPEY2 = -0.537\nPEY3 = -0.083\nPEY4 = -4.787\nPKY1 = -14.95\n\
        PKY2 = 2.130\nPKY3 = -0.028\nPHY1 = 0.003\nPHY2 = -0.001\nPVY1 = 0.045\n\
        PVY2 = -0.024\nPVY3 = -0.532\nPVY4 = 0.039\nQSY1 = 0.01\n";
    let props = parse_tir(text, "c.tir").unwrap();
    assert_eq!(props.fnomin_n, 4000.0);
    assert_eq!(props.magic_formula.scaling.lmuy, 0.5);
    assert_eq!(props.magic_formula.lateral, book().lateral);
    assert_eq!(props.vertical_stiffness_n_per_m, None);
    // LMUY scales the peak: half the friction, half the peak force beyond SVy.
    let half = props.magic_formula.factors(4000.0, 0.0);
    let full = book().factors(4000.0, 0.0);
    assert_relative_eq!(half.dy, 0.5 * full.dy, max_relative = ALGEBRA_REL);
}

fn error_of(text: &str) -> String {
    parse_tir(text, "bad.tir").unwrap_err().to_string()
}

#[test]
fn missing_required_key_is_named() {
    let text = tir_with("", "FNOMIN = 4000", "").replace("PCY1 = 1.193\n", "");
    assert_eq!(
        error_of(&text),
        "bad.tir: [LATERAL_COEFFICIENTS]: missing required key PCY1"
    );
}

#[test]
fn non_numeric_value_names_key_and_line() {
    let text = tir_with("", "FNOMIN = 4000", "").replace("PDY2 = 0.145", "PDY2 = 0.1.45");
    let line = text.lines().position(|l| l.starts_with("PDY2")).unwrap() + 1;
    assert_eq!(
        error_of(&text),
        format!("bad.tir: line {line}, PDY2: expected a finite number, found `0.1.45`")
    );
    let text = tir_with("", "FNOMIN = 'heavy'", "");
    assert!(error_of(&text).contains(", FNOMIN: expected a finite number, found `heavy`"));
    let text = tir_with("", "FNOMIN = nan", "");
    assert!(error_of(&text).contains("FNOMIN: expected a finite number"));
}

#[test]
fn non_physical_values_are_rejected() {
    let text = tir_with("", "FNOMIN = 0", "");
    let line = text.lines().position(|l| l.starts_with("FNOMIN")).unwrap() + 1;
    assert_eq!(
        error_of(&text),
        format!("bad.tir: line {line}, FNOMIN: FNOMIN must be a positive load, found 0 N")
    );
    let text = tir_with("", "FNOMIN = 4000", "").replace("PDY1 = -0.990", "PDY1 = 0");
    assert!(
        error_of(&text).contains(", PDY1: the peak factor Dy"),
        "{}",
        error_of(&text)
    );
    let text = tir_with("", "FNOMIN = 4000", "").replace("PCY1 = 1.193", "PCY1 = -1");
    assert!(error_of(&text).contains(", PCY1: the shape factor Cy"));
    let text = tir_with("", "FNOMIN = 4000\nVERTICAL_STIFFNESS = -5", "");
    assert!(error_of(&text).contains(", VERTICAL_STIFFNESS: "));
}

#[test]
fn all_problems_are_listed_one_per_line() {
    let text = tir_with("FORCE = 'stone'", "FNOMIN = -1", "")
        .replace("PEY4 = -4.787\n", "")
        .replace("PKY2 = 2.130", "PKY2 = x");
    let message = error_of(&text);
    let lines: Vec<&str> = message.lines().collect();
    assert_eq!(lines.len(), 4, "{message}");
    assert!(lines.iter().all(|l| l.starts_with("bad.tir: ")));
    assert!(message.contains("FORCE: unknown unit `stone`"));
    assert!(message.contains("missing required key PEY4"));
    assert!(message.contains("PKY2: expected a finite number"));
    assert!(message.contains("FNOMIN must be a positive load"));
}

#[test]
fn unsupported_model_and_angle_units_are_rejected() {
    let text = tir_with("", "FNOMIN = 4000", "").replace("FITTYP = 61", "FITTYP = 5");
    assert!(error_of(&text).contains(", FITTYP: unsupported Magic Formula version `5`"));
    let text = tir_with("", "FNOMIN = 4000", "").replace("FITTYP = 61\n", "");
    assert_eq!(
        error_of(&text),
        "bad.tir: [MODEL]: missing PROPERTY_FILE_FORMAT = 'PAC2002' or FITTYP = 52, 61 or 62"
    );
    let text = tir_with("ANGLE = 'degree'", "FNOMIN = 4000", "");
    assert!(error_of(&text).contains(", ANGLE: unknown unit `degree`"));
    let text = tir_with("", "FNOMIN = 4000", "").replace("[UNITS]", "[UNITS");
    assert!(error_of(&text).contains("expected a section header"));
    let text = tir_with("LENGTH = 'meter", "FNOMIN = 4000", "");
    assert!(error_of(&text).contains("unterminated quoted string"));
}
