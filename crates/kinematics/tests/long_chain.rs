//! A 100 000-link chain loads, builds a chain, and runs fk and a tip Jacobian on a thread
//! with the default 2 MiB stack: nothing in the crate recurses over the tree.

mod common;

use approx::assert_relative_eq;
use kinematics::{Data, Frame, LinkPoint, LoadOptions, Robot, fk, jacobian};
use nalgebra::Vector3;

/// Number of joints (and links below the root).
const N: usize = 100_000;
/// Rust's default stack size for spawned threads [bytes].
const DEFAULT_STACK: usize = 2 * 1024 * 1024;

#[test]
fn hundred_thousand_links_on_a_default_stack() {
    let text = common::long_chain_urdf(N);
    std::thread::Builder::new()
        .stack_size(DEFAULT_STACK)
        .spawn(move || {
            let robot = Robot::from_urdf_str(&text, &LoadOptions::default()).unwrap();
            assert_eq!(robot.links.len(), N + 1);
            assert!(robot.warnings.is_empty());
            let tip = format!("l{N}");
            let chain = robot.chain("l0", &tip).unwrap();
            assert_eq!(chain.nq(), N);
            let mut data = Data::new(&chain);
            // At q = 0 the chain is straight along x: each joint sits 0.01 m further.
            let poses = fk(&chain, &mut data, &vec![0.0; N]).unwrap();
            let point = LinkPoint::new(chain.tip(), Vector3::zeros());
            let length = 0.01 * N as f64;
            assert_relative_eq!(
                poses.point(&point).coords,
                Vector3::new(length, 0.0, 0.0),
                epsilon = 1e-9
            );
            let j = jacobian(&chain, poses, &point, Frame::LocalWorldAligned).unwrap();
            // Joint k (1-based) sits at x = 0.01 k with axis z, y, x for k mod 3 = 0, 1,
            // 2 (as written by `long_chain_urdf`); the tip moves with a × (tip - o).
            for k in [1usize, 2, 3, N - 1, N] {
                let lever = length - 0.01 * k as f64;
                let col = j.column(k - 1);
                let axis = [Vector3::z(), Vector3::y(), Vector3::x()][k % 3];
                assert_relative_eq!(col.fixed_rows::<3>(3).into_owned(), axis, epsilon = 1e-12);
                let v = axis.cross(&Vector3::new(lever, 0.0, 0.0));
                assert_relative_eq!(col.fixed_rows::<3>(0).into_owned(), v, epsilon = 1e-9);
            }
        })
        .unwrap()
        .join()
        .expect("the 100 000-link chain ran without overflowing a 2 MiB stack");
}
