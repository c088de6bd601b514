//! criterion benchmarks of the kinematics: `fk/<model>`, `fk_jacobian/<model>` (fk, then
//! the tip link origin's LOCAL_WORLD_ALIGNED Jacobian, as Pinocchio's `fk_jacobian` in
//! `tools/pinocchio-bench-results.md`), and the baseline `k_fk_jacobian/<model>` with the
//! `k` crate on the same URDF. Models: robots/iiwa14.urdf (tip iiwa_link_ee) and
//! robots/generated/chain{3,8,16,32,64,128}.urdf (tip link<N>). Loading, Data and input
//! generation stay outside the timed closures; inputs are 64 configurations within the
//! limits from a fixed-seed LCG, cycled.

mod common;

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::{Chain, Data, Frame, LinkPoint, LoadOptions, Robot, fk, jacobian_into};
use nalgebra::{Matrix6xX, Vector3};

use common::Lcg;

/// Configurations per model, cycled (as many as the Pinocchio baseline draws).
const CONFIGURATIONS: usize = 64;

fn models() -> Vec<(String, PathBuf, String)> {
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    let mut m = vec![(
        "iiwa14".to_owned(),
        robots.join("iiwa14.urdf"),
        "iiwa_link_ee".to_owned(),
    )];
    for n in [3, 8, 16, 32, 64, 128] {
        m.push((
            format!("chain{n}"),
            robots.join(format!("generated/chain{n}.urdf")),
            format!("link{n}"),
        ));
    }
    m
}

/// Configurations uniform within each variable's limits (±pi without limits).
fn configurations(chain: &Chain) -> Vec<Vec<f64>> {
    let mut rng = Lcg(0x6d75_6c74_6970_6f69);
    (0..CONFIGURATIONS)
        .map(|_| {
            chain
                .variables()
                .iter()
                .map(|v| {
                    let (lo, hi) = v
                        .limit
                        .map_or((-std::f64::consts::PI, std::f64::consts::PI), |l| {
                            (l.lower, l.upper)
                        });
                    rng.uniform(lo, hi)
                })
                .collect()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let models = models();
    let mut loaded = Vec::new();
    for (name, path, tip) in &models {
        let robot = Robot::from_urdf_file(path, &LoadOptions::default()).expect("sample URDF");
        let base = robot.links[robot.root.0].name.clone();
        let chain = robot.chain(&base, tip).expect("sample chain");
        let qs = configurations(&chain);
        loaded.push((name.clone(), path.clone(), tip.clone(), chain, qs));
    }

    let mut group = c.benchmark_group("fk");
    for (name, _, _, chain, qs) in &loaded {
        let mut data = Data::new(chain);
        let mut i = 0;
        group.bench_function(name.as_str(), |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                let poses = fk(chain, &mut data, black_box(&qs[i])).unwrap();
                black_box(poses.link(chain.tip()).translation.x);
            })
        });
    }
    group.finish();

    let mut group = c.benchmark_group("fk_jacobian");
    for (name, _, _, chain, qs) in &loaded {
        let mut data = Data::new(chain);
        let mut out = Matrix6xX::zeros(chain.nq());
        let tip = LinkPoint::new(chain.tip(), Vector3::zeros());
        let mut i = 0;
        group.bench_function(name.as_str(), |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                let poses = fk(chain, &mut data, black_box(&qs[i])).unwrap();
                jacobian_into(chain, poses, &tip, Frame::LocalWorldAligned, &mut out).unwrap();
                black_box(&out);
            })
        });
    }
    group.finish();

    // The k crate (nalgebra 0.30): it only ever sees paths, names and Vec<f64>.
    let mut group = c.benchmark_group("k_fk_jacobian");
    for (name, path, tip, chain, qs) in &loaded {
        let k_chain = k::Chain::<f64>::from_urdf_file(path).expect("k loads the URDF");
        let end = k_chain.find_link(tip).expect("k finds the tip link");
        let arm = k::SerialChain::from_end(end);
        assert_eq!(
            arm.dof(),
            qs[0].len(),
            "{name}: k's chain has the same joints"
        );
        // Same numbers as ours (column-major in both), so the two time the same work.
        arm.set_joint_positions_unchecked(&qs[0]);
        arm.update_transforms();
        let theirs: Vec<f64> = k::jacobian(&arm).iter().copied().collect();
        let mut data = Data::new(chain);
        let poses = fk(chain, &mut data, &qs[0]).unwrap();
        let mut ours = Matrix6xX::zeros(chain.nq());
        let tip_point = LinkPoint::new(chain.tip(), Vector3::zeros());
        jacobian_into(
            chain,
            poses,
            &tip_point,
            Frame::LocalWorldAligned,
            &mut ours,
        )
        .unwrap();
        let gap = ours
            .iter()
            .zip(&theirs)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(gap < 1e-9, "{name}: k and kinematics disagree by {gap}");
        let mut i = 0;
        group.bench_function(name.as_str(), |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                arm.set_joint_positions_unchecked(black_box(&qs[i]));
                arm.update_transforms();
                black_box(k::jacobian(&arm));
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
