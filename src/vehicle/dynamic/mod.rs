//! The dynamic vehicle (docs/model-dynamic.md; `"model": "dynamic"` in the vehicle file): a rigid
//! chassis with lateral, yaw, roll and heave inertia at constant forward speed (pitch
//! neglected), the exact push-rod front corners of the quasi-static model, a roll-centre rear
//! axle, four compliant unilateral tires with the Magic Formula, optional tire relaxation,
//! front and rear anti-roll bars, progressive stops and stroke limits.
//!
//! `docs/model-dynamic.md` derives the equations; this module owns the dynamic run only and
//! shares the vehicle file, the corner linkage, the tire and the steering with the
//! quasi-static model.

pub mod columns;
pub mod eval;
pub mod linear;
pub mod model;
pub mod run;
pub mod spec;

pub use columns::COLUMNS;
pub use eval::{DynOutputs, DynState, DynStatics, WHEELS};
pub use linear::{LinearYawRoll, yaw_roll};
pub use model::DynamicModel;
pub use run::{DynamicMetrics, Row, WheelMetrics, simulate};
pub use spec::{DynamicSpec, LateralTireModel, ModelKind, TurnModel, VsaAxles};
