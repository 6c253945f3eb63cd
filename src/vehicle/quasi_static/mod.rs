//! The paper's quasi-static roll-plane model (docs/model.md): a massless push-rod linkage on
//! each side whose positions are solved exactly, tire forces from the Magic Formula at the
//! slip angles that balance the kinematic turn, normal forces from the whole vehicle's
//! balance, and a first-order strut equation (the damper takes what the springs do not).
//!
//! [`step`] is one evaluation, [`run`] the time stepping and the model's own metrics; the run
//! loop's shared parts (statuses, observers, common metrics) are `vehicle::run`'s.

pub mod columns;
pub mod run;
pub mod step;

pub use columns::COLUMNS;
pub use run::{Row, simulate};
pub use step::{State, StepOutputs};
