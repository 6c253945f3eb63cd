//! Planar mechanism files (issue 2): the file format, its validation into a Davies network,
//! and the analysis the `mechanism` command prints.
//!
//! `spec` mirrors the JSON file; `validate` turns it into a [`Mechanism`] (network, inputs,
//! static specification, loads, points) with every error located by JSON pointer; `analysis`
//! solves it at its pose into a typed [`MechanismReport`] and renders that as JSON text.
//! Nothing here prints; the command layer does.

mod analysis;
mod spec;
mod validate;

pub use analysis::{
    CouplingActions, MechanismReport, OkMarker, PerFreedom, StatusDetail, StatusEntry,
    StatusReport, analyse_file,
};
pub use validate::{MAX_BODIES, MAX_COUPLINGS, Mechanism};
