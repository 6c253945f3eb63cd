//! The roll-plane vehicle: file format, validated model, corner linkage, steering, the
//! quasi-static step and the double-lane-change run; manoeuvres, test tracks and the
//! path-following driver.

pub mod columns;
pub mod corner;
pub mod critical;
pub mod driver;
pub mod dynamic;
pub mod manoeuvre;
pub mod metrics;
pub mod model;
pub mod network;
pub mod sim;
pub mod spec;
pub mod steering;
pub mod step;
pub mod track;

pub use critical::run;
pub use model::{GRAVITY, VehicleModel};
pub use sim::{Metrics, RunOutcome, RunStatus, simulate};
pub use spec::VehicleSpec;
pub use step::{State, StepOutputs};
