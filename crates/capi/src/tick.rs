//! The per-tick calls: `mp_step` (select, re-solve, eq. 32), `mp_apply` (eq. 32 with the
//! gains held), `mp_set_obstacle_pose`, `mp_reset_selection`. None of them allocates
//! when it succeeds.

use std::ffi::c_char;

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::controller::{Controller, mp_controller, with_controller};
use crate::ffi::{array, checked_mut, row_major3, slice, text, write};
use crate::status::{Failure, Outcome, mp_status};

/// Largest deviation from orthonormality accepted in a rotation matrix (no unit; the Python
/// bindings' `ROTATION_TOLERANCE`): a matrix written to six decimals (each entry within
/// 5e-7) has `R^T R - I` up to about 3e-6; anything further is not a rotation. An
/// accepted matrix is replaced by the nearest rotation.
pub const MP_ROTATION_TOLERANCE: f64 = 1e-5;

/// Which law a tick runs.
#[derive(Debug, Clone, Copy)]
enum Law {
    /// `control::step`.
    Step,
    /// `control::apply`.
    Apply,
}

/// The body of `mp_step` and `mp_apply`.
///
/// # Safety
/// As `mp_step`.
unsafe fn tick(
    ctl: *mut mp_controller,
    law: Law,
    [q, qdot, q_d]: [*const f64; 3],
    tau_out: *mut f64,
    n: usize,
) -> mp_status {
    let body = |c: &mut Controller| -> Outcome {
        // Every pointer is checked before the length, so a NULL is named even when `n`
        // is wrong too.
        // SAFETY: the caller promises `n` readable doubles at each, unchanged during the
        // call.
        let (q, qdot, q_d) = unsafe {
            (
                slice(q, n, "q")?,
                slice(qdot, n, "qdot")?,
                slice(q_d, n, "q_d")?,
            )
        };
        let tau_out = checked_mut(tau_out, "tau_out")?;
        c.check_joints(n)?;
        let command = match law {
            Law::Step => multipoint::control::step(&c.model, &mut c.data, q, qdot, q_d),
            Law::Apply => multipoint::control::apply(&c.model, &mut c.data, q, qdot, q_d),
        }
        .map_err(|e| Failure::control(&e))?;
        // The input slices are dead here, so writing `tau_out` may overwrite one of them.
        // SAFETY: checked non-NULL and aligned, and the caller promises room for `n`
        // doubles, the length of `tau`.
        unsafe { write(command.tau().as_slice(), tau_out) };
        Ok(())
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { with_controller(ctl, body) }
}

/// One control tick (`control::step`): forward kinematics at `q`, the distances to the
/// obstacles (at the poses last set) and the points they choose, the virtual arms, `K_j`
/// re-solved by the controller's method, and the torque of eq. (32)
///
/// `tau = -K_j (q - q_d) - B_j qdot (+ g(q))`,
///
/// written to `tau_out`. Every buffer holds `n` doubles, one per joint of the chain in
/// chain order (base to tip; `mp_dof` gives `n`): `q` and `q_d` [rad, or m for a
/// prismatic joint], `qdot` [rad/s or m/s], `tau_out` [N m or N]. `tau_out` may be one
/// of the input buffers. Allocates nothing.
///
/// Errors: `MP_ERR_NULL` (a NULL buffer), `MP_ERR_LENGTH` (`n` is not the number of
/// joints), `MP_ERR_NOT_FINITE` (a NaN or infinity in an input), `MP_ERR_CONTROL` (the
/// solve failed). On an error `tau_out` is not written: command what your robot does
/// when its controller fails (hold, brake, gravity only).
///
/// # Safety
/// `ctl` is a live handle that no other thread is using; `q`, `qdot`, `q_d` are NULL or
/// point to `n` readable doubles and `tau_out` is NULL or points to `n` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_step(
    ctl: *mut mp_controller,
    q: *const f64,
    qdot: *const f64,
    q_d: *const f64,
    tau_out: *mut f64,
    n: usize,
) -> mp_status {
    // SAFETY: the caller's promises, forwarded.
    unsafe { tick(ctl, Law::Step, [q, qdot, q_d], tau_out, n) }
}

/// Eq. (32) with the gains of the last `mp_step` held (`control::apply`: no selection, no
/// re-solve): for a torque loop faster than the re-solve. Buffers, units and errors as
/// `mp_step`; before any `mp_step`, `K_j` is zero (damping and gravity only).
///
/// # Safety
/// As `mp_step`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_apply(
    ctl: *mut mp_controller,
    q: *const f64,
    qdot: *const f64,
    q_d: *const f64,
    tau_out: *mut f64,
    n: usize,
) -> mp_status {
    // SAFETY: the caller's promises, forwarded.
    unsafe { tick(ctl, Law::Apply, [q, qdot, q_d], tau_out, n) }
}

/// A rotation matrix from 9 doubles, row-major, checked orthonormal within
/// [`MP_ROTATION_TOLERANCE`] with determinant +1, as the nearest rotation.
fn rotation(r: &[f64]) -> Outcome<Rotation3<f64>> {
    if let Some(i) = r.iter().position(|x| !x.is_finite()) {
        return Err(Failure::new(
            mp_status::MP_ERR_NOT_FINITE,
            format!("rotation[{i}] is not finite"),
        ));
    }
    let m = Matrix3::from_row_slice(r);
    let deviation = (m.transpose() * m - Matrix3::identity()).amax();
    let det = m.determinant();
    if deviation > MP_ROTATION_TOLERANCE || (det - 1.0).abs() > MP_ROTATION_TOLERANCE {
        return Err(Failure::new(
            mp_status::MP_ERR_INVALID,
            format!("rotation is not a rotation: |R^T R - I| = {deviation:.3e}, det = {det:.6}"),
        ));
    }
    Ok(Rotation3::from_matrix(&m))
}

/// The pose `mp_set_obstacle_pose` sets for `position` [m] and the row-major `rotation`,
/// or `None` where it refuses them: what a Rust check of the C API replays, so that both
/// sides build the same isometry bit for bit.
pub fn obstacle_pose(position: &[f64; 3], rotation: &[f64; 9]) -> Option<Isometry3<f64>> {
    pose(position, rotation).ok()
}

/// [`obstacle_pose`], with the reason for a refusal.
fn pose(position: &[f64; 3], rotation_row_major: &[f64; 9]) -> Outcome<Isometry3<f64>> {
    if let Some(i) = position.iter().position(|x| !x.is_finite()) {
        return Err(Failure::new(
            mp_status::MP_ERR_NOT_FINITE,
            format!("position[{i}] is not finite"),
        ));
    }
    let r = rotation(rotation_row_major)?;
    Ok(Isometry3::from_parts(
        Translation3::from(Vector3::from_column_slice(position)),
        UnitQuaternion::from_rotation_matrix(&r),
    ))
}

/// Moves the obstacle `name` to `position` (3 doubles [m]) with orientation `rotation`
/// (3 x 3, 9 doubles, ROW-major: `rotation[3 * i + j]` is row i, column j), both in the
/// chain's base frame, for the next ticks: perception updates obstacles between ticks.
/// `rotation` NULL keeps the obstacle's current orientation. A rotation must be
/// orthonormal to 1e-5 (it is replaced by the nearest rotation). Allocates nothing.
///
/// Errors: `MP_ERR_NULL`, `MP_ERR_UNKNOWN_NAME`, `MP_ERR_NOT_FINITE`, `MP_ERR_INVALID`
/// (not a rotation, not UTF-8).
///
/// # Safety
/// `ctl` is a live handle that no other thread is using; `name` is NULL or a
/// NUL-terminated string; `position` is NULL or points to 3 readable doubles; `rotation`
/// is NULL or points to 9.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_set_obstacle_pose(
    ctl: *mut mp_controller,
    name: *const c_char,
    position: *const f64,
    rotation: *const f64,
) -> mp_status {
    let body = |c: &mut Controller| -> Outcome {
        // SAFETY: the caller promises a NUL-terminated string.
        let name = unsafe { text(name, "name") }?;
        // SAFETY: the caller promises 3 readable doubles.
        let p = unsafe { array::<3>(position, "position") }?;
        let index = c.obstacles.iter().position(|o| o == name).ok_or_else(|| {
            Failure::new(
                mp_status::MP_ERR_UNKNOWN_NAME,
                format!("no obstacle is named '{name}'"),
            )
        })?;
        let r: [f64; 9] = if rotation.is_null() {
            let current = c
                .data
                .distances()
                .expect("a model with obstacles has distances")
                .obstacle_pose(index)
                .rotation
                .to_rotation_matrix();
            row_major3(current.matrix())
        } else {
            // SAFETY: the caller promises 9 readable doubles.
            unsafe { array::<9>(rotation, "rotation") }?
        };
        let pose = pose(&p, &r)?;
        c.data
            .set_obstacle_pose(name, &pose)
            .map_err(|e| Failure::control(&e))
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { with_controller(ctl, body) }
}

/// Forgets the selection history: the next `mp_step` chooses points without hysteresis
/// (after a jump in the state, or when a loop restarts).
///
/// # Safety
/// `ctl` is a live handle that no other thread is using.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_reset_selection(ctl: *mut mp_controller) -> mp_status {
    let body = |c: &mut Controller| -> Outcome {
        c.data.reset_selection();
        Ok(())
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { with_controller(ctl, body) }
}

/// Tells the next ticks whether the contact is made, for `contact_detection = "given"`
/// (the default of `[command]`; in contact until told otherwise). When the contact is
/// lost the applied stiffness moves, continuously and through the energy tank, to the
/// free arm's stiffness that holds `q_d` in every direction; when it is made again, back
/// (`mp_command_info.in_contact` reports the state a tick used). Allocates nothing.
///
/// # Safety
/// `ctl` is a live handle that no other thread is using.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_set_contact(ctl: *mut mp_controller, in_contact: bool) -> mp_status {
    let body = |c: &mut Controller| -> Outcome {
        c.data.set_contact(in_contact);
        Ok(())
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { with_controller(ctl, body) }
}

/// The measured contact force [N] for `contact_detection = "wrench"`: `len` doubles
/// (1 to 3: the force's components in any frame; not a wrench's moment, whose unit
/// differs), whose Euclidean norm the next tick compares with `contact_make` and
/// `contact_lose` (hysteresis). With `contact_detection = "given"` it is kept and has no
/// effect. Allocates nothing.
///
/// Errors: `MP_ERR_NULL`, `MP_ERR_LENGTH` (`len` not 1 to 3), `MP_ERR_NOT_FINITE`.
///
/// # Safety
/// `ctl` is a live handle that no other thread is using; `force` is NULL or points to
/// `len` readable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_set_measured_force(
    ctl: *mut mp_controller,
    force: *const f64,
    len: usize,
) -> mp_status {
    let body = |c: &mut Controller| -> Outcome {
        // SAFETY: the caller promises `len` readable doubles.
        let force = unsafe { slice(force, len, "force") }?;
        if !(1..=3).contains(&len) {
            return Err(Failure::new(
                mp_status::MP_ERR_LENGTH,
                format!("len is {len}, but a force has 1 to 3 components"),
            ));
        }
        c.data
            .set_measured_force(force)
            .map_err(|e| Failure::control(&e))
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { with_controller(ctl, body) }
}

/// The period `dt` [s] of the next ticks (default `[command] period`, 1 ms): the rates
/// of the stiffness transition [N m/rad per s, N m/s], the tank's filling and the
/// torque-rate limit [N m/s] are per second, so a loop whose period varies (ros2_control's
/// `update(time, period)`, a libfranka callback's `Duration`) passes it before each tick.
/// Allocates nothing.
///
/// Errors: `MP_ERR_NOT_FINITE` (NaN, infinity), `MP_ERR_INVALID` (zero or negative).
///
/// # Safety
/// `ctl` is a live handle that no other thread is using.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_set_period(ctl: *mut mp_controller, dt: f64) -> mp_status {
    let body = |c: &mut Controller| -> Outcome {
        let status = if !dt.is_finite() {
            mp_status::MP_ERR_NOT_FINITE
        } else if dt <= 0.0 {
            mp_status::MP_ERR_INVALID
        } else {
            return c.data.set_period(dt).map_err(|e| Failure::control(&e));
        };
        Err(Failure::new(
            status,
            format!("dt is {dt}, expected a finite positive period [s]"),
        ))
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { with_controller(ctl, body) }
}

/// Starts again: the next `mp_step` is a first tick, as after the constructor (the
/// applied stiffness ramps from the gravity-compensation command, the tank is refilled
/// to its initial level, the torque-rate limit has no previous command). For a loop that
/// was stopped (ros2_control's `on_activate`, a libfranka `control` call after an error
/// recovery). The selection's history is kept (`mp_reset_selection` forgets it).
///
/// # Safety
/// `ctl` is a live handle that no other thread is using.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_restart(ctl: *mut mp_controller) -> mp_status {
    let body = |c: &mut Controller| -> Outcome {
        c.data.restart();
        Ok(())
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { with_controller(ctl, body) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_matrix_off_orthonormal_by_more_than_the_tolerance_is_refused() {
        // A rotation about z by 0.3 rad scaled by 1 + 2e-5: R^T R - I = 4e-5 + 4e-10 on
        // the diagonal, beyond 1e-5; scaled by 1 + 2e-6 it is 4e-6, within.
        let (c, s) = (0.3_f64.cos(), 0.3_f64.sin());
        let r = [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0];
        let scaled = |k: f64| r.map(|x| x * k);
        assert_eq!(
            rotation(&scaled(1.0 + 2e-5)).unwrap_err().status,
            mp_status::MP_ERR_INVALID
        );
        let near = rotation(&scaled(1.0 + 2e-6)).unwrap();
        // The nearest rotation of a scaled rotation is the rotation itself.
        assert!((near.angle() - 0.3).abs() < 1e-12);
        // Row-major: entry (0, 1) is -sin.
        assert!((near.matrix()[(0, 1)] + s).abs() < 1e-12);
        // A reflection (det -1) is not a rotation.
        let mirror = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0];
        assert_eq!(
            rotation(&mirror).unwrap_err().status,
            mp_status::MP_ERR_INVALID
        );
    }
}
