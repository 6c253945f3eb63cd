//! Mechanism file → validated [`Mechanism`], once, at the boundary.
//!
//! One checker per section of the file, all on one error collector, so a broken file reports
//! every problem it can in one pass. The network comes first: every other section names its
//! couplings and bodies, so when the network fails nothing else is checked. Within a section,
//! a check whose prerequisite failed is skipped (an input of an unknown coupling is not also
//! miscounted; a bound is not said to miss from `actuators` when `actuators` itself failed).

use serde_json::Value;

use super::spec::{
    CouplingEntry, FileSpec, FreedomEntry, FrictionEntry, InputEntry, Kind, LoadEntry,
    RedundancyEntry,
};
use crate::davies::{
    Freedom, FreedomRef, Friction, Load, Network, NetworkBuilder, Redundancy, StaticSpec,
};
use crate::error::{Error, InputError, Result};
use crate::json::{escape_pointer, from_value};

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
        let network = network(&spec, file)?;
        let mut check = Checker {
            net: &network,
            file,
            errors: Vec::new(),
        };
        let inputs = check.inputs(&spec);
        let (actuators, actuators_complete) = check.actuators(&spec);
        let (known_refs, known) = check.known(&spec, &actuators);
        let bounds = check.actuator_bounds(&spec, &actuators, actuators_complete);
        let unilateral = check.unilateral(&spec);
        let friction = check.friction(&spec);
        let loads = check.loads(&spec);
        check.unique_names(spec.loads.iter().map(|l| l.name.as_str()), "loads");
        check.unique_names(spec.points.iter().map(|p| p.name.as_str()), "points");
        let points = check.points(&spec);
        check.finish()?;
        let statics = StaticSpec {
            actuators,
            known: known_refs,
            friction,
            unilateral,
            bounds,
            redundancy: redundancy(spec.redundancy),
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
}

/// Most bodies of a mechanism file (500 take about 4 s to analyse).
pub const MAX_BODIES: usize = 500;
/// Most couplings of a mechanism file.
pub const MAX_COUPLINGS: usize = 1000;

/// Bodies, couplings and tree → the network. Coupling-entry errors and the builder's own
/// (names, connectivity, geometry) are reported together, ordered by location.
fn network(spec: &FileSpec, file: &str) -> Result<Network> {
    let mut errors = Vec::new();
    // The general Davies solve is dense: its time grows as the cube of the network's size
    // (200 bodies in a loop 0.2 s, 500 bodies 4 s, 1000 bodies 33 s here).
    for (key, count, limit) in [
        ("/bodies", spec.bodies.len(), MAX_BODIES),
        ("/couplings", spec.couplings.len(), MAX_COUPLINGS),
    ] {
        if count > limit {
            errors.push(InputError::new(
                file,
                key,
                format!(
                    "expected at most {limit} entries (the dense Davies solve grows as the \
                     cube of the mechanism's size), found {count}"
                ),
            ));
        }
    }
    if !errors.is_empty() {
        return Err(Error::from_list(errors));
    }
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
    match builder.build() {
        Ok(n) if errors.is_empty() => Ok(n),
        Ok(_) => Err(Error::from_list(errors)),
        Err(e) => {
            let mut all = e.input_errors();
            all.extend(errors);
            all.sort_by(|a, b| a.location.cmp(&b.location));
            Err(Error::from_list(all))
        }
    }
}

/// The freedoms of one coupling entry at JSON pointer `at` (empty on error).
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
            list.iter()
                .enumerate()
                .filter_map(|(k, f)| {
                    composite_freedom(f, &format!("{at}/freedoms/{k}"), file, errors)
                })
                .collect()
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

/// One freedom inside a composite coupling, at JSON pointer `at`.
fn composite_freedom(
    f: &FreedomEntry,
    at: &str,
    file: &str,
    errors: &mut Vec<InputError>,
) -> Option<Freedom> {
    let error = match f.kind {
        Kind::Revolute if f.direction.is_none() => return Some(Freedom::Revolute { at: f.at }),
        Kind::Prismatic => match f.direction {
            Some(direction) => {
                return Some(Freedom::Prismatic {
                    at: f.at,
                    direction,
                });
            }
            None => InputError::new(file, at, "expected `direction` for a prismatic freedom"),
        },
        Kind::Revolute => InputError::new(
            file,
            format!("{at}/direction"),
            "unexpected field `direction` for a revolute freedom",
        ),
        Kind::Composite => InputError::new(
            file,
            format!("{at}/type"),
            "expected `revolute` or `prismatic` inside a composite, found `composite`",
        ),
    };
    errors.push(error);
    None
}

fn redundancy(entry: RedundancyEntry) -> Redundancy {
    match entry {
        RedundancyEntry::MinActuatorEffort => Redundancy::MinActuatorEffort,
        RedundancyEntry::MinAllActions => Redundancy::MinAllActions,
        RedundancyEntry::ConstrainedQp => Redundancy::ConstrainedQp,
    }
}

fn fr(coupling: usize, freedom: usize) -> FreedomRef {
    FreedomRef { coupling, freedom }
}

/// The error collector of the sections that refer to a built network.
struct Checker<'a> {
    net: &'a Network,
    file: &'a str,
    errors: Vec<InputError>,
}

impl Checker<'_> {
    fn error(&mut self, at: impl Into<String>, message: impl Into<String>) {
        self.errors.push(InputError::new(self.file, at, message));
    }

    /// Every error found, or the go-ahead.
    fn finish(self) -> Result<()> {
        if self.errors.is_empty() {
            Ok(())
        } else {
            Err(Error::from_list(self.errors))
        }
    }

    /// `inputs`: primary freedoms and magnitudes, one value per freedom of the coupling.
    fn inputs(&mut self, spec: &FileSpec) -> Vec<(FreedomRef, f64)> {
        let mut inputs = Vec::new();
        for (name, entry) in &spec.inputs {
            let at = format!("/inputs/{}", escape_pointer(name));
            let Some(c) = self.coupling(name, &at) else {
                continue;
            };
            let count = self.net.couplings()[c].freedoms.len();
            match entry {
                InputEntry::One(v) if count == 1 => inputs.push((fr(c, 0), *v)),
                InputEntry::Many(list) if list.len() == count => {
                    for (k, v) in list.iter().enumerate() {
                        if let Some(v) = v {
                            inputs.push((fr(c, k), *v));
                        }
                    }
                }
                _ => self.error(
                    at,
                    format!("expected {count} value(s) for coupling '{name}' (a number for one freedom, a list for a composite)"),
                ),
            }
        }
        inputs
    }

    /// `actuators`: the freedoms with an unknown effort (a duplicate is an error); false when an
    /// entry failed (the list is incomplete).
    fn actuators(&mut self, spec: &FileSpec) -> (Vec<FreedomRef>, bool) {
        let mut actuators = Vec::new();
        let mut complete = true;
        for (i, key) in spec.actuators.iter().enumerate() {
            let at = format!("/actuators/{i}");
            let Some(r) = self.freedom_key(key, &at) else {
                complete = false;
                continue;
            };
            if actuators.contains(&r) {
                self.error(at, format!("duplicate actuator '{key}'"));
            }
            actuators.push(r);
        }
        (actuators, complete)
    }

    /// `known`: given active efforts, not also actuators.
    fn known(&mut self, spec: &FileSpec, actuators: &[FreedomRef]) -> (Vec<FreedomRef>, Vec<f64>) {
        let mut refs = Vec::new();
        let mut values = Vec::new();
        for (key, v) in &spec.known {
            let at = format!("/known/{}", escape_pointer(key));
            if let Some(r) = self.freedom_key(key, &at) {
                if actuators.contains(&r) {
                    self.error(
                        at,
                        format!("'{key}' is listed as an actuator (unknown) and as known"),
                    );
                }
                refs.push(r);
                values.push(*v);
            }
        }
        (refs, values)
    }

    /// `actuator_bounds`: `[lower, upper]` per actuator (±∞ where absent). A key that is not
    /// an actuator is only reported when `actuators` is `complete` (no entry of it failed).
    fn actuator_bounds(
        &mut self,
        spec: &FileSpec,
        actuators: &[FreedomRef],
        complete: bool,
    ) -> Vec<(f64, f64)> {
        let mut bounds = vec![(f64::NEG_INFINITY, f64::INFINITY); actuators.len()];
        for (key, [lo, hi]) in &spec.actuator_bounds {
            let at = format!("/actuator_bounds/{}", escape_pointer(key));
            let Some(r) = self.freedom_key(key, &at) else {
                continue;
            };
            match actuators.iter().position(|&a| a == r) {
                Some(k) if lo <= hi => bounds[k] = (*lo, *hi),
                Some(_) => self.error(at, format!("expected lower ≤ upper, found [{lo}, {hi}]")),
                None if !complete => {}
                None => self.error(
                    at,
                    format!("expected an entry of `actuators`, found '{key}'"),
                ),
            }
        }
        bounds
    }

    /// `unilateral`: passive constraints that must be ≥ 0.
    fn unilateral(&mut self, spec: &FileSpec) -> Vec<usize> {
        let mut unilateral = Vec::new();
        for (i, key) in spec.unilateral.iter().enumerate() {
            if let Some(k) = self.constraint_key(key, &format!("/unilateral/{i}")) {
                unilateral.push(k);
            }
        }
        unilateral
    }

    /// `friction`: tangential freedom, normal constraint and a finite μ ≥ 0 per contact.
    fn friction(&mut self, spec: &FileSpec) -> Vec<Friction> {
        let mut friction = Vec::new();
        for (i, f) in spec.friction.iter().enumerate() {
            if let Some(contact) = self.friction_contact(f, &format!("/friction/{i}")) {
                friction.push(contact);
            }
        }
        friction
    }

    fn friction_contact(&mut self, f: &FrictionEntry, at: &str) -> Option<Friction> {
        let freedom = self.freedom_key(&f.freedom, &format!("{at}/freedom"));
        let normal = self.constraint_key(&f.normal, &format!("{at}/normal"));
        if !(f.mu.is_finite() && f.mu >= 0.0) {
            self.error(
                format!("{at}/mu"),
                format!("expected a finite μ ≥ 0, found {}", f.mu),
            );
        }
        Some(Friction {
            freedom: freedom?,
            normal: normal?,
            mu: f.mu,
        })
    }

    /// `loads`: a moment alone or a force with its point, on a known body.
    fn loads(&mut self, spec: &FileSpec) -> Vec<(String, Load)> {
        let mut loads = Vec::new();
        for (i, l) in spec.loads.iter().enumerate() {
            if let Some(load) = self.load(l, &format!("/loads/{i}")) {
                loads.push((l.name.clone(), load));
            }
        }
        loads
    }

    fn load(&mut self, l: &LoadEntry, at: &str) -> Option<Load> {
        let body = self.body(&l.body, &format!("{at}/body"))?;
        match (l.moment, l.force, l.at) {
            (Some(m), None, None) => Some(Load::moment(body, m)),
            (None, Some(f), Some(p)) => Some(Load::force(body, p, f)),
            _ => {
                self.error(at, "expected either `moment` alone or `force` with `at`");
                None
            }
        }
    }

    /// `points`: named points on known bodies.
    fn points(&mut self, spec: &FileSpec) -> Vec<(String, usize, [f64; 2])> {
        let mut points = Vec::new();
        for (i, p) in spec.points.iter().enumerate() {
            if let Some(b) = self.body(&p.body, &format!("/points/{i}/body")) {
                points.push((p.name.clone(), b, p.at));
            }
        }
        points
    }

    /// Names within the section `what` (`loads`, `points`) are unique.
    fn unique_names<'n>(&mut self, names: impl Iterator<Item = &'n str>, what: &str) {
        let list: Vec<&str> = names.collect();
        for (i, n) in list.iter().enumerate() {
            if list[..i].contains(n) {
                self.error(format!("/{what}/{i}/name"), format!("duplicate name '{n}'"));
            }
        }
    }

    /// The coupling called `name`.
    fn coupling(&mut self, name: &str, at: &str) -> Option<usize> {
        let found = self.net.coupling_index(name);
        if found.is_none() {
            self.error(at, format!("expected a coupling name, found '{name}'"));
        }
        found
    }

    /// The body called `name`.
    fn body(&mut self, name: &str, at: &str) -> Option<usize> {
        let found = self.net.body_index(name);
        if found.is_none() {
            let names = self.net.body_names().join(", ");
            self.error(
                at,
                format!("expected one of the bodies [{names}], found '{name}'"),
            );
        }
        found
    }

    /// `"name/k"`: passive constraint k of a coupling (`"name"` when it has only one); returns
    /// the global constraint index.
    fn constraint_key(&mut self, key: &str, at: &str) -> Option<usize> {
        let (name, k) = split_key(self.net, key);
        let c = self.coupling(name, at)?;
        let range = self.net.constraints_of(c);
        match k {
            None if range.len() == 1 => Some(range.start),
            Some(k) if k < range.len() => Some(range.start + k),
            _ => {
                self.error(
                    at,
                    format!(
                        "expected '{name}/k' with k < {} (a constraint of '{name}'), found '{key}'",
                        range.len()
                    ),
                );
                None
            }
        }
    }

    /// `"name"` (single-freedom coupling) or `"name/k"` (freedom k of a composite).
    fn freedom_key(&mut self, key: &str, at: &str) -> Option<FreedomRef> {
        let (name, k) = split_key(self.net, key);
        let c = self.coupling(name, at)?;
        let count = self.net.couplings()[c].freedoms.len();
        match k {
            None if count == 1 => Some(fr(c, 0)),
            Some(k) if k < count => Some(fr(c, k)),
            _ => {
                self.error(
                    at,
                    format!(
                        "expected '{name}' (one freedom) or '{name}/k' with k < {count}, found '{key}'"
                    ),
                );
                None
            }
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
