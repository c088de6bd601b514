//! criterion benchmarks of the C API's overhead (`multipoint-capi`): the same tick through
//! `control::step` and through `mp_step` (its checks, the handle, the panic boundary, the
//! copy of `tau` into the caller's buffer), measured in the same run, and the same for
//! eq. (32) alone, `control::apply` against `mp_apply`, where the work under the wrapper is
//! small enough (about a hundred nanoseconds) that the wrapper's own cost shows:
//!
//! - `capi/control_step/iiwa14_sphere`, `capi/mp_step/iiwa14_sphere`: a whole tick on
//!   `robots/scenarios/iiwa14_obstacle.toml` (the post beside the elbow);
//! - `capi/control_apply/iiwa14_sphere`, `capi/mp_apply/iiwa14_sphere`: eq. (32) with the
//!   gains held.
//!
//! Inputs: 16 configurations within 0.02 rad of the scenario's `q` (fixed-seed LCG),
//! cycled; both sides get the same ones. The overhead is `mp_* - control::*`.
//!
//! Calling a C ABI is `unsafe` in Rust whoever calls it, so this file (the C API's bench,
//! nothing else of the package) allows it, each block with its `// SAFETY:` line.
#![allow(unsafe_code)]

mod common;

use std::ffi::CString;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group};

use common::Lcg;
use control::ControlData;
use multipoint::Scenario;
use multipoint_capi::{
    mp_apply, mp_controller, mp_controller_free, mp_controller_from_file, mp_status, mp_step,
};

fn bench(c: &mut Criterion) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/scenarios/iiwa14_obstacle.toml");
    let scenario = Scenario::load(&path).unwrap();
    let model = scenario.model_for(None);
    let mut data = ControlData::new(&model);
    let m = model.dof();
    let q_d = scenario.q.clone();
    let mut rng = Lcg(17);
    let qs: Vec<Vec<f64>> = (0..16)
        .map(|_| q_d.iter().map(|v| v + rng.symmetric(0.02)).collect())
        .collect();
    let qdot = vec![0.01; m];
    let c_path = CString::new(path.to_str().unwrap()).unwrap();
    let mut ctl = std::ptr::null_mut();
    // SAFETY: a NUL-terminated path, default options, a writable `out`.
    let status = unsafe { mp_controller_from_file(c_path.as_ptr(), std::ptr::null(), &mut ctl) };
    assert_eq!(status, mp_status::MP_OK);
    let mut tau = vec![0.0; m];
    for q in &qs {
        control::step(&model, &mut data, q, &qdot, &q_d).unwrap();
        // SAFETY: a live handle; every buffer holds `m` doubles.
        let s = unsafe {
            mp_step(
                ctl,
                q.as_ptr(),
                qdot.as_ptr(),
                q_d.as_ptr(),
                tau.as_mut_ptr(),
                m,
            )
        };
        assert_eq!(s, mp_status::MP_OK);
    }

    let mut group = c.benchmark_group("capi");
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(3));
    // Each tick both ways: `control::step` against `mp_step` (the whole tick), then
    // `control::apply` against `mp_apply` (gains held, the wrapper's cost seen plainly).
    type RustTick = for<'d> fn(
        &control::ControlModel,
        &'d mut ControlData,
        &[f64],
        &[f64],
        &[f64],
    ) -> control::Result<&'d control::Command>;
    type CTick = unsafe extern "C" fn(
        *mut mp_controller,
        *const f64,
        *const f64,
        *const f64,
        *mut f64,
        usize,
    ) -> mp_status;
    let ticks: [(&str, RustTick, CTick); 2] = [
        ("step", control::step, mp_step),
        ("apply", control::apply, mp_apply),
    ];
    let mut i = 0;
    for (name, rust, c_tick) in ticks {
        group.bench_function(format!("control_{name}/iiwa14_sphere"), |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                let command = rust(&model, &mut data, &qs[i], &qdot, &q_d).unwrap();
                tau.copy_from_slice(command.tau().as_slice());
                black_box(&tau);
            })
        });
        group.bench_function(format!("mp_{name}/iiwa14_sphere"), |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                // SAFETY: a live handle; every buffer holds `m` doubles.
                let s = unsafe {
                    c_tick(
                        ctl,
                        qs[i].as_ptr(),
                        qdot.as_ptr(),
                        q_d.as_ptr(),
                        tau.as_mut_ptr(),
                        m,
                    )
                };
                black_box((s, &tau));
            })
        });
    }
    group.finish();
    // SAFETY: a live handle, freed once.
    assert_eq!(unsafe { mp_controller_free(ctl) }, mp_status::MP_OK);
}

criterion_group!(benches, bench);
criterion::criterion_main!(benches);
