//! Davies engine: one velocity solve and one static solve per iteration, topology, solver
//! storage and factorisation structure built outside the timed loop. Each timed solve refills
//! every matrix entry from the network's current geometry (as after a `set_freedom` pose
//! update), factors and solves.

use criterion::{Criterion, criterion_group, criterion_main};
use pushrod::davies::{FreedomRef, KinematicSolver, Load, Network, StaticSolver, StaticSpec};
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;

fn fr(net: &Network, name: &str, k: usize) -> FreedomRef {
    FreedomRef {
        coupling: net.coupling_index(name).unwrap(),
        freedom: k,
    }
}

fn bench_network(c: &mut Criterion, label: &str, one_side: bool) {
    let net = common::roll_plane(one_side);
    let (primaries, actuators, known, loads): (Vec<_>, Vec<_>, Vec<_>, Vec<Load>) = if one_side {
        (
            vec![fr(&net, "strut_l", 0)],
            vec![fr(&net, "strut_l", 0)],
            vec![],
            vec![Load::force(3, [0.7, 0.0], [300.0, 3000.0])],
        )
    } else {
        let chassis = net.body_index("chassis").unwrap();
        (
            vec![
                fr(&net, "strut_l", 0),
                fr(&net, "strut_r", 0),
                fr(&net, "tire_l", 1),
            ],
            vec![fr(&net, "strut_l", 0), fr(&net, "strut_r", 0)],
            vec![fr(&net, "tire_l", 1), fr(&net, "tire_r", 1)],
            vec![
                Load::force(chassis, [0.02, 0.5], [0.0, -4000.0]),
                Load::force(chassis, [0.0, 0.45], [-3500.0, 0.0]),
            ],
        )
    };
    let inputs = vec![0.01; primaries.len()];
    let known_values = vec![1200.0, 2300.0][..known.len()].to_vec();
    let mut kin = KinematicSolver::new(&net, &primaries);
    let mut spec = StaticSpec::actuators(actuators);
    spec.known = known;
    let mut st = StaticSolver::new(&net, spec);
    assert!(kin.solve(&net, &inputs).status.is_ok());
    assert!(st.solve(&net, &known_values, &loads).status.is_ok());
    let couplings = net.couplings().len();
    let mut group = c.benchmark_group(format!("davies_{label}_{couplings}_couplings"));
    group.bench_function("velocity_solve", |b| {
        b.iter(|| black_box(kin.solve(black_box(&net), black_box(&inputs)).phi[0]))
    });
    group.bench_function("static_solve", |b| {
        b.iter(|| {
            black_box(
                st.solve(black_box(&net), black_box(&known_values), black_box(&loads))
                    .actuators[0],
            )
        })
    });
    group.finish();
}

fn davies(c: &mut Criterion) {
    bench_network(c, "one_side", true);
    bench_network(c, "roll_plane", false);
}

criterion_group!(benches, davies);
criterion_main!(benches);
