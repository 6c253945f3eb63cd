//! The per-pose solves allocate nothing once the solvers are built (counting allocator).
//! Only the test's own thread is counted: the test harness's threads may allocate at any
//! time (output capture, reporting), which made a process-wide count flaky.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use common::*;
use pushrod::davies::{Freedom, FreedomRef, KinematicSolver, Load, StaticSolver, StaticSpec};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Whether this thread's allocations are counted (const-initialised: no allocation).
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTED.try_with(Cell::get).unwrap_or(false) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn velocity_and_static_solves_do_not_allocate() {
    let mut net = roll_plane(false);
    let slip = |n: &pushrod::davies::Network, t: &str| FreedomRef {
        coupling: n.coupling_index(t).unwrap(),
        freedom: 1,
    };
    let primaries = [
        fr(&net, "strut_l"),
        fr(&net, "strut_r"),
        slip(&net, "tire_l"),
    ];
    let mut kin = KinematicSolver::new(&net, &primaries);
    let mut spec = StaticSpec::actuators(vec![fr(&net, "strut_l"), fr(&net, "strut_r")]);
    spec.known = vec![slip(&net, "tire_l"), slip(&net, "tire_r")];
    let mut st = StaticSolver::new(&net, spec);
    let chassis = net.body_index("chassis").unwrap();
    let loads = [
        Load::force(chassis, [0.02, 0.5], [0.0, -4000.0]),
        Load::force(chassis, [0.0, 0.45], [-3500.0, 0.0]),
    ];
    let known = [1200.0, 2300.0];
    let eye = fr(&net, "rk_cyl_l");
    COUNTED.with(|c| c.set(true));
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut sum = 0.0;
    for i in 0..100 {
        // A pose refresh (geometry only), then both solves.
        let at = [0.2770 + 1e-5 * i as f64, 0.7159];
        net.set_freedom(eye, Freedom::Revolute { at });
        let k = kin.solve(&net, &[0.01, -0.01, 0.0]);
        assert!(k.status.is_ok());
        sum += k.phi[0];
        let s = st.solve(&net, &known, &loads);
        assert!(s.status.is_ok());
        sum += s.actuators[0];
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTED.with(|c| c.set(false));
    assert!(sum.is_finite());
    assert_eq!(after - before, 0, "allocations during 200 solves");
}
