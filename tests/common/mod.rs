//! Shared fixtures and tolerances for the integration tests and benchmarks: the paper
//! vehicle, the Davies oracle mechanisms and a two-sided roll-plane linkage like docs/model.md
//! (*The linkage*); in `cli`, the harness of the tests that run the binary.

#![allow(dead_code)]

pub mod cli;

use std::path::{Path, PathBuf};

use pushrod::davies::{Freedom, FreedomRef, Network, NetworkBuilder};
use pushrod::vehicle::VehicleModel;
use serde_json::Value;

/// Closed-form algebra: round-off only.
pub const TOL_ALGEBRA: f64 = 1e-12;
/// Central finite differences with step ~∛ε·scale: truncation + round-off ≈ 1e-9 relative.
pub const TOL_FD: f64 = 1e-6;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The shipped paper vehicle file.
pub fn paper_vehicle_path() -> PathBuf {
    root().join("studies/base/peugeot307_paper.json")
}

/// The paper vehicle document.
pub fn paper_document() -> Value {
    pushrod::json::read_value(&paper_vehicle_path()).expect("paper vehicle reads")
}

/// The paper vehicle with JSON-pointer patches applied.
pub fn vehicle_with(patches: &[(&str, Value)]) -> VehicleModel {
    let mut doc = paper_document();
    for (pointer, value) in patches {
        pushrod::json::set_pointer(&mut doc, pointer, value.clone()).expect("patch applies");
    }
    let base = paper_vehicle_path();
    VehicleModel::from_document(
        &doc,
        "test vehicle",
        base.parent().unwrap_or(Path::new(".")),
    )
    .unwrap_or_else(|e| panic!("test vehicle is valid: {e}"))
}

/// Four-bar of `tests/data/davies.md` at crank angle 60° (upper branch).
pub const B4: [f64; 2] = [1.0, 1.732_050_807_568_877_2];
/// Coupler–rocker pivot of the four-bar.
pub const C4: [f64; 2] = [4.830_950_434_138_013, 2.882_624_043_472_518];

/// Four-bar network with the oracle's edges; `tree` chooses the branches.
pub fn four_bar(tree: Option<&[&str]>) -> Network {
    four_bar_with(B4, C4, false, tree)
}

/// Four-bar with crank angle `theta` (rad), upper branch.
pub fn four_bar_at(theta: f64) -> Network {
    let (b, c) = four_bar_points(theta);
    four_bar_with(b, c, false, None)
}

/// Four-bar with pivots B, C; `reverse_b` turns edge b into coupler→crank.
pub fn four_bar_with(b: [f64; 2], c: [f64; 2], reverse_b: bool, tree: Option<&[&str]>) -> Network {
    let (tail_b, head_b) = if reverse_b {
        ("coupler", "crank")
    } else {
        ("crank", "coupler")
    };
    let mut builder = NetworkBuilder::new()
        .body("ground")
        .body("crank")
        .body("coupler")
        .body("rocker")
        .revolute("a", "ground", "crank", [0.0, 0.0])
        .revolute("b", tail_b, head_b, b)
        .revolute("c", "coupler", "rocker", c)
        .revolute("d", "ground", "rocker", [4.0, 0.0]);
    if let Some(t) = tree {
        builder = builder.tree(t);
    }
    builder.build().expect("valid four-bar")
}

/// Pivots B and C of the four-bar (crank 2, coupler 4, rocker 3, ground 4) at crank `theta`.
pub fn four_bar_points(theta: f64) -> ([f64; 2], [f64; 2]) {
    let b = [2.0 * theta.cos(), 2.0 * theta.sin()];
    let (dx, dy) = (4.0 - b[0], -b[1]);
    let d = dx.hypot(dy);
    let a = (16.0 - 9.0 + d * d) / (2.0 * d);
    let h = (16.0 - a * a).sqrt();
    let (mx, my) = (b[0] + a * dx / d, b[1] + a * dy / d);
    let c1 = [mx + h * dy / d, my - h * dx / d];
    let c2 = [mx - h * dy / d, my + h * dx / d];
    (b, if c1[1] > c2[1] { c1 } else { c2 })
}

/// Rocker angle (rad) of the four-bar at crank `theta`: direction of DC.
pub fn rocker_angle(theta: f64) -> f64 {
    let (_, c) = four_bar_points(theta);
    (c[1]).atan2(c[0] - 4.0)
}

/// Slider-crank of the oracle (r = 1, l = 3) at crank `theta`; `prismatic_dir` sets the
/// slide direction (±(1, 0)).
pub fn slider_crank(theta: f64, prismatic_dir: [f64; 2]) -> Network {
    let a = [theta.cos(), theta.sin()];
    let bx = a[0] + (9.0 - a[1] * a[1]).sqrt();
    NetworkBuilder::new()
        .body("ground")
        .body("crank")
        .body("rod")
        .body("slider")
        .revolute("a", "ground", "crank", [0.0, 0.0])
        .revolute("b", "crank", "rod", a)
        .revolute("c", "rod", "slider", [bx, 0.0])
        .prismatic("d", "ground", "slider", [bx, 0.0], prismatic_dir)
        .build()
        .expect("valid slider-crank")
}

/// Freedom 0 of coupling `name`.
pub fn fr(net: &Network, name: &str) -> FreedomRef {
    FreedomRef {
        coupling: net.coupling_index(name).expect("known coupling"),
        freedom: 0,
    }
}

/// Left-side default hardpoints of docs/model.md, *The linkage* (y, z in m).
pub const HARDPOINTS: [(&str, [f64; 2]); 10] = [
    ("lca_inner", [0.25, 0.13]),
    ("lca_outer", [0.66, 0.11]),
    ("uca_inner", [0.32, 0.37]),
    ("uca_outer", [0.62, 0.39]),
    ("contact", [0.70, 0.0]),
    ("pushrod_lca", [0.5985, 0.1130]),
    ("pushrod_rocker", [0.40, 0.58]),
    ("rocker_pivot", [0.2527, 0.5174]),
    ("strut_rocker", [0.2770, 0.7159]),
    ("strut_chassis", [0.0587, 0.7426]),
];

fn hp(name: &str, side: f64) -> [f64; 2] {
    let p = HARDPOINTS
        .iter()
        .find(|h| h.0 == name)
        .expect("hardpoint")
        .1;
    [side * p[0], p[1]]
}

/// The roll-plane linkage of docs/model.md (*The linkage*): chassis free, per side LCA, UCA,
/// upright, push rod, rocker, strut cylinder and rod (prismatic), tire contact as revolute +
/// lateral prismatic. 16 bodies, 22 couplings, 24 freedoms, mobility 3. With `one_side`, the
/// chassis is the ground and only the left side without the tire is built: 8 bodies, 10
/// couplings.
pub fn roll_plane(one_side: bool) -> Network {
    let mut b = NetworkBuilder::new().body("ground");
    let chassis = if one_side { "ground" } else { "chassis" };
    if !one_side {
        b = b.body("chassis");
    }
    let sides: &[(&str, f64)] = if one_side {
        &[("l", 1.0)]
    } else {
        &[("l", 1.0), ("r", -1.0)]
    };
    for &(s, sign) in sides {
        let n = |x: &str| format!("{x}_{s}");
        for body in ["lca", "uca", "upright", "pushrod", "rocker", "cyl", "rod"] {
            b = b.body(&n(body));
        }
        let strut = {
            let (a, c) = (hp("strut_rocker", sign), hp("strut_chassis", sign));
            [c[0] - a[0], c[1] - a[1]]
        };
        b = b
            .revolute(&n("ch_lca"), chassis, &n("lca"), hp("lca_inner", sign))
            .revolute(&n("ch_uca"), chassis, &n("uca"), hp("uca_inner", sign))
            .revolute(&n("lbj"), &n("lca"), &n("upright"), hp("lca_outer", sign))
            .revolute(&n("ubj"), &n("uca"), &n("upright"), hp("uca_outer", sign))
            .revolute(
                &n("pr_lca"),
                &n("lca"),
                &n("pushrod"),
                hp("pushrod_lca", sign),
            )
            .revolute(
                &n("pr_rk"),
                &n("pushrod"),
                &n("rocker"),
                hp("pushrod_rocker", sign),
            )
            .revolute(
                &n("rk_pivot"),
                chassis,
                &n("rocker"),
                hp("rocker_pivot", sign),
            )
            .revolute(
                &n("rk_cyl"),
                &n("rocker"),
                &n("cyl"),
                hp("strut_rocker", sign),
            )
            .prismatic(
                &n("strut"),
                &n("cyl"),
                &n("rod"),
                hp("strut_rocker", sign),
                strut,
            )
            .revolute(&n("rod_ch"), &n("rod"), chassis, hp("strut_chassis", sign));
        if !one_side {
            let c = hp("contact", sign);
            b = b.composite(
                &n("tire"),
                "ground",
                &n("upright"),
                vec![
                    Freedom::Revolute { at: c },
                    Freedom::Prismatic {
                        at: c,
                        direction: [1.0, 0.0],
                    },
                ],
            );
        }
    }
    b.build().expect("valid roll-plane linkage")
}
