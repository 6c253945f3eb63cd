//! The coupling network: bodies (vertices), couplings (edges, each with one or more freedoms
//! in series), the spanning tree, the circuit matrix [B] and the cut-set matrix [Q].
//!
//! An edge tail→head carries the motion of head relative to tail and the action of tail on
//! head. Topology (bodies, edges, tree, [B], [Q], tree paths) is fixed when the network is
//! built; only the freedoms' geometry changes with the pose (see `Network::set_freedom`).

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use std::collections::{HashMap, VecDeque};

use nalgebra::DMatrix;

use crate::error::{Error, InputError, Result};

/// One freedom of a coupling, in plane coordinates (u, v) at the current pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Freedom {
    /// Rotation about the axis through `at` (m).
    Revolute {
        /// Centre (m).
        at: [f64; 2],
    },
    /// Sliding along `direction` (any length, not zero); `at` (m) is the point through which
    /// its constraint force and its active force act.
    Prismatic {
        /// A point of the slide line (m).
        at: [f64; 2],
        /// Sliding direction (normalised when used).
        direction: [f64; 2],
    },
}

/// A coupling: an edge of the graph with its freedoms in series (tail side first).
#[derive(Debug, Clone, PartialEq)]
pub struct Coupling {
    /// Unique name.
    pub name: String,
    /// Tail body index.
    pub tail: usize,
    /// Head body index.
    pub head: usize,
    /// Freedoms, from the tail side to the head side.
    pub freedoms: Vec<Freedom>,
}

/// Builds a network in code, or from a mechanism file (which is parsed into this builder).
///
/// Problems are collected, each naming the entry (`/bodies/2`, `/couplings/3/direction`);
/// [`NetworkBuilder::build`] reports them all at once as [`Error::Input`]/[`Error::Inputs`].
#[derive(Debug, Clone, Default)]
pub struct NetworkBuilder {
    file: String,
    bodies: Vec<String>,
    couplings: Vec<Coupling>,
    tree: Option<Vec<String>>,
    errors: Vec<InputError>,
}

impl NetworkBuilder {
    /// An empty builder; errors name the file `<code>` until [`NetworkBuilder::file`] is set.
    pub fn new() -> Self {
        Self {
            file: "<code>".to_string(),
            ..Self::default()
        }
    }

    /// Name the source used in error messages.
    pub fn file(mut self, file: impl Into<String>) -> Self {
        self.file = file.into();
        self
    }

    /// Add a body; the first body added is the ground.
    pub fn body(mut self, name: &str) -> Self {
        let at = format!("/bodies/{}", self.bodies.len());
        if self.bodies.iter().any(|b| b == name) {
            self.fail(at, format!("duplicate body name '{name}'"));
        } else if name.is_empty() {
            self.fail(at, "expected a non-empty body name".to_string());
        }
        self.bodies.push(name.to_string());
        self
    }

    /// Add a revolute coupling at `at` (m).
    pub fn revolute(self, name: &str, tail: &str, head: &str, at: [f64; 2]) -> Self {
        self.composite(name, tail, head, vec![Freedom::Revolute { at }])
    }

    /// Add a prismatic coupling along `direction` through `at` (m).
    pub fn prismatic(
        self,
        name: &str,
        tail: &str,
        head: &str,
        at: [f64; 2],
        direction: [f64; 2],
    ) -> Self {
        self.composite(name, tail, head, vec![Freedom::Prismatic { at, direction }])
    }

    /// Add a coupling with several freedoms in series (tail side first).
    pub fn composite(mut self, name: &str, tail: &str, head: &str, freedoms: Vec<Freedom>) -> Self {
        let at = format!("/couplings/{}", self.couplings.len());
        if self.couplings.iter().any(|c| c.name == name) {
            self.fail(
                format!("{at}/name"),
                format!("duplicate coupling name '{name}'"),
            );
        }
        let tail_i = self.body_index(tail, &format!("{at}/tail"));
        let head_i = self.body_index(head, &format!("{at}/head"));
        if tail_i.is_some() && tail_i == head_i {
            self.fail(
                format!("{at}/head"),
                format!("expected a head body different from the tail, found '{head}' twice"),
            );
        }
        if freedoms.is_empty() || freedoms.len() > crate::screw::LAMBDA {
            self.fail(
                format!("{at}/freedoms"),
                format!(
                    "expected 1 to {} freedoms, found {}",
                    crate::screw::LAMBDA,
                    freedoms.len()
                ),
            );
        }
        for (k, f) in freedoms.iter().enumerate() {
            let where_ = if freedoms.len() == 1 {
                at.clone()
            } else {
                format!("{at}/freedoms/{k}")
            };
            check_freedom(f, &where_, &self.file, &mut self.errors);
        }
        self.couplings.push(Coupling {
            name: name.to_string(),
            tail: tail_i.unwrap_or(0),
            head: head_i.unwrap_or(0),
            freedoms,
        });
        self
    }

    /// Choose the spanning tree's branches by coupling name (default: breadth-first from the
    /// ground in coupling order).
    pub fn tree(mut self, branches: &[&str]) -> Self {
        self.tree = Some(branches.iter().map(|s| s.to_string()).collect());
        self
    }

    fn fail(&mut self, location: String, message: String) {
        self.errors
            .push(InputError::new(&self.file, location, message));
    }

    fn body_index(&mut self, name: &str, location: &str) -> Option<usize> {
        let found = self.bodies.iter().position(|b| b == name);
        if found.is_none() {
            self.fail(
                location.to_string(),
                format!(
                    "expected one of the bodies [{}], found '{name}'",
                    self.bodies.join(", ")
                ),
            );
        }
        found
    }

    /// Validate and build the topology.
    pub fn build(mut self) -> Result<super::Network> {
        if self.bodies.len() < 2 {
            self.fail(
                "/bodies".to_string(),
                format!("expected at least 2 bodies, found {}", self.bodies.len()),
            );
        }
        if !self.errors.is_empty() {
            return Err(Error::from_list(self.errors));
        }
        let graph = Graph::new(
            &self.bodies,
            &self.couplings,
            self.tree.as_deref(),
            &self.file,
        )?;
        Ok(super::Network::from_parts(
            graph,
            self.bodies,
            self.couplings,
        ))
    }
}

fn check_freedom(f: &Freedom, at: &str, file: &str, errors: &mut Vec<InputError>) {
    let finite = |p: &[f64; 2]| p.iter().all(|x| x.is_finite());
    match f {
        Freedom::Revolute { at: p } => {
            if !finite(p) {
                errors.push(InputError::new(
                    file,
                    format!("{at}/at"),
                    "expected finite coordinates",
                ));
            }
        }
        Freedom::Prismatic { at: p, direction } => {
            if !finite(p) {
                errors.push(InputError::new(
                    file,
                    format!("{at}/at"),
                    "expected finite coordinates",
                ));
            }
            let n = direction[0].hypot(direction[1]);
            if !(n.is_finite() && n > 1e-12) {
                errors.push(InputError::new(
                    file,
                    format!("{at}/direction"),
                    format!(
                        "expected a non-zero finite direction, found [{}, {}]",
                        direction[0], direction[1]
                    ),
                ));
            }
        }
    }
}

/// The fixed topology: tree, circuits, cut-sets and tree paths.
#[derive(Debug, Clone)]
pub struct Graph {
    /// Number of bodies n (ground is body 0).
    pub bodies: usize,
    /// Edge endpoints (tail, head).
    pub edges: Vec<(usize, usize)>,
    /// Tree branches (edge indices), one per non-ground body: cut-set i belongs to branch i.
    pub branches: Vec<usize>,
    /// Chords (edge indices): circuit i belongs to chord i.
    pub chords: Vec<usize>,
    /// Circuit matrix \[B\] (ν × e).
    pub b: DMatrix<f64>,
    /// Cut-set matrix \[Q\] (k × e), k = n − 1.
    pub q: DMatrix<f64>,
    /// For cut-set i and body j: true when j is on the head side of branch i.
    pub head_side: Vec<Vec<bool>>,
    /// For each body: the tree path from the ground, as (edge, +1 along / −1 against).
    pub paths: Vec<Vec<(usize, f64)>>,
}

impl Graph {
    fn new(
        bodies: &[String],
        couplings: &[Coupling],
        tree: Option<&[String]>,
        file: &str,
    ) -> Result<Graph> {
        let n = bodies.len();
        let edges: Vec<(usize, usize)> = couplings.iter().map(|c| (c.tail, c.head)).collect();
        let mut in_tree = vec![false; edges.len()];
        let mut parent: Vec<Option<(usize, f64, usize)>> = vec![None; n]; // (edge, sign, parent body)
        let mut reached = vec![false; n];
        reached[0] = true;
        if let Some(names) = tree {
            let index: HashMap<&str, usize> = couplings
                .iter()
                .enumerate()
                .map(|(i, c)| (c.name.as_str(), i))
                .collect();
            for name in names {
                match index.get(name.as_str()) {
                    Some(&e) => in_tree[e] = true,
                    None => {
                        return Err(Error::input(
                            file,
                            "/tree",
                            format!("expected a coupling name, found '{name}'"),
                        ));
                    }
                }
            }
        }
        // Breadth-first search from the ground, restricted to the chosen tree when given.
        let mut queue = VecDeque::from([0usize]);
        while let Some(v) = queue.pop_front() {
            for (e, &(t, h)) in edges.iter().enumerate() {
                if tree.is_some() && !in_tree[e] {
                    continue;
                }
                let (other, sign) = if t == v {
                    (h, 1.0)
                } else if h == v {
                    (t, -1.0)
                } else {
                    continue;
                };
                if !reached[other] {
                    reached[other] = true;
                    parent[other] = Some((e, sign, v));
                    queue.push_back(other);
                }
            }
        }
        if let Some(lost) = reached.iter().position(|r| !r) {
            return Err(Error::input(
                file,
                format!("/bodies/{lost}"),
                format!(
                    "body '{}' is not connected to the ground '{}'{}",
                    bodies[lost],
                    bodies[0],
                    if tree.is_some() {
                        " by the chosen tree"
                    } else {
                        ""
                    }
                ),
            ));
        }
        in_tree.iter_mut().for_each(|x| *x = false);
        for p in parent.iter().flatten() {
            in_tree[p.0] = true;
        }
        if let Some(names) = tree
            && names.len() != n - 1
        {
            return Err(Error::input(
                file,
                "/tree",
                format!(
                    "expected {} branches forming a tree, found {}",
                    n - 1,
                    names.len()
                ),
            ));
        }
        // Tree paths from the ground.
        let mut paths = vec![Vec::new(); n];
        for v in 1..n {
            let mut path = Vec::new();
            let mut w = v;
            while let Some((e, sign, up)) = parent[w] {
                path.push((e, sign));
                w = up;
            }
            path.reverse();
            paths[v] = path;
        }
        let branches: Vec<usize> = (1..n).map(|v| parent[v].expect("reached").0).collect();
        let chords: Vec<usize> = (0..edges.len()).filter(|&e| !in_tree[e]).collect();
        // Head side of each branch: the subtree of its child body, or the complement when the
        // branch points toward the ground.
        let mut head_side = Vec::with_capacity(n - 1);
        for v in 1..n {
            let (e, sign, _) = parent[v].expect("reached");
            let below: Vec<bool> = (0..n)
                .map(|w| paths[w].iter().any(|&(pe, _)| pe == e))
                .collect();
            let side = if sign > 0.0 {
                below
            } else {
                below.iter().map(|b| !b).collect()
            };
            head_side.push(side);
        }
        let k = n - 1;
        let mut q = DMatrix::zeros(k, edges.len());
        for i in 0..k {
            for (e, &(t, h)) in edges.iter().enumerate() {
                q[(i, e)] = cut_sign(&head_side[i], t, h);
            }
        }
        let mut b = DMatrix::zeros(chords.len(), edges.len());
        for (i, &c) in chords.iter().enumerate() {
            let (t, h) = edges[c];
            b[(i, c)] = 1.0;
            // Back from head to tail through the tree: path(h) reversed, then path(t).
            for &(e, s) in &paths[h] {
                b[(i, e)] -= s;
            }
            for &(e, s) in &paths[t] {
                b[(i, e)] += s;
            }
        }
        Ok(Graph {
            bodies: n,
            edges,
            branches,
            chords,
            b,
            q,
            head_side,
            paths,
        })
    }

    /// Number of independent circuits ν = e − n + 1.
    pub fn circuits(&self) -> usize {
        self.chords.len()
    }

    /// Number of fundamental cut-sets k = n − 1.
    pub fn cuts(&self) -> usize {
        self.bodies - 1
    }
}

/// Entry of a cut-set row for an edge tail→head: +1 into the head side, −1 out of it.
pub fn cut_sign(head_side: &[bool], tail: usize, head: usize) -> f64 {
    match (head_side[tail], head_side[head]) {
        (false, true) => 1.0,
        (true, false) => -1.0,
        _ => 0.0,
    }
}
