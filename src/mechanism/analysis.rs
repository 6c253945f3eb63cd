//! The analysis of a validated [`Mechanism`] at its pose: ranks, mobility, velocities, actions
//! and statuses as a typed report, and its JSON text (the output of `pushrod mechanism`).
//!
//! Nothing here prints. Fields are declared in alphabetical order and maps are `BTreeMap`s, so
//! the JSON keys come out sorted whatever serde_json's map order.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::validate::Mechanism;
use crate::davies::{
    FreedomRef, KinematicSolver, Load, Network, StaticSolver, Status, mobility_counts,
    primary_candidates,
};
use crate::error::Result;
use crate::json::read_value;

/// Read, validate and analyse the mechanism file at `path`.
pub fn analyse_file(path: &Path) -> Result<MechanismReport> {
    let value = read_value(path)?;
    let mechanism = Mechanism::from_value(&value, &path.display().to_string())?;
    Ok(mechanism.analyse())
}

/// The analysis of a mechanism at its pose. Magnitudes are by coupling name (rad/s or m/s for
/// velocities; N or N·m for actions, of tail on head along the network's unit wrenches).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MechanismReport {
    /// Passive reactions and active efforts of each coupling.
    pub actions: BTreeMap<String, CouplingActions>,
    /// Solved actuator efforts by actuator key (`"name"` or `"name/k"`).
    pub actuators: BTreeMap<String, f64>,
    /// Number of action columns of \[ÂN\] minus its rank.
    pub degree_of_constraint: usize,
    /// Solved friction (tangential) actions by freedom key.
    pub friction: BTreeMap<String, f64>,
    /// Net mobility F − rank[M̂N].
    pub mobility: usize,
    /// Velocity (m/s, [x, y]) of each named point.
    pub points: BTreeMap<String, [f64; 2]>,
    /// Rank of the full action matrix \[ÂN\].
    pub rank_action: usize,
    /// Rank of the motion matrix [M̂N].
    pub rank_motion: usize,
    /// The redundancy rule the static solve used (`determinate`, `min_actuator_effort`, …).
    pub redundancy_rule: String,
    /// Norm of the cut-set-law residual (N, N·m).
    pub residual: f64,
    /// Overall status name: the kinematic status unless it is `ok`, else the static one.
    pub status: String,
    /// Both statuses with their messages.
    pub status_detail: StatusDetail,
    /// Freedom magnitudes of each coupling.
    pub velocities: BTreeMap<String, PerFreedom>,
}

impl MechanismReport {
    /// The report as pretty-printed JSON (two-space indent, no trailing newline).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a mechanism report always serialises")
    }
}

/// One value for a single-freedom coupling, a list (in series order) for a composite.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerFreedom {
    /// The value of a single-freedom coupling.
    One(f64),
    /// The values of a composite's freedoms.
    Many(Vec<f64>),
}

impl PerFreedom {
    fn of(v: &[f64]) -> Self {
        if v.len() == 1 {
            PerFreedom::One(v[0])
        } else {
            PerFreedom::Many(v.to_vec())
        }
    }
}

/// The actions of one coupling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CouplingActions {
    /// Active effort per freedom: solved actuators, given known efforts, zero elsewhere.
    pub active: PerFreedom,
    /// Passive reactions in constraint order.
    pub reactions: Vec<f64>,
}

/// The statuses of the velocity and the static solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StatusDetail {
    /// Velocity solve.
    pub kinematics: StatusEntry,
    /// Static solve.
    pub statics: StatusEntry,
}

/// A solve's status: the string `"ok"`, or an object naming the status.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum StatusEntry {
    /// Solved.
    Ok(OkMarker),
    /// Anything else.
    NotOk(StatusReport),
}

/// The JSON string `"ok"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OkMarker {
    /// `"ok"`.
    Ok,
}

/// A status other than ok.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StatusReport {
    /// What happened, as a sentence.
    pub message: String,
    /// Status name (`underdetermined`, `unbalanced`, `infeasible`, `solver_failed`, …).
    pub status: String,
    /// Kinematics only: couplings to drive, a primary/secondary partition at this pose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub suggested_inputs: Option<Vec<String>>,
}

impl StatusEntry {
    fn of(s: &Status, suggested_inputs: impl FnOnce() -> Option<Vec<String>>) -> Self {
        if s.is_ok() {
            StatusEntry::Ok(OkMarker::Ok)
        } else {
            StatusEntry::NotOk(StatusReport {
                message: s.message(),
                status: s.name().to_string(),
                suggested_inputs: suggested_inputs(),
            })
        }
    }
}

impl Mechanism {
    /// Analyse the mechanism at its pose: the output document of the `mechanism` command.
    pub fn analyse(&self) -> MechanismReport {
        let net = &self.network;
        let loads: Vec<Load> = self.loads.iter().map(|l| l.1).collect();
        let counts = mobility_counts(net, &self.statics, &loads);

        let primaries: Vec<FreedomRef> = self.inputs.iter().map(|i| i.0).collect();
        let values: Vec<f64> = self.inputs.iter().map(|i| i.1).collect();
        let mut kin = KinematicSolver::new(net, &primaries);
        let k = kin.solve(net, &values).clone();
        let mut st = StaticSolver::new(net, self.statics.clone());
        let s = st.solve(net, &self.known, &loads).clone();

        let mut velocities = BTreeMap::new();
        let mut actions = BTreeMap::new();
        for (c, coupling) in net.couplings().iter().enumerate() {
            let phi: Vec<f64> = net.freedoms_of(c).map(|f| k.phi[f]).collect();
            velocities.insert(coupling.name.clone(), PerFreedom::of(&phi));
            let reactions: Vec<f64> = net.constraints_of(c).map(|j| s.reactions[j]).collect();
            let mut active = vec![0.0; phi.len()];
            for (a, r) in self.statics.actuators.iter().enumerate() {
                if r.coupling == c {
                    active[r.freedom] = s.actuators[a];
                }
            }
            for (a, r) in self.statics.known.iter().enumerate() {
                if r.coupling == c {
                    active[r.freedom] = self.known[a];
                }
            }
            let active = PerFreedom::of(&active);
            actions.insert(coupling.name.clone(), CouplingActions { active, reactions });
        }
        let points = self
            .points
            .iter()
            .map(|(name, b, p)| (name.clone(), k.point_velocity(*b, *p)))
            .collect();
        let actuators = (self.statics.actuators.iter().enumerate())
            .map(|(a, r)| (key_of(net, *r), s.actuators[a]))
            .collect();
        let friction = (self.statics.friction.iter().enumerate())
            .map(|(a, f)| (key_of(net, f.freedom), s.friction[a]))
            .collect();
        let kinematics = StatusEntry::of(&k.status, || Some(suggested_inputs(net)));
        let statics = StatusEntry::of(&s.status, || None);
        let overall = if !k.status.is_ok() {
            &k.status
        } else {
            &s.status
        };
        MechanismReport {
            actions,
            actuators,
            degree_of_constraint: counts.degree_of_constraint,
            friction,
            mobility: counts.mobility,
            points,
            rank_action: counts.rank_action,
            rank_motion: counts.rank_motion,
            redundancy_rule: s.rule.name().to_string(),
            residual: s.residual,
            status: overall.name().to_string(),
            status_detail: StatusDetail {
                kinematics,
                statics,
            },
            velocities,
        }
    }
}

/// Which couplings to drive: a primary/secondary partition at this pose, by freedom key.
fn suggested_inputs(net: &Network) -> Vec<String> {
    primary_candidates(net)
        .into_iter()
        .map(|f| {
            let c = net.coupling_of_freedom(f);
            let freedom = f - net.freedoms_of(c).start;
            key_of(
                net,
                FreedomRef {
                    coupling: c,
                    freedom,
                },
            )
        })
        .collect()
}

/// `"name"` for a single-freedom coupling, `"name/k"` for freedom k of a composite.
fn key_of(net: &Network, r: FreedomRef) -> String {
    let c = &net.couplings()[r.coupling];
    if c.freedoms.len() == 1 {
        c.name.clone()
    } else {
        format!("{}/{}", c.name, r.freedom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_report_reads_back_from_its_json() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/mechanisms/four_bar.json");
        let report = analyse_file(&path).expect("the shipped file is valid");
        let back: MechanismReport =
            serde_json::from_str(&report.to_json()).expect("the report reads back");
        assert_eq!(back.mobility, 1);
        assert_eq!(back.status, "ok");
        assert_eq!(back.status_detail.kinematics, StatusEntry::Ok(OkMarker::Ok));
        assert_eq!(
            back.velocities.keys().collect::<Vec<_>>(),
            ["a", "b", "c", "d"]
        );
        let failed: StatusEntry =
            serde_json::from_str(r#"{"message": "m", "status": "unbalanced"}"#).unwrap();
        assert_eq!(
            failed,
            StatusEntry::NotOk(StatusReport {
                message: "m".to_string(),
                status: "unbalanced".to_string(),
                suggested_inputs: None,
            })
        );
    }
}
