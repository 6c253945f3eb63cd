//! Davies engine against independent truths: the oracle cases of `tests/data/davies.md`,
//! closed forms, virtual power, and structural identities (Q·Bᵀ = 0, tree independence, edge
//! reversal).

use crate::common::*;
use nalgebra::DMatrix;
use pushrod::davies::{
    Closure, FreedomRef, Friction, KinematicSolver, Load, NetworkBuilder, Redundancy, Rule,
    StaticSolver, StaticSpec, Status, rank,
};
use pushrod::error::Error;
use pushrod::rng::SplitMix64;
use pushrod::screw::{Twist, Wrench};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn four_bar_circuit_and_cut_set_matrices_match_the_oracle() {
    let net = four_bar(Some(&["a", "b", "d"]));
    let g = net.graph();
    assert_eq!(g.b, DMatrix::from_row_slice(1, 4, &[1.0, 1.0, 1.0, -1.0]));
    let q = DMatrix::from_row_slice(
        3,
        4,
        &[1.0, 0.0, -1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, 1.0, 1.0],
    );
    // Cut-set rows are ordered by branch; the oracle lists branches a, b, d.
    let mut ours = DMatrix::zeros(3, 4);
    for (row, name) in ["a", "b", "d"].iter().enumerate() {
        let e = net.coupling_index(name).unwrap();
        let i = g.branches.iter().position(|&x| x == e).unwrap();
        ours.set_row(row, &g.q.row(i));
    }
    assert_eq!(ours, q);
    assert_eq!(&g.q * g.b.transpose(), DMatrix::zeros(3, 1));
    let m = net.motion_matrix();
    let expected = DMatrix::from_row_slice(
        3,
        4,
        &[
            1.0,
            1.0,
            1.0,
            -1.0,
            0.0,
            1.732050808,
            2.882624043,
            0.0,
            0.0,
            -1.0,
            -4.830950434,
            4.0,
        ],
    );
    assert!((&m - expected).abs().max() < 1e-9, "{m}");
    assert_eq!(rank(&m), 3);
    assert_eq!(net.freedom_count() - rank(&m), 1);
}

#[test]
fn q_times_b_transpose_vanishes_on_every_tree_of_a_larger_network() {
    let net = roll_plane(false);
    let g = net.graph();
    assert_eq!((g.bodies, g.edges.len(), g.circuits()), (16, 22, 7));
    assert_eq!(&g.q * g.b.transpose(), DMatrix::zeros(15, 7));
    assert_eq!(net.freedom_count() - rank(&net.motion_matrix()), 3);
}

#[test]
fn four_bar_kinematics_match_the_oracle_and_the_closed_form() {
    let net = four_bar(None);
    let mut kin = KinematicSolver::new(&net, &[fr(&net, "a")]);
    let k = kin.solve(&net, &[1.0]);
    assert_eq!(k.status, Status::Ok);
    let phi = &k.phi;
    assert!(close(phi[1], -1.143090952, 1e-9), "{}", phi[1]);
    assert!(close(phi[2], 0.686836568, 1e-9));
    assert!(close(phi[3], 0.543745617, 1e-9));
    assert!(close(k.body_twists[2].omega(), -0.143090952, 1e-9));
    // ω4/ω2 = L2 sin(θ3 − θ2) / (L4 sin(θ3 − θ4)).
    let (b, c) = (B4, C4);
    let t3 = (c[1] - b[1]).atan2(c[0] - b[0]);
    let t4 = c[1].atan2(c[0] - 4.0);
    let t2 = 60f64.to_radians();
    assert!(close(t3.to_degrees(), 16.716916852, 1e-8));
    assert!(close(t4.to_degrees(), 73.919748556, 1e-8));
    let ratio = 2.0 * (t3 - t2).sin() / (3.0 * (t3 - t4).sin());
    assert!(close(phi[3], ratio, 1e-12), "{} vs {ratio}", phi[3]);
    // Velocity of C from the rocker and from the coupler agree (it is a shared point).
    let vr = k.point_velocity(3, c);
    let vc = k.point_velocity(2, c);
    assert!(close(vr[0], vc[0], 1e-12) && close(vr[1], vc[1], 1e-12));
}

/// Pin force at C from the coupler's two-force condition and the rocker's moment balance.
fn four_bar_pin_force(m: f64) -> [f64; 2] {
    let (b, c) = (B4, C4);
    let l = (c[0] - b[0]).hypot(c[1] - b[1]);
    let u = [(c[0] - b[0]) / l, (c[1] - b[1]) / l];
    // Coupler on rocker: f·u at C. Rocker about D: (C − D) × f·u + M = 0.
    let arm = (c[0] - 4.0) * u[1] - c[1] * u[0];
    let f = -m / arm;
    [f * u[0], f * u[1]]
}

#[test]
fn four_bar_statics_match_the_oracle_and_virtual_power() {
    let net = four_bar(None);
    let mut st = StaticSolver::new(&net, StaticSpec::actuators(vec![fr(&net, "a")]));
    let rocker = net.body_index("rocker").unwrap();
    let s = st.solve(&net, &[], &[Load::moment(rocker, -10.0)]);
    assert_eq!(s.status, Status::Ok);
    assert_eq!(s.rule, Rule::Determinate);
    assert_eq!(s.rank, 9);
    assert!(s.residual < 1e-12);
    // Virtual power: T_a·ω2 + M·ω4 = 0.
    let mut kin = KinematicSolver::new(&net, &[fr(&net, "a")]);
    let w4 = kin.solve(&net, &[1.0]).phi[3];
    assert!(close(s.actuators[0], 10.0 * w4, 1e-12));
    assert!(close(s.actuators[0], 5.437456, 1e-6));
    let f = four_bar_pin_force(-10.0);
    assert!(close(f[0], -3.797863, 1e-6) && close(f[1], -1.140636, 1e-6));
    // a, b, c carry (−3.797863, −1.140636); d carries the opposite (edge 0→3).
    for (name, sign) in [("a", 1.0), ("b", 1.0), ("c", 1.0), ("d", -1.0)] {
        let r = net.constraints_of(net.coupling_index(name).unwrap());
        let (fx, fy) = (s.reactions[r.start], s.reactions[r.start + 1]);
        assert!(close(fx, sign * f[0], 1e-9), "{name}: {fx}");
        assert!(close(fy, sign * f[1], 1e-9), "{name}: {fy}");
    }
}

#[test]
fn slider_crank_kinematics_match_the_oracle_and_the_closed_form() {
    let theta = 30f64.to_radians();
    let net = slider_crank(theta, [1.0, 0.0]);
    let mut kin = KinematicSolver::new(&net, &[fr(&net, "a")]);
    let k = kin.solve(&net, &[1.0]);
    assert_eq!(k.status, Status::Ok);
    let (r, l) = (1.0, 3.0);
    let v = -r
        * (theta.sin()
            + r * theta.sin() * theta.cos() / (l * l - (r * theta.sin()).powi(2)).sqrt());
    assert!(close(k.phi[3], v, 1e-12), "{} vs {v}", k.phi[3]);
    assert!(close(k.phi[3], -0.646385011, 1e-9));
    assert!(close(k.phi[1], -1.292770022, 1e-9));
    assert!(close(k.phi[2], 0.292770022, 1e-9));
}

#[test]
fn revolute_and_prismatic_signs_are_consistent() {
    // A slider-crank checks the prismatic column against the revolute ones: the slide's
    // twist [0; d] must give the closed-form slider speed, and a force along d on it must
    // balance the crank torque by virtual power.
    let theta = 30f64.to_radians();
    let v = -(theta.sin() + theta.sin() * theta.cos() / (9.0 - theta.sin().powi(2)).sqrt());
    for dir in [[1.0, 0.0], [-1.0, 0.0]] {
        let net = slider_crank(theta, dir);
        let mut kin = KinematicSolver::new(&net, &[fr(&net, "a")]);
        let phi_d = kin.solve(&net, &[1.0]).phi[3];
        assert!(
            close(phi_d * dir[0], v, 1e-12),
            "slide rate {phi_d} along {dir:?}"
        );
        // Unknown crank torque, known slide force P along d: T·1 + P·φ_d = 0.
        let mut spec = StaticSpec::actuators(vec![fr(&net, "a")]);
        spec.known = vec![fr(&net, "d")];
        let mut st = StaticSolver::new(&net, spec);
        let s = st.solve(&net, &[250.0], &[]);
        assert_eq!(s.status, Status::Ok);
        assert!(
            close(s.actuators[0], -250.0 * phi_d, 1e-9),
            "{}",
            s.actuators[0]
        );
    }
    // The wrong sign (a prismatic twist of [0; −d]) breaks the slider-crank: the circuit law
    // with that column gives the opposite slider speed.
    let net = slider_crank(theta, [1.0, 0.0]);
    let mut m = net.motion_matrix();
    m.column_mut(3).neg_mut();
    let a_s = m.columns(1, 3).into_owned();
    let rhs = -m.column(0).into_owned();
    let x = a_s.lu().solve(&rhs).unwrap();
    assert!(
        !close(x[2], v, 1e-3),
        "the wrong sign must not reproduce the slider speed"
    );
    // And the unit screws themselves: revolute [1; y; −x], prismatic [0; d].
    assert_eq!(Twist::revolute([2.0, 3.0]).0.as_slice(), &[1.0, 3.0, -2.0]);
    assert_eq!(Twist::prismatic([0.0, 2.0]).0.as_slice(), &[0.0, 0.0, 1.0]);
    assert_eq!(
        Wrench::force([2.0, 3.0], [1.0, 0.0]).0.as_slice(),
        &[-3.0, 1.0, 0.0]
    );
}

#[test]
fn answers_do_not_depend_on_the_spanning_tree() {
    let trees: [&[&str]; 3] = [&["a", "b", "d"], &["a", "b", "c"], &["b", "c", "d"]];
    let mut first: Option<(Vec<f64>, Vec<f64>)> = None;
    for t in trees {
        let net = four_bar(Some(t));
        let mut kin = KinematicSolver::new(&net, &[fr(&net, "a")]);
        let phi = kin.solve(&net, &[1.0]).phi.clone();
        let mut st = StaticSolver::new(&net, StaticSpec::actuators(vec![fr(&net, "a")]));
        let s = st.solve(&net, &[], &[Load::moment(3, -10.0)]);
        let mut all = s.reactions.clone();
        all.extend(&s.actuators);
        match &first {
            None => first = Some((phi, all)),
            Some((p0, a0)) => {
                for (x, y) in p0.iter().zip(&phi).chain(a0.iter().zip(&all)) {
                    assert!(close(*x, *y, 1e-10), "tree {t:?}: {x} vs {y}");
                }
            }
        }
    }
}

/// Velocities for strut rates and lateral slip, and statics with strut actuators, known
/// lateral tire forces and chassis loads, on the roll-plane linkage.
fn roll_plane_solve(net: &pushrod::davies::Network) -> (Vec<f64>, Vec<f64>) {
    let primaries = [fr(net, "strut_l"), fr(net, "strut_r"), slip(net, "tire_l")];
    let mut kin = KinematicSolver::new(net, &primaries);
    let k = kin.solve(net, &[0.01, -0.02, 0.03]);
    assert_eq!(k.status, Status::Ok);
    let phi = k.phi.clone();
    let (spec, known, loads) = roll_plane_statics(net);
    let mut st = StaticSolver::new(net, spec);
    let s = st.solve(net, &known, &loads);
    assert_eq!(s.status, Status::Ok, "{:?}", s.status);
    assert_eq!(s.rule, Rule::Determinate);
    let mut all = s.reactions.clone();
    all.extend(&s.actuators);
    (phi, all)
}

fn slip(net: &pushrod::davies::Network, tire: &str) -> FreedomRef {
    FreedomRef {
        coupling: net.coupling_index(tire).unwrap(),
        freedom: 1,
    }
}

fn roll_plane_statics(net: &pushrod::davies::Network) -> (StaticSpec, Vec<f64>, Vec<Load>) {
    let mut spec = StaticSpec::actuators(vec![fr(net, "strut_l"), fr(net, "strut_r")]);
    spec.known = vec![slip(net, "tire_l"), slip(net, "tire_r")];
    let known = vec![1200.0, 2300.0];
    let chassis = net.body_index("chassis").unwrap();
    // Weight and the lateral inertial load that balances the tire forces (the lateral
    // translation mode must carry no net load).
    let loads = vec![
        Load::force(chassis, [0.02, 0.5], [0.0, -4000.0]),
        Load::force(chassis, [0.0, 0.45], [-3500.0, 0.0]),
    ];
    (spec, known, loads)
}

#[test]
fn roll_plane_answers_do_not_depend_on_the_spanning_tree() {
    let base = roll_plane(false);
    let (phi0, s0) = roll_plane_solve(&base);
    // Rebuild the same network with the tree reaching the chassis through the right side.
    let mut branches: Vec<&str> = vec![
        "tire_r", "lbj_r", "ch_lca_r", "ch_uca_r", "pr_lca_r", "pr_rk_r", "rk_cyl_r", "strut_r",
        "ubj_l", "ch_uca_l", "lbj_l", "pr_lca_l", "pr_rk_l", "rk_cyl_l", "strut_l",
    ];
    branches.sort();
    let rebuilt = rebuild_with_tree(&base, &branches);
    assert_ne!(rebuilt.graph().branches, base.graph().branches);
    let (phi1, s1) = roll_plane_solve(&rebuilt);
    for (x, y) in phi0.iter().zip(&phi1).chain(s0.iter().zip(&s1)) {
        assert!((x - y).abs() <= 1e-9 * (1.0 + x.abs()), "{x} vs {y}");
    }
}

fn rebuild_with_tree(net: &pushrod::davies::Network, tree: &[&str]) -> pushrod::davies::Network {
    let mut b = NetworkBuilder::new();
    for name in net.body_names() {
        b = b.body(name);
    }
    for c in net.couplings() {
        let (t, h) = (&net.body_names()[c.tail], &net.body_names()[c.head]);
        b = b.composite(&c.name, t, h, c.freedoms.clone());
    }
    b.tree(tree).build().unwrap()
}

#[test]
fn reversing_an_edge_flips_exactly_its_magnitudes() {
    let net = four_bar(None);
    let reversed = four_bar_with(B4, C4, true, None);
    let solve = |n: &pushrod::davies::Network| {
        let mut kin = KinematicSolver::new(n, &[fr(n, "a")]);
        let phi = kin.solve(n, &[1.0]).phi.clone();
        let mut st = StaticSolver::new(n, StaticSpec::actuators(vec![fr(n, "a")]));
        let s = st.solve(n, &[], &[Load::moment(3, -10.0)]);
        (phi, s.reactions.clone(), s.actuators.clone())
    };
    let (p0, r0, a0) = solve(&net);
    let (p1, r1, a1) = solve(&reversed);
    for j in 0..4 {
        let sign = if j == 1 { -1.0 } else { 1.0 };
        assert!(close(p1[j], sign * p0[j], 1e-12), "phi {j}");
    }
    for j in 0..8 {
        let sign = if (2..4).contains(&j) { -1.0 } else { 1.0 };
        assert!(close(r1[j], sign * r0[j], 1e-12), "reaction {j}");
    }
    assert!(close(a1[0], a0[0], 1e-12));
}

#[test]
fn virtual_power_of_all_actions_vanishes_on_admissible_twists() {
    let net = roll_plane(false);
    let (spec, known, loads) = roll_plane_statics(&net);
    let mut st = StaticSolver::new(&net, spec.clone());
    let s = st.solve(&net, &known, &loads).clone();
    assert!(s.status.is_ok());
    let primaries = [
        fr(&net, "strut_l"),
        fr(&net, "strut_r"),
        slip(&net, "tire_l"),
    ];
    let mut kin = KinematicSolver::new(&net, &primaries);
    let mut rng = SplitMix64::new(11);
    for _ in 0..20 {
        let inputs = [
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        ];
        let k = kin.solve(&net, &inputs);
        // Every action (passive, actuator, known, load) on its edge's relative twist.
        let mut power = 0.0;
        let mut scale = 0.0;
        for c in 0..net.couplings().len() {
            let mut rel = Twist::default();
            for f in net.freedoms_of(c) {
                rel.0 += net.unit_twist(f).0 * k.phi[f];
            }
            for j in net.constraints_of(c) {
                let p = net.constraint_wrench(j).power(&rel) * s.reactions[j];
                power += p;
                scale += p.abs();
            }
        }
        for (a, r) in spec.actuators.iter().enumerate() {
            let f = net.freedom_index(*r);
            power += s.actuators[a] * k.phi[f];
            scale += (s.actuators[a] * k.phi[f]).abs();
        }
        for (a, r) in spec.known.iter().enumerate() {
            power += known[a] * k.phi[net.freedom_index(*r)];
        }
        for l in &loads {
            let p = l.wrench.power(&k.body_twists[l.body]);
            power += p;
            scale += p.abs();
        }
        assert!(power.abs() < 1e-9 * scale, "power {power} (scale {scale})");
    }
}

#[test]
fn loop_closure_removes_the_drift_of_the_velocity_solution() {
    let exact = (rocker_angle(120f64.to_radians()) - rocker_angle(60f64.to_radians())).to_degrees();
    assert!(close(exact, 38.383268, 1e-6), "{exact}");
    let total = [60f64.to_radians()];
    // Explicit Euler on the velocity solution alone (the oracle's scheme): every joint point
    // moves by its velocity times the step, the rocker angle accumulates ω4·h.
    let mut net = four_bar_at(60f64.to_radians());
    let mut kin = KinematicSolver::new(&net, &[fr(&net, "a")]);
    let h = total[0] / 60.0;
    let mut rocker = 0.0;
    for _ in 0..60 {
        let k = kin.solve(&net, &[h]).clone();
        rocker += k.phi[3];
        for (name, body) in [("b", 1), ("c", 3)] {
            let r = fr(&net, name);
            if let pushrod::davies::Freedom::Revolute { at } = net.freedom(r) {
                let v = k.point_velocity(body, at);
                net.set_freedom(
                    r,
                    pushrod::davies::Freedom::Revolute {
                        at: [at[0] + v[0], at[1] + v[1]],
                    },
                );
            }
        }
    }
    let drift = rocker.to_degrees() - exact;
    assert!((0.04..0.07).contains(&drift), "Euler drift {drift}°");
    // The engine's own predictor (exponential map) without correction also leaves the loop
    // open, by less.
    let mut net = four_bar_at(60f64.to_radians());
    let mut closure = Closure::new(&net, &[fr(&net, "a")]);
    let r = closure.drive(&mut net, &total, 60, false);
    let drift = closure.positions()[3].to_degrees() - exact;
    assert!(
        r.error > 1e-4,
        "without the corrector the loop opens: {}",
        r.error
    );
    assert!(drift.abs() > 1e-3, "predictor drift {drift}°");
    // With the Newton corrector after each step.
    let mut net = four_bar_at(60f64.to_radians());
    let mut closure = Closure::new(&net, &[fr(&net, "a")]);
    let r = closure.drive(&mut net, &total, 60, true);
    assert_eq!(r.status, Status::Ok);
    assert!(r.error < 1e-9, "closure error {}", r.error);
    let q = closure.positions();
    assert!(close(q[0], total[0], 1e-14));
    assert!(
        close(q[3].to_degrees(), exact, 1e-9),
        "{} vs {exact}",
        q[3].to_degrees()
    );
    // The moved geometry is the exact pose at 120°.
    let (b, c) = four_bar_points(120f64.to_radians());
    let at = |name: &str| match net.freedom(fr(&net, name)) {
        pushrod::davies::Freedom::Revolute { at } => at,
        _ => unreachable!(),
    };
    for (p, e) in [(at("b"), b), (at("c"), c)] {
        assert!(
            close(p[0], e[0], 1e-9) && close(p[1], e[1], 1e-9),
            "{p:?} vs {e:?}"
        );
    }
}

#[test]
fn loop_closure_holds_on_the_roll_plane_linkage() {
    let mut net = roll_plane(false);
    let primaries = [
        fr(&net, "strut_l"),
        fr(&net, "strut_r"),
        slip(&net, "tire_l"),
    ];
    let mut closure = Closure::new(&net, &primaries);
    let r = closure.drive(&mut net, &[-0.03, 0.02, 0.01], 10, true);
    assert_eq!(r.status, Status::Ok);
    assert!(r.error < 1e-9);
    // Link lengths are preserved: LCA inner to outer.
    let at = |name: &str| match net.freedom(fr(&net, name)) {
        pushrod::davies::Freedom::Revolute { at } => at,
        _ => unreachable!(),
    };
    let (i, o) = (at("ch_lca_l"), at("lbj_l"));
    assert!(close(
        (o[0] - i[0]).hypot(o[1] - i[1]),
        (0.41f64).hypot(0.02),
        1e-12
    ));
}

#[test]
fn minimum_actuator_effort_differs_from_minimum_of_all_reactions() {
    // A bar pivoted at the origin (torque T on the pivot) and held by a vertical strut from
    // (1, −1) to (1, 0) with force F: one equation T + F + M = 0 for two efforts.
    let net = NetworkBuilder::new()
        .body("ground")
        .body("bar")
        .body("cyl")
        .body("rod")
        .revolute("pivot", "ground", "bar", [0.0, 0.0])
        .revolute("foot", "ground", "cyl", [1.0, -1.0])
        .prismatic("strut", "cyl", "rod", [1.0, -1.0], [0.0, 1.0])
        .revolute("eye", "rod", "bar", [1.0, 0.0])
        .build()
        .unwrap();
    let actuators = vec![fr(&net, "pivot"), fr(&net, "strut")];
    let m = 6.0;
    let loads = [Load::moment(1, m)];
    let mut st = StaticSolver::new(&net, StaticSpec::actuators(actuators.clone()));
    let s = st.solve(&net, &[], &loads).clone();
    assert_eq!(s.rule, Rule::MinActuatorEffort);
    assert_eq!(s.status, Status::Ok);
    // By hand: minimise T² + F² on T + F = −M → T = F = −M/2. The pivot then carries the
    // strut's force (0, F) back: ground on bar = (0, −F)... the bar sees +F up at x = 1 from
    // the strut and the pivot reaction balances it.
    assert!(close(s.actuators[0], -m / 2.0, 1e-12), "{:?}", s.actuators);
    assert!(close(s.actuators[1], -m / 2.0, 1e-12));
    let pivot = net.constraints_of(0);
    assert!(close(s.reactions[pivot.start], 0.0, 1e-12));
    assert!(close(s.reactions[pivot.start + 1], m / 2.0, 1e-12));
    let mut spec = StaticSpec::actuators(actuators);
    spec.redundancy = Redundancy::MinAllActions;
    let mut st = StaticSolver::new(&net, spec);
    let all = st.solve(&net, &[], &loads);
    assert_eq!(all.rule, Rule::MinAllActions);
    assert!(all.residual < 1e-12);
    assert!(
        (all.actuators[0] - s.actuators[0]).abs() > 0.5,
        "{:?}",
        all.actuators
    );
    assert!(close(all.actuators[0] + all.actuators[1], -m, 1e-12));
}

/// A block on a flat contact (prismatic along x: normal force and contact moment), pushed by
/// a horizontal load P with weight W, with an actuator A and friction F_T on the slide.
fn block(mu: f64, bound: f64) -> (pushrod::davies::Network, StaticSolver) {
    let net = NetworkBuilder::new()
        .body("ground")
        .body("block")
        .prismatic("slide", "ground", "block", [0.0, 0.0], [1.0, 0.0])
        .build()
        .unwrap();
    let slide = fr(&net, "slide");
    let mut spec = StaticSpec::actuators(vec![slide]);
    spec.bounds = vec![(-bound, bound)];
    spec.friction = vec![Friction {
        freedom: slide,
        normal: net.constraints_of(0).start,
        mu,
    }];
    spec.unilateral = vec![net.constraints_of(0).start];
    spec.redundancy = Redundancy::ConstrainedQp;
    let st = StaticSolver::new(&net, spec);
    (net, st)
}

#[test]
fn constrained_qp_with_contact_and_friction_cone_matches_the_closed_form() {
    let (mu, w) = (0.6, 100.0);
    for p in [-150.0, -40.0, 0.0, 30.0, 60.0, 90.0, 200.0] {
        let (net, mut st) = block(mu, 1e6);
        let s = st.solve(&net, &[], &[Load::force(1, [0.0, 0.0], [p, -w])]);
        assert!(matches!(s.status, Status::Ok), "{:?}", s.status);
        assert_eq!(s.rule, Rule::ConstrainedQp);
        // Closed form: friction takes up to μW, the actuator the rest.
        let a = -p.signum() * (p.abs() - mu * w).max(0.0);
        let ft = -p - a;
        let tol = 1e-6 * (1.0 + p.abs());
        assert!(
            close(s.actuators[0], a, tol),
            "P = {p}: A = {} vs {a}",
            s.actuators[0]
        );
        assert!(
            close(s.friction[0], ft, tol),
            "P = {p}: F_T = {} vs {ft}",
            s.friction[0]
        );
        assert!(close(s.reactions[0], w, tol), "F_N = {}", s.reactions[0]);
        assert!(s.residual < 1e-6 * w);
    }
    // Actuator bound too small for the load: no feasible distribution.
    let (net, mut st) = block(mu, 10.0);
    let s = st.solve(&net, &[], &[Load::force(1, [0.0, 0.0], [200.0, -w])]);
    assert!(
        matches!(s.status, Status::Infeasible { .. }),
        "{:?}",
        s.status
    );
    // A load that lifts the block violates the unilateral contact.
    let (net, mut st) = block(mu, 1e6);
    let s = st.solve(&net, &[], &[Load::force(1, [0.0, 0.0], [0.0, 50.0])]);
    assert!(
        matches!(s.status, Status::Infeasible { .. }),
        "{:?}",
        s.status
    );
}

#[test]
fn physics_outcomes_are_statuses() {
    // No inputs: the four-bar's motion is not determined.
    let net = four_bar(None);
    let mut kin = KinematicSolver::new(&net, &[]);
    assert!(matches!(
        kin.solve(&net, &[]).status,
        Status::Underdetermined { missing: 1, .. }
    ));
    // A moment on the rocker and no actuator: the free mobility carries load.
    let mut st = StaticSolver::new(&net, StaticSpec::actuators(vec![]));
    let s = st.solve(&net, &[], &[Load::moment(3, -10.0)]);
    assert!(
        matches!(s.status, Status::Unbalanced { .. }),
        "{:?}",
        s.status
    );
    assert!(s.residual > 1.0);
    // Toggle pose: crank and coupler aligned (B on the line AC), the crank cannot drive.
    let theta = ((36.0f64 - 9.0 + 16.0) / (2.0 * 6.0 * 4.0)).acos(); // |AC| = 6 → C on circle
    let b = [2.0 * theta.cos(), 2.0 * theta.sin()];
    let c = [6.0 * theta.cos(), 6.0 * theta.sin()];
    assert!(close((c[0] - 4.0).hypot(c[1]), 3.0, 1e-12));
    let toggle = four_bar_with(b, c, false, None);
    // Crank and coupler in line put the rocker at a dead point: the rocker cannot drive.
    let mut kin = KinematicSolver::new(&toggle, &[fr(&toggle, "d")]);
    let status = &kin.solve(&toggle, &[1.0]).status;
    assert!(
        matches!(status, Status::Underdetermined { missing: 1, .. }),
        "{status:?}"
    );
    // The crank still drives it, with the rocker at rest.
    let mut kin = KinematicSolver::new(&toggle, &[fr(&toggle, "a")]);
    let k = kin.solve(&toggle, &[1.0]);
    assert!(k.status.is_ok() && k.phi[3].abs() < 1e-12, "{:?}", k.phi);
}

#[test]
fn invalid_networks_are_input_errors_naming_the_entry() {
    let cases: Vec<(NetworkBuilder, &str)> = vec![
        (
            NetworkBuilder::new()
                .body("g")
                .body("a")
                .revolute("j", "g", "zz", [0.0, 0.0]),
            "/couplings/0/head",
        ),
        (
            NetworkBuilder::new()
                .body("g")
                .body("a")
                .revolute("j", "g", "a", [0.0, 0.0])
                .revolute("j", "g", "a", [1.0, 0.0]),
            "/couplings/1/name",
        ),
        (
            NetworkBuilder::new().body("g").body("a").prismatic(
                "p",
                "g",
                "a",
                [0.0, 0.0],
                [0.0, 0.0],
            ),
            "/couplings/0/direction",
        ),
        (
            NetworkBuilder::new()
                .body("g")
                .body("a")
                .body("b")
                .revolute("j", "g", "a", [0.0, 0.0]),
            "/bodies/2",
        ),
        (NetworkBuilder::new().body("g").body("g"), "/bodies/1"),
    ];
    for (builder, location) in cases {
        match builder.build() {
            Err(Error::Input(e)) => assert_eq!(e.location, location, "{e}"),
            Err(other) => panic!("expected one input error at {location}, got {other}"),
            Ok(_) => panic!("expected an error at {location}"),
        }
    }
}

#[test]
fn fast_and_rank_revealing_static_paths_agree() {
    let net = roll_plane(false);
    let (spec, known, loads) = roll_plane_statics(&net);
    let mut st = StaticSolver::new(&net, spec);
    let fast = st.solve(&net, &known, &loads).clone();
    let ranked = st.solve_ranked(&net, &known, &loads).clone();
    assert_eq!(ranked.rank, net.constraint_count() + 2);
    assert!(ranked.residual < 1e-9 * 4000.0);
    for (x, y) in fast
        .reactions
        .iter()
        .chain(&fast.actuators)
        .zip(ranked.reactions.iter().chain(&ranked.actuators))
    {
        assert!((x - y).abs() <= 1e-9 * (1.0 + x.abs()), "{x} vs {y}");
    }
}

#[test]
fn composite_coupling_equals_its_series_expansion() {
    // The slider-crank with slider body and couplings c, d replaced by one composite
    // ground→rod coupling: slide along x at B, then the pin at B.
    let theta = 30f64.to_radians();
    let series = slider_crank(theta, [1.0, 0.0]);
    let a = [theta.cos(), theta.sin()];
    let bx = a[0] + (9.0 - a[1] * a[1]).sqrt();
    let composite = NetworkBuilder::new()
        .body("ground")
        .body("crank")
        .body("rod")
        .revolute("a", "ground", "crank", [0.0, 0.0])
        .revolute("b", "crank", "rod", a)
        .composite(
            "cd",
            "ground",
            "rod",
            vec![
                pushrod::davies::Freedom::Prismatic {
                    at: [bx, 0.0],
                    direction: [1.0, 0.0],
                },
                pushrod::davies::Freedom::Revolute { at: [bx, 0.0] },
            ],
        )
        .build()
        .unwrap();
    let solve = |n: &pushrod::davies::Network, load_body: usize| {
        let mut kin = KinematicSolver::new(n, &[fr(n, "a")]);
        let phi = kin.solve(n, &[1.0]).phi.clone();
        let mut st = StaticSolver::new(n, StaticSpec::actuators(vec![fr(n, "a")]));
        let s = st
            .solve(n, &[], &[Load::force(load_body, [bx, 0.0], [-100.0, 0.0])])
            .clone();
        assert_eq!(s.status, Status::Ok);
        (phi, s)
    };
    let (p0, s0) = solve(&series, 3);
    let (p1, s1) = solve(&composite, 2);
    assert!(close(p1[1], p0[1], 1e-12));
    assert!(close(p1[2], p0[3], 1e-12), "slide rate");
    // Pin rate: rod relative to the (non-rotating) slide = −(slider relative to rod).
    assert!(close(p1[3], -p0[2], 1e-12), "pin rate");
    assert!(close(s1.actuators[0], s0.actuators[0], 1e-9));
    // The composite's one constraint is the slide's normal force through B.
    let normal = s0.reactions[series.constraints_of(3).start];
    assert!(close(
        s1.reactions[composite.constraints_of(2).start],
        normal,
        1e-9
    ));
}

#[test]
fn move_to_reaches_an_absolute_crank_position() {
    let mut net = four_bar_at(60f64.to_radians());
    let mut closure = Closure::new(&net, &[fr(&net, "a")]);
    let r = closure.move_to(&mut net, &[-20f64.to_radians()], 8);
    assert_eq!(r.status, Status::Ok);
    let exact = rocker_angle(40f64.to_radians()) - rocker_angle(60f64.to_radians());
    assert!(close(closure.positions()[3], exact, 1e-11));
    let (_, c) = four_bar_points(40f64.to_radians());
    let p = closure.point_position(3, C4);
    assert!(close(p[0], c[0], 1e-10) && close(p[1], c[1], 1e-10));
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

    /// At any crank angle the rocker rate is the closed form and the crank torque balances
    /// the rocker moment by virtual power.
    #[test]
    fn four_bar_matches_closed_form_at_any_crank_angle(deg in 1.0f64..359.0, m in -50.0f64..50.0) {
        let theta = deg.to_radians();
        let net = four_bar_at(theta);
        let (b, c) = four_bar_points(theta);
        let mut kin = KinematicSolver::new(&net, &[fr(&net, "a")]);
        let k = kin.solve(&net, &[1.0]);
        proptest::prop_assert!(k.status.is_ok());
        let t3 = (c[1] - b[1]).atan2(c[0] - b[0]);
        let t4 = c[1].atan2(c[0] - 4.0);
        let ratio = 2.0 * (t3 - theta).sin() / (3.0 * (t3 - t4).sin());
        proptest::prop_assert!((k.phi[3] - ratio).abs() < 1e-9 * (1.0 + ratio.abs()));
        let w4 = k.phi[3];
        let mut st = StaticSolver::new(&net, StaticSpec::actuators(vec![fr(&net, "a")]));
        let s = st.solve(&net, &[], &[Load::moment(3, m)]);
        proptest::prop_assert!(s.status.is_ok());
        proptest::prop_assert!((s.actuators[0] + m * w4).abs() < 1e-9 * (1.0 + m.abs()));
    }
}

#[test]
fn loop_closure_drives_a_slider_crank_to_its_exact_position() {
    let x = |t: f64| t.cos() + (9.0 - t.sin().powi(2)).sqrt();
    let mut net = slider_crank(30f64.to_radians(), [1.0, 0.0]);
    let mut closure = Closure::new(&net, &[fr(&net, "a")]);
    let r = closure.drive(&mut net, &[100f64.to_radians()], 25, true);
    assert_eq!(r.status, Status::Ok);
    assert!(r.error < 1e-9);
    let slide = closure.positions()[3];
    let exact = x(130f64.to_radians()) - x(30f64.to_radians());
    assert!(close(slide, exact, 1e-10), "{slide} vs {exact}");
    // The slider-rod pin stays on the slide line.
    match net.freedom(fr(&net, "c")) {
        pushrod::davies::Freedom::Revolute { at } => {
            assert!(close(at[1], 0.0, 1e-10) && close(at[0], x(130f64.to_radians()), 1e-10))
        }
        _ => unreachable!(),
    }
}

#[test]
fn primary_candidates_determine_the_motion() {
    let net = roll_plane(false);
    assert_eq!(pushrod::davies::mobility(&net), 3);
    let primaries = pushrod::davies::primary_candidates(&net);
    assert_eq!(primaries.len(), 3);
    let refs: Vec<FreedomRef> = primaries
        .iter()
        .map(|&f| {
            let c = net.coupling_of_freedom(f);
            FreedomRef {
                coupling: c,
                freedom: f - net.freedoms_of(c).start,
            }
        })
        .collect();
    let mut kin = KinematicSolver::new(&net, &refs);
    assert_eq!(kin.solve(&net, &[0.1, 0.2, 0.3]).status, Status::Ok);
}

#[test]
fn constrained_qp_checks_limits_of_a_determinate_system() {
    let net = four_bar(None);
    let loads = [Load::moment(3, -10.0)];
    for (bound, feasible) in [(10.0, true), (5.0, false)] {
        let mut spec = StaticSpec::actuators(vec![fr(&net, "a")]);
        spec.redundancy = Redundancy::ConstrainedQp;
        spec.bounds = vec![(-bound, bound)];
        let mut st = StaticSolver::new(&net, spec);
        let s = st.solve(&net, &[], &loads);
        assert_eq!(s.rule, Rule::ConstrainedQp);
        if feasible {
            assert!(s.status.is_ok(), "{:?}", s.status);
            assert!(close(s.actuators[0], 5.437456, 1e-6), "{}", s.actuators[0]);
        } else {
            // T_a = 5.437 N·m is needed, only 5 N·m available.
            assert!(
                matches!(s.status, Status::Infeasible { .. }),
                "{:?}",
                s.status
            );
        }
    }
}
