//! # pushrod
//!
//! Roll-plane simulation and design studies of a push-rod double-wishbone front suspension
//! with a variable stiffness actuator (VSA), after Bernardi, Simas and Vieira (COBEM 2023).
//!
//! ## Conventions
//! - SI units inside the code (m, kg, s, N, rad); other units only in file keys that say so
//!   (`speed_kph`, `steer_deg`), converted once at the input boundary.
//! - Vehicle frame ISO 8855: x forward, y left, z up. The roll plane is (y, z); rotations are
//!   about +x. Positive roll lifts the left side. The double lane change turns left first.
//! - Screws are written at the origin: twist `[ω; v]`, wrench `[M; F]` (moment first).
//! - Magic Formula files use ISO slip; the vehicle's slip angle is positive toward the turn.
//!
//! ## Architecture
//! See `ARCHITECTURE.md` for the module graph and its rule.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod cli;
pub mod davies;
pub mod error;
pub mod format;
pub mod fsio;
pub mod json;
pub mod mechanism;
pub mod nsga2;
pub mod numerics;
pub mod pareto;
pub mod qp;
pub mod report;
pub mod rng;
pub mod screw;
pub mod study;
pub mod tire;
pub mod units;
pub mod vehicle;

pub use error::{Error, InputError, Result};
