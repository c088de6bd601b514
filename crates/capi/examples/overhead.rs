//! The C API's per-call overhead in instructions, for callgrind (which counts exactly,
//! whatever the machine's load):
//!
//! ```sh
//! cargo build --release -p multipoint-capi --example overhead
//! for law in rust c; do for t in 1000 2000; do
//!   valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.$law.$t \
//!     target/release/examples/overhead $law $t step     # or apply, loop
//! done; done
//! ```
//!
//! Each run loads `robots/scenarios/iiwa14_obstacle.toml` once, then runs `TICKS` ticks
//! on the same inputs through `control::step` / `control::apply` (`rust`) or `mp_step` /
//! `mp_apply` (`c`): `step`, the whole tick; `apply`, eq. (32) with the gains held;
//! `loop`, a whole tick with what a real robot's C loop adds around it (`mp_set_period`,
//! `mp_set_contact` before, `mp_get_command_info` after; the Rust side calls the same
//! `ControlData` setters and reads the same `Command` fields). The per-tick cost of each
//! side is `(Ir(2000) - Ir(1000)) / 1000`, which cancels the loading; the overhead is
//! the difference of the two sides.
//!
//! Calling a C ABI is `unsafe` in Rust whoever calls it; this crate allows it.

use std::ffi::CString;
use std::hint::black_box;
use std::path::Path;

use multipoint::Scenario;
use multipoint::control::{self, ControlData};
use multipoint_capi::{
    mp_apply, mp_command_info, mp_controller_free, mp_controller_from_file, mp_get_command_info,
    mp_set_contact, mp_set_period, mp_status, mp_step,
};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: overhead rust|c TICKS step|apply|loop";
    let (law, ticks, what) = match args.as_slice() {
        [_, law, ticks, what] if ["step", "apply", "loop"].contains(&what.as_str()) => (
            law.clone(),
            ticks.parse::<usize>().expect(usage),
            what.clone(),
        ),
        _ => panic!("{usage}"),
    };
    let (step, around) = (what != "apply", what == "loop");
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/scenarios/iiwa14_obstacle.toml");
    let scenario = Scenario::load(&path).unwrap();
    let q_d = scenario.q.clone();
    let m = q_d.len();
    // The same walk on both sides: within 0.02 rad of q_d, 1 kHz.
    let state = |k: usize| -> (Vec<f64>, Vec<f64>) {
        let t = 1e-3 * k as f64;
        let q = (0..m)
            .map(|j| q_d[j] + 0.02 * (t * (1.0 + j as f64)).sin())
            .collect();
        let v = (0..m)
            .map(|j| 0.02 * (1.0 + j as f64) * (t * (1.0 + j as f64)).cos())
            .collect();
        (q, v)
    };
    let walk: Vec<_> = (0..64).map(state).collect();
    let mut tau = vec![0.0; m];
    let mut sum = 0.0;
    match law.as_str() {
        "rust" => {
            let model = scenario.model_for(None);
            let mut data = ControlData::new(&model);
            control::step(&model, &mut data, &q_d, &vec![0.0; m], &q_d).unwrap();
            for k in 0..ticks {
                let (q, v) = &walk[k % walk.len()];
                if around {
                    data.set_period(black_box(1e-3)).unwrap();
                    data.set_contact(black_box(true));
                }
                let command = if step {
                    control::step(&model, &mut data, q, v, &q_d)
                } else {
                    control::apply(&model, &mut data, q, v, &q_d)
                }
                .unwrap();
                tau.copy_from_slice(command.tau().as_slice());
                sum += tau[0];
                if around {
                    let c = data.command();
                    sum += f64::from(u8::from(c.held_back()))
                        + c.tank_level().unwrap_or(0.0)
                        + c.rank() as f64
                        + f64::from(u8::from(c.in_contact()));
                }
            }
        }
        "c" => {
            let c_path = CString::new(path.to_str().unwrap()).unwrap();
            let mut ctl = std::ptr::null_mut();
            // SAFETY: a NUL-terminated path, default options, a writable `out`.
            let s = unsafe { mp_controller_from_file(c_path.as_ptr(), std::ptr::null(), &mut ctl) };
            assert_eq!(s, mp_status::MP_OK);
            let zero = vec![0.0; m];
            // SAFETY: a live handle; every buffer holds `m` doubles.
            let s = unsafe {
                mp_step(
                    ctl,
                    q_d.as_ptr(),
                    zero.as_ptr(),
                    q_d.as_ptr(),
                    tau.as_mut_ptr(),
                    m,
                )
            };
            assert_eq!(s, mp_status::MP_OK);
            let mut info = mp_command_info {
                size: size_of::<mp_command_info>(),
                rank: 0,
                chosen_points: 0,
                realizable: false,
                bounded: false,
                evaluated: false,
                stable: false,
                free_arm_stable: false,
                compliance_error: 0.0,
                tank_level: 0.0,
                self_motion_directions: 0,
                held_back: false,
                saturated: false,
                near_position_limit: false,
                in_contact: false,
            };
            for k in 0..ticks {
                let (q, v) = &walk[k % walk.len()];
                let tick = if step { mp_step } else { mp_apply };
                // SAFETY: a live handle used by this thread alone; every buffer holds `m`
                // doubles; `info` is a whole mp_command_info with its size set.
                let s = unsafe {
                    if around {
                        mp_set_period(ctl, black_box(1e-3));
                        mp_set_contact(ctl, black_box(true));
                    }
                    let s = tick(
                        ctl,
                        q.as_ptr(),
                        v.as_ptr(),
                        q_d.as_ptr(),
                        tau.as_mut_ptr(),
                        m,
                    );
                    if around {
                        mp_get_command_info(ctl, &mut info);
                    }
                    s
                };
                assert_eq!(s, mp_status::MP_OK);
                sum += tau[0];
                if around {
                    sum += f64::from(u8::from(info.held_back))
                        + if info.tank_level.is_nan() {
                            0.0
                        } else {
                            info.tank_level
                        }
                        + info.rank as f64
                        + f64::from(u8::from(info.in_contact));
                }
            }
            // SAFETY: the live handle, freed once.
            unsafe { mp_controller_free(ctl) };
        }
        _ => panic!("{usage}"),
    }
    println!("{law} {ticks} {what}: {sum:e}");
}
