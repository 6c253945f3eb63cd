//! Tyre force models: the lateral pure-slip Magic Formula (MF 5.2 / PAC2002 and the simple
//! B, C, D, E form), the tire law both vehicle models use ([`TireLaw`]), `.tir` property files, the inverse (slip angle for a wanted force) and
//! the paper's random search as a reference.
//!
//! Everything here is in the ISO sign of the tyre file except [`slip`], which converts to the
//! vehicle's sign in one place. This module computes; it prints nothing (except the CLI
//! handlers in `cli`).

mod inverse;
mod law;
mod magic_formula;
mod random_search;
pub mod slip;
mod tir;

pub use inverse::{Inversion, invert_lateral_force};
pub use law::{SideTire, TireLaw, cornering_stiffness};
pub use magic_formula::{
    CurveMemo, InclinedTire, LateralCoefficients, LateralFactors, LateralTire, MagicFormula,
    SLIP_LIMIT_RAD, ScalingCoefficients, SimpleMagicFormula,
};
pub use random_search::random_search;
pub use tir::{TireProperties, parse_tir, read_tir};
