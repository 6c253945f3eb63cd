//! The JSON mechanism file (issue 2) and the `mechanism` command.
//!
//! File (plane coordinates x, y; rotation axis z; SI units; the first body is the ground; the
//! pose in the file is the current pose):
//! - `bodies`: names; `couplings`: `{name, tail, head, type, at, direction, freedoms}` with
//!   `type` one of `revolute` (`at`), `prismatic` (`at`, `direction`), `composite`
//!   (`freedoms`: list of `{type, at, direction}` in series from the tail);
//! - `inputs`: primary freedom magnitudes by coupling name (rad/s or m/s; a list for a
//!   composite, `null` where a freedom is not primary);
//! - `actuators`: couplings whose freedom carries an unknown effort (`"name"`, or
//!   `"name/k"` for freedom k of a composite); `known`: given active efforts by the same keys;
//! - `loads`: `{name, body, moment}` or `{name, body, force, at}`; `points`: `{name, body, at}`;
//! - `redundancy`: `min_actuator_effort` (default), `min_all_actions`, `constrained_qp`;
//!   `actuator_bounds`: key → `[lower, upper]`, `unilateral`: constraint keys (`"name/k"`,
//!   constraint k of a coupling) that must be ≥ 0, `friction`: `{freedom, normal, mu}`
//!   (an unknown tangential action on `freedom` with |F_T| ≤ μ·F_normal), all for
//!   `constrained_qp`; `tree`: optional branch names.

use std::collections::BTreeMap;

use serde::Deserialize;
use serde_json::{Map, Value, json};

use super::{
    Freedom, FreedomRef, Friction, KinematicSolver, Load, Network, NetworkBuilder, Redundancy,
    StaticSolver, StaticSpec, Status, primary_candidates, rank,
};
use crate::error::{Error, InputError, Result};
use crate::json::{escape_pointer, from_value};
use crate::screw::LAMBDA;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    bodies: Vec<String>,
    couplings: Vec<CouplingEntry>,
    #[serde(default)]
    inputs: BTreeMap<String, InputEntry>,
    #[serde(default)]
    actuators: Vec<String>,
    #[serde(default)]
    known: BTreeMap<String, f64>,
    #[serde(default)]
    loads: Vec<LoadEntry>,
    #[serde(default)]
    points: Vec<PointEntry>,
    #[serde(default)]
    redundancy: RedundancyEntry,
    #[serde(default)]
    actuator_bounds: BTreeMap<String, [f64; 2]>,
    #[serde(default)]
    unilateral: Vec<String>,
    #[serde(default)]
    friction: Vec<FrictionEntry>,
    #[serde(default)]
    tree: Option<Vec<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FrictionEntry {
    freedom: String,
    normal: String,
    mu: f64,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum Kind {
    Revolute,
    Prismatic,
    Composite,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CouplingEntry {
    name: String,
    tail: String,
    head: String,
    #[serde(rename = "type")]
    kind: Kind,
    at: Option<[f64; 2]>,
    direction: Option<[f64; 2]>,
    freedoms: Option<Vec<FreedomEntry>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FreedomEntry {
    #[serde(rename = "type")]
    kind: Kind,
    at: [f64; 2],
    direction: Option<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum InputEntry {
    One(f64),
    Many(Vec<Option<f64>>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LoadEntry {
    name: String,
    body: String,
    moment: Option<f64>,
    force: Option<[f64; 2]>,
    at: Option<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PointEntry {
    name: String,
    body: String,
    at: [f64; 2],
}

#[derive(Debug, Deserialize, Default, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum RedundancyEntry {
    #[default]
    MinActuatorEffort,
    MinAllActions,
    ConstrainedQp,
}

/// A validated mechanism: the network at the file's pose and what to solve on it.
#[derive(Debug, Clone)]
pub struct Mechanism {
    /// The network.
    pub network: Network,
    /// Primary freedoms and their magnitudes.
    pub inputs: Vec<(FreedomRef, f64)>,
    /// Unknowns and rule of the static solve.
    pub statics: StaticSpec,
    /// Known active efforts (order of `statics.known`).
    pub known: Vec<f64>,
    /// External loads, with their names.
    pub loads: Vec<(String, Load)>,
    /// Named body points (body index, position m).
    pub points: Vec<(String, usize, [f64; 2])>,
}

impl Mechanism {
    /// Parse and validate a mechanism document; `file` names it in errors.
    pub fn from_value(value: &Value, file: &str) -> Result<Mechanism> {
        let spec: FileSpec = from_value(value, file)?;
        let mut errors = Vec::new();
        let mut builder = NetworkBuilder::new().file(file);
        for b in &spec.bodies {
            builder = builder.body(b);
        }
        for (i, c) in spec.couplings.iter().enumerate() {
            let at = format!("/couplings/{i}");
            let freedoms = coupling_freedoms(c, &at, file, &mut errors);
            builder = builder.composite(&c.name, &c.tail, &c.head, freedoms);
        }
        if let Some(tree) = &spec.tree {
            let names: Vec<&str> = tree.iter().map(String::as_str).collect();
            builder = builder.tree(&names);
        }
        let network = match builder.build() {
            Ok(n) if errors.is_empty() => n,
            Ok(_) => return Err(Error::from_list(errors)),
            Err(e) => {
                let mut all = e.input_errors();
                all.extend(errors);
                all.sort_by(|a, b| a.location.cmp(&b.location));
                return Err(Error::from_list(all));
            }
        };
        let mut inputs = Vec::new();
        for (name, entry) in &spec.inputs {
            let at = format!("/inputs/{}", escape_pointer(name));
            let Some(c) = coupling(&network, name, &at, file, &mut errors) else {
                continue;
            };
            let count = network.couplings()[c].freedoms.len();
            match entry {
                InputEntry::One(v) if count == 1 => inputs.push((fr(c, 0), *v)),
                InputEntry::Many(list) if list.len() == count => {
                    for (k, v) in list.iter().enumerate() {
                        if let Some(v) = v {
                            inputs.push((fr(c, k), *v));
                        }
                    }
                }
                _ => errors.push(InputError::new(
                    file,
                    at,
                    format!("expected {count} value(s) for coupling '{name}' (a number for one freedom, a list for a composite)"),
                )),
            }
        }
        let mut actuators = Vec::new();
        for (i, key) in spec.actuators.iter().enumerate() {
            if let Some(r) =
                freedom_key(&network, key, &format!("/actuators/{i}"), file, &mut errors)
            {
                if actuators.contains(&r) {
                    errors.push(InputError::new(
                        file,
                        format!("/actuators/{i}"),
                        format!("duplicate actuator '{key}'"),
                    ));
                }
                actuators.push(r);
            }
        }
        let mut known_refs = Vec::new();
        let mut known = Vec::new();
        for (key, v) in &spec.known {
            let at = format!("/known/{}", escape_pointer(key));
            if let Some(r) = freedom_key(&network, key, &at, file, &mut errors) {
                if actuators.contains(&r) {
                    errors.push(InputError::new(
                        file,
                        at,
                        format!("'{key}' is listed as an actuator (unknown) and as known"),
                    ));
                }
                known_refs.push(r);
                known.push(*v);
            }
        }
        let mut bounds = vec![(f64::NEG_INFINITY, f64::INFINITY); actuators.len()];
        for (key, [lo, hi]) in &spec.actuator_bounds {
            let at = format!("/actuator_bounds/{}", escape_pointer(key));
            let Some(r) = freedom_key(&network, key, &at, file, &mut errors) else {
                continue;
            };
            match actuators.iter().position(|&a| a == r) {
                Some(k) if lo <= hi => bounds[k] = (*lo, *hi),
                Some(_) => errors.push(InputError::new(
                    file,
                    at,
                    format!("expected lower ≤ upper, found [{lo}, {hi}]"),
                )),
                None => errors.push(InputError::new(
                    file,
                    at,
                    format!("expected an entry of `actuators`, found '{key}'"),
                )),
            }
        }
        let mut unilateral = Vec::new();
        for (i, key) in spec.unilateral.iter().enumerate() {
            let at = format!("/unilateral/{i}");
            if let Some(k) = constraint_key(&network, key, &at, file, &mut errors) {
                unilateral.push(k);
            }
        }
        let mut friction = Vec::new();
        for (i, f) in spec.friction.iter().enumerate() {
            let at = format!("/friction/{i}");
            let freedom = freedom_key(
                &network,
                &f.freedom,
                &format!("{at}/freedom"),
                file,
                &mut errors,
            );
            let normal = constraint_key(
                &network,
                &f.normal,
                &format!("{at}/normal"),
                file,
                &mut errors,
            );
            if !(f.mu.is_finite() && f.mu >= 0.0) {
                errors.push(InputError::new(
                    file,
                    format!("{at}/mu"),
                    format!("expected a finite μ ≥ 0, found {}", f.mu),
                ));
            }
            if let (Some(freedom), Some(normal)) = (freedom, normal) {
                friction.push(Friction {
                    freedom,
                    normal,
                    mu: f.mu,
                });
            }
        }
        let mut loads = Vec::new();
        for (i, l) in spec.loads.iter().enumerate() {
            let at = format!("/loads/{i}");
            let Some(body) = body(&network, &l.body, &format!("{at}/body"), file, &mut errors)
            else {
                continue;
            };
            match (l.moment, l.force, l.at) {
                (Some(m), None, None) => loads.push((l.name.clone(), Load::moment(body, m))),
                (None, Some(f), Some(p)) => loads.push((l.name.clone(), Load::force(body, p, f))),
                _ => errors.push(InputError::new(
                    file,
                    at,
                    "expected either `moment` alone or `force` with `at`",
                )),
            }
        }
        let names = |list: Vec<&str>, what: &str, errors: &mut Vec<InputError>| {
            for (i, n) in list.iter().enumerate() {
                if list[..i].contains(n) {
                    errors.push(InputError::new(
                        file,
                        format!("/{what}/{i}/name"),
                        format!("duplicate name '{n}'"),
                    ));
                }
            }
        };
        names(
            spec.loads.iter().map(|l| l.name.as_str()).collect(),
            "loads",
            &mut errors,
        );
        names(
            spec.points.iter().map(|p| p.name.as_str()).collect(),
            "points",
            &mut errors,
        );
        let mut points = Vec::new();
        for (i, p) in spec.points.iter().enumerate() {
            if let Some(b) = body(
                &network,
                &p.body,
                &format!("/points/{i}/body"),
                file,
                &mut errors,
            ) {
                points.push((p.name.clone(), b, p.at));
            }
        }
        if !errors.is_empty() {
            return Err(Error::from_list(errors));
        }
        let redundancy = match spec.redundancy {
            RedundancyEntry::MinActuatorEffort => Redundancy::MinActuatorEffort,
            RedundancyEntry::MinAllActions => Redundancy::MinAllActions,
            RedundancyEntry::ConstrainedQp => Redundancy::ConstrainedQp,
        };
        let statics = StaticSpec {
            actuators,
            known: known_refs,
            friction,
            unilateral,
            bounds,
            redundancy,
        };
        Ok(Mechanism {
            network,
            inputs,
            statics,
            known,
            loads,
            points,
        })
    }

    /// Analyse the mechanism at its pose: the output document of the `mechanism` command.
    pub fn analyse(&self) -> Value {
        let net = &self.network;
        let motion = net.motion_matrix();
        let rank_motion = rank(&motion);
        let mobility = net.freedom_count() - rank_motion;
        let full = self.full_action_matrix();
        let rank_action = rank(&full);
        let degree = full.ncols() - rank_action;

        let primaries: Vec<FreedomRef> = self.inputs.iter().map(|i| i.0).collect();
        let values: Vec<f64> = self.inputs.iter().map(|i| i.1).collect();
        let mut kin = KinematicSolver::new(net, &primaries);
        let k = kin.solve(net, &values).clone();
        let mut st = StaticSolver::new(net, self.statics.clone());
        let loads: Vec<Load> = self.loads.iter().map(|l| l.1).collect();
        let s = st.solve(net, &self.known, &loads).clone();

        let mut velocities = Map::new();
        let mut actions = Map::new();
        for (c, coupling) in net.couplings().iter().enumerate() {
            let phi: Vec<f64> = net.freedoms_of(c).map(|f| k.phi[f]).collect();
            velocities.insert(coupling.name.clone(), per_freedom(&phi));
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
            actions.insert(
                coupling.name.clone(),
                json!({"reactions": reactions, "active": per_freedom(&active)}),
            );
        }
        let mut points = Map::new();
        for (name, b, p) in &self.points {
            points.insert(name.clone(), json!(k.point_velocity(*b, *p)));
        }
        let mut actuators = Map::new();
        for (a, r) in self.statics.actuators.iter().enumerate() {
            actuators.insert(key_of(net, *r), json!(s.actuators[a]));
        }
        let mut friction = Map::new();
        for (a, f) in self.statics.friction.iter().enumerate() {
            friction.insert(key_of(net, f.freedom), json!(s.friction[a]));
        }
        let mut kinematics_status = status_json(&k.status);
        if let Value::Object(detail) = &mut kinematics_status {
            // Which couplings to drive: a primary/secondary partition at this pose.
            let keys: Vec<String> = primary_candidates(net)
                .into_iter()
                .map(|f| {
                    let c = net.coupling_of_freedom(f);
                    key_of(net, fr(c, f - net.freedoms_of(c).start))
                })
                .collect();
            detail.insert("suggested_inputs".to_string(), json!(keys));
        }
        let overall = if !k.status.is_ok() {
            &k.status
        } else {
            &s.status
        };
        json!({
            "mobility": mobility,
            "degree_of_constraint": degree,
            "rank_motion": rank_motion,
            "rank_action": rank_action,
            "velocities": velocities,
            "points": points,
            "actions": actions,
            "actuators": actuators,
            "friction": friction,
            "redundancy_rule": s.rule.name(),
            "residual": s.residual,
            "status": overall.name(),
            "status_detail": {
                "kinematics": kinematics_status,
                "statics": status_json(&s.status),
            },
        })
    }

    /// [ÂN] with every action as a column: passive constraints, actuators, known efforts, loads.
    fn full_action_matrix(&self) -> nalgebra::DMatrix<f64> {
        let net = &self.network;
        let passive = net.action_matrix();
        let extra = self.statics.actuators.len()
            + self.statics.friction.len()
            + self.statics.known.len()
            + self.loads.len();
        let rows = LAMBDA * net.graph().cuts();
        let mut a = nalgebra::DMatrix::zeros(rows, passive.ncols() + extra);
        a.view_mut((0, 0), (rows, passive.ncols()))
            .copy_from(&passive);
        let mut col = passive.ncols();
        let friction = self.statics.friction.iter().map(|f| &f.freedom);
        for r in self
            .statics
            .actuators
            .iter()
            .chain(friction)
            .chain(&self.statics.known)
        {
            let f = net.freedom_index(*r);
            net.put_action_column(&mut a, col, r.coupling, &net.active_wrench(f));
            col += 1;
        }
        for (_, load) in &self.loads {
            for i in 0..net.graph().cuts() {
                let s = net.cut_entry(i, 0, load.body);
                for r in 0..LAMBDA {
                    a[(LAMBDA * i + r, col)] = s * load.wrench.0[r];
                }
            }
            col += 1;
        }
        a
    }
}

fn status_json(s: &Status) -> Value {
    if s.is_ok() {
        json!("ok")
    } else {
        json!({"status": s.name(), "message": s.message()})
    }
}

fn per_freedom(v: &[f64]) -> Value {
    if v.len() == 1 { json!(v[0]) } else { json!(v) }
}

fn fr(coupling: usize, freedom: usize) -> FreedomRef {
    FreedomRef { coupling, freedom }
}

fn key_of(net: &Network, r: FreedomRef) -> String {
    let c = &net.couplings()[r.coupling];
    if c.freedoms.len() == 1 {
        c.name.clone()
    } else {
        format!("{}/{}", c.name, r.freedom)
    }
}

fn coupling_freedoms(
    c: &CouplingEntry,
    at: &str,
    file: &str,
    errors: &mut Vec<InputError>,
) -> Vec<Freedom> {
    let mut misplaced = |field: &str, present: bool| {
        if present {
            errors.push(InputError::new(
                file,
                format!("{at}/{field}"),
                format!("unexpected field `{field}` for a {:?} coupling", c.kind).to_lowercase(),
            ));
        }
    };
    match c.kind {
        Kind::Composite => {
            misplaced("at", c.at.is_some());
            misplaced("direction", c.direction.is_some());
            let Some(list) = &c.freedoms else {
                errors.push(InputError::new(
                    file,
                    at,
                    "expected `freedoms` for a composite coupling",
                ));
                return Vec::new();
            };
            let mut out = Vec::new();
            for (k, f) in list.iter().enumerate() {
                let fat = format!("{at}/freedoms/{k}");
                match f.kind {
                    Kind::Revolute if f.direction.is_none() => {
                        out.push(Freedom::Revolute { at: f.at })
                    }
                    Kind::Prismatic => match f.direction {
                        Some(direction) => out.push(Freedom::Prismatic {
                            at: f.at,
                            direction,
                        }),
                        None => errors.push(InputError::new(
                            file,
                            fat,
                            "expected `direction` for a prismatic freedom",
                        )),
                    },
                    Kind::Revolute => errors.push(InputError::new(
                        file,
                        format!("{fat}/direction"),
                        "unexpected field `direction` for a revolute freedom",
                    )),
                    Kind::Composite => errors.push(InputError::new(
                        file,
                        format!("{fat}/type"),
                        "expected `revolute` or `prismatic` inside a composite, found `composite`",
                    )),
                }
            }
            out
        }
        Kind::Revolute | Kind::Prismatic => {
            misplaced("freedoms", c.freedoms.is_some());
            let Some(p) = c.at else {
                errors.push(InputError::new(file, at, "expected `at` ([x, y] in m)"));
                return Vec::new();
            };
            if c.kind == Kind::Revolute {
                misplaced("direction", c.direction.is_some());
                vec![Freedom::Revolute { at: p }]
            } else if let Some(direction) = c.direction {
                vec![Freedom::Prismatic { at: p, direction }]
            } else {
                errors.push(InputError::new(
                    file,
                    at,
                    "expected `direction` for a prismatic coupling",
                ));
                Vec::new()
            }
        }
    }
}

fn coupling(
    net: &Network,
    name: &str,
    at: &str,
    file: &str,
    errors: &mut Vec<InputError>,
) -> Option<usize> {
    found_or(net.coupling_index(name), errors, || {
        InputError::new(
            file,
            at,
            format!("expected a coupling name, found '{name}'"),
        )
    })
}

fn body(
    net: &Network,
    name: &str,
    at: &str,
    file: &str,
    errors: &mut Vec<InputError>,
) -> Option<usize> {
    found_or(net.body_index(name), errors, || {
        let names = net.body_names().join(", ");
        InputError::new(
            file,
            at,
            format!("expected one of the bodies [{names}], found '{name}'"),
        )
    })
}

/// `found`, or record the error `missing` builds.
fn found_or(
    found: Option<usize>,
    errors: &mut Vec<InputError>,
    missing: impl FnOnce() -> InputError,
) -> Option<usize> {
    if found.is_none() {
        errors.push(missing());
    }
    found
}

/// `"name/k"`: passive constraint k of a coupling (`"name"` when it has only one); returns the
/// global constraint index.
fn constraint_key(
    net: &Network,
    key: &str,
    at: &str,
    file: &str,
    errors: &mut Vec<InputError>,
) -> Option<usize> {
    let (name, k) = split_key(net, key);
    let c = coupling(net, name, at, file, errors)?;
    let range = net.constraints_of(c);
    match k {
        None if range.len() == 1 => Some(range.start),
        Some(k) if k < range.len() => Some(range.start + k),
        _ => {
            errors.push(InputError::new(
                file,
                at,
                format!(
                    "expected '{name}/k' with k < {} (a constraint of '{name}'), found '{key}'",
                    range.len()
                ),
            ));
            None
        }
    }
}

/// Split `"name/k"` into the coupling name and k, unless the whole key is a coupling name.
fn split_key<'a>(net: &Network, key: &'a str) -> (&'a str, Option<usize>) {
    match key.rsplit_once('/') {
        Some((n, k)) if net.coupling_index(key).is_none() => match k.parse::<usize>() {
            Ok(k) => (n, Some(k)),
            Err(_) => (key, None),
        },
        _ => (key, None),
    }
}

/// `"name"` (single-freedom coupling) or `"name/k"` (freedom k of a composite).
fn freedom_key(
    net: &Network,
    key: &str,
    at: &str,
    file: &str,
    errors: &mut Vec<InputError>,
) -> Option<FreedomRef> {
    let (name, k) = split_key(net, key);
    let c = coupling(net, name, at, file, errors)?;
    let count = net.couplings()[c].freedoms.len();
    match k {
        None if count == 1 => Some(fr(c, 0)),
        Some(k) if k < count => Some(fr(c, k)),
        _ => {
            errors.push(InputError::new(
                file,
                at,
                format!(
                    "expected '{name}' (one freedom) or '{name}/k' with k < {count}, found '{key}'"
                ),
            ));
            None
        }
    }
}
