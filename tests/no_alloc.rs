//! The hot paths allocate nothing per call: forward kinematics and point Jacobians, the
//! virtual arms, RNEA / CRBA / ABA, and link–obstacle distances against primitives.
//! A counting global allocator (per thread, so parallel tests do not interfere) checks it
//! after one warm-up call.
#![allow(
    unsafe_code,
    reason = "a counting global allocator needs `unsafe impl GlobalAlloc`"
)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use multipoint::dynamics::{Data as DynData, Model, aba, crba, rnea};
use multipoint::kinematics::{Data, Frame, LinkPoint, LoadOptions, Robot, fk, jacobian_into};
use multipoint::virtual_arm::{VirtualArms, compute_virtual_arms};
use nalgebra::{Matrix6xX, Vector3};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations(mut f: impl FnMut()) -> u64 {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

fn iiwa() -> Robot {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/iiwa14.urdf");
    Robot::from_urdf_file(path, &LoadOptions::default()).unwrap()
}

#[test]
fn kinematics_and_virtual_arms_do_not_allocate() {
    let robot = iiwa();
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
    let mut data = Data::new(&chain);
    let mut j = Matrix6xX::zeros(chain.nq());
    let point = LinkPoint::new(chain.tip(), Vector3::new(0.0, 0.0, 0.05));
    let q = [0.1, 0.6, -0.2, -1.3, 0.3, 0.9, 0.1];
    let mut step = || {
        let poses = fk(&chain, &mut data, &q).unwrap();
        jacobian_into(&chain, poses, &point, Frame::LocalWorldAligned, &mut j).unwrap();
    };
    step();
    assert_eq!(allocations(&mut step), 0, "fk + jacobian_into");
    // The counter sees allocations: the allocating `jacobian` makes one.
    let poses = fk(&chain, &mut data, &q).unwrap();
    let counted = allocations(|| {
        std::hint::black_box(
            multipoint::kinematics::jacobian(&chain, poses, &point, Frame::LocalWorldAligned)
                .unwrap(),
        );
    });
    assert!(counted >= 1, "the counting allocator counts");

    let scenario = multipoint::Scenario::load(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/scenarios/iiwa14_elbow.toml"),
    )
    .unwrap();
    let mut data = Data::new(&scenario.chain);
    let mut arms = VirtualArms::new(&scenario.chain, &scenario.points);
    let mut arms_step = || {
        let poses = fk(&scenario.chain, &mut data, &scenario.q).unwrap();
        compute_virtual_arms(&scenario.chain, poses, &scenario.points, &mut arms).unwrap();
    };
    arms_step();
    assert_eq!(allocations(&mut arms_step), 0, "compute_virtual_arms");
}

#[test]
fn dynamics_does_not_allocate() {
    let robot = iiwa();
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").unwrap();
    let model = Model::new(&chain);
    let mut data = DynData::new(&model);
    let (q, v, a) = ([0.1, 0.6, -0.2, -1.3, 0.3, 0.9, 0.1], [0.3; 7], [0.1; 7]);
    let g = Vector3::new(0.0, 0.0, -9.81);
    let mut step = || {
        rnea(&model, &mut data, &q, &v, &a, &g).unwrap();
        crba(&model, &mut data, &q).unwrap();
        aba(&model, &mut data, &q, &v, &a, &g).unwrap();
    };
    step();
    assert_eq!(allocations(&mut step), 0, "rnea + crba + aba");
}

#[test]
fn distances_to_primitives_do_not_allocate() {
    let scenario = multipoint::Scenario::load(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("robots/scenarios/iiwa14_obstacle.toml"),
    )
    .unwrap();
    let mut obstacles = scenario.obstacles().unwrap().unwrap();
    let mut data = Data::new(&scenario.chain);
    let mut step = || {
        let poses = fk(&scenario.chain, &mut data, &scenario.q).unwrap();
        multipoint::geometry::distances(&obstacles.scene, poses, &mut obstacles.distances).unwrap();
    };
    step();
    assert_eq!(allocations(&mut step), 0, "distances (sphere obstacle)");
}
