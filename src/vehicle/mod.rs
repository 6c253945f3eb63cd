//! The vehicle: file format, validated model, corner linkage, steering, manoeuvres, test
//! tracks and the path-following driver; its two models as siblings, the paper's
//! [`quasi_static`] roll-plane model and the [`dynamic`] vehicle, around one [`run`](mod@run)
//! skeleton (statuses, observers, common metrics) and the explicit [`integrate`] methods.

pub mod columns;
pub mod corner;
pub mod critical;
pub mod driver;
pub mod dynamic;
pub mod integrate;
pub mod manoeuvre;
pub mod metrics;
pub mod model;
pub mod network;
pub mod profile;
pub mod quasi_static;
pub mod run;
pub mod spec;
pub mod steering;
pub mod track;

pub use critical::run;
pub use metrics::Metrics;
pub use model::{GRAVITY, VehicleModel};
pub use quasi_static::{State, StepOutputs};
pub use run::{RunOutcome, RunStatus, simulate};
pub use spec::VehicleSpec;
