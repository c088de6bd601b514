//! Accessors: the model's sizes and names, the scenario's configuration, and what the
//! last tick commanded (`K_j`, its flags, the chosen points). None of them allocates when
//! it succeeds, so they may run inside the loop.

use std::ffi::c_char;

use crate::controller::{Controller, mp_controller, read_controller};
use crate::ffi::{checked_mut, put, put_versioned, row_major3, write, write_matrix};
use crate::status::{Failure, Outcome, mp_status, write_text};

/// The library's version, `MAJOR.MINOR.PATCH`, NUL-terminated, static.
#[unsafe(no_mangle)]
pub extern "C" fn mp_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// The number of joints `n` of the controller's chain: the length of every joint vector
/// (`q`, `qdot`, `q_d`, `tau`); matrices are `n x n`.
///
/// # Safety
/// `ctl` is a live handle that no other thread is using; `n` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_dof(ctl: *const mp_controller, n: *mut usize) -> mp_status {
    // SAFETY: the caller promises `n` is NULL or writable.
    let body = |c: &Controller| unsafe { put(n, c.model.dof(), "n") };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// The scenario's configuration (`[state] q`) [rad or m], `n` doubles in chain order: a
/// natural `q_d` for a first test.
///
/// # Safety
/// `ctl` is a live handle that no other thread is using; `out` is NULL or points to `n`
/// writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_scenario_q(
    ctl: *const mp_controller,
    out: *mut f64,
    n: usize,
) -> mp_status {
    // SAFETY: the caller promises `n` writable doubles at `out`.
    let body = |c: &Controller| unsafe { write_joints(c, &c.q, out, n) };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// A joint vector (one value per joint) to the caller's `out` of `n` values: checked
/// not NULL, aligned, and `n` the number of joints.
///
/// # Safety
/// `out` is NULL or points to `n` writable values.
unsafe fn write_joints<T: Copy>(c: &Controller, values: &[T], out: *mut T, n: usize) -> Outcome {
    let out = checked_mut(out, "out")?;
    c.check_joints(n)?;
    // SAFETY: checked non-NULL and aligned; the caller promises `n` values of room, and
    // `n` is the number of joints, `values.len()`.
    unsafe { write(values, out) };
    Ok(())
}

/// The joint stiffness `K_j` the last tick applied (`n x n` [N m/rad, or N/m for a
/// prismatic joint]; zero before the first), written ROW-major to `out`
/// (`out[i * n + j]` = row i, column j), which holds `len = n * n` doubles. With the
/// stiffness transition or the tank (`[command]`; the transition is on by default) it is
/// the applied stiffness on its way to `mp_target_stiffness`'s, which it equals once the
/// target moves slower than the transition's rates.
///
/// # Safety
/// `ctl` is a live handle that no other thread is using; `out` is NULL or points to
/// `len` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_joint_stiffness(
    ctl: *const mp_controller,
    out: *mut f64,
    len: usize,
) -> mp_status {
    let body = |c: &Controller| {
        // SAFETY: forwarded from the caller.
        unsafe { write_matrix(c.data.command().joint_stiffness(), out, len) }
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// The target stiffness `K_g` of the last tick (`n x n`, ROW-major as
/// `mp_joint_stiffness`): the solve's `K_j` in contact (with the self-motion stiffness
/// if `[command]` asks), the free arm's while the contact is lost; the applied stiffness
/// moves toward it by at most `stiffness_rate * dt` per entry and tick.
///
/// # Safety
/// As `mp_joint_stiffness`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_target_stiffness(
    ctl: *const mp_controller,
    out: *mut f64,
    len: usize,
) -> mp_status {
    let body = |c: &Controller| {
        // SAFETY: forwarded from the caller.
        unsafe { write_matrix(c.data.command().target_stiffness(), out, len) }
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// Per joint, how much the last tick's torque and torque-rate limits took off its
/// torque: `tau_law - tau` [N m or N] (`n` doubles; zero where the joint did not
/// saturate, and everywhere without limits).
///
/// # Safety
/// `ctl` is a live handle that no other thread is using; `out` is NULL or points to `n`
/// writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_saturation(
    ctl: *const mp_controller,
    out: *mut f64,
    n: usize,
) -> mp_status {
    let body = |c: &Controller| {
        let saturation = c.data.command().saturation().as_slice();
        // SAFETY: the caller promises `n` writable doubles at `out`.
        unsafe { write_joints(c, saturation, out, n) }
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// Per joint, whether the last tick found it within `[command] position_margin` of a
/// URDF position limit (`n` bools).
///
/// # Safety
/// `ctl` is a live handle that no other thread is using; `out` is NULL or points to `n`
/// writable bools.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_near_position_limit(
    ctl: *const mp_controller,
    out: *mut bool,
    n: usize,
) -> mp_status {
    let body = |c: &Controller| {
        let near = c.data.command().near_position_limit();
        // SAFETY: the caller promises `n` writable bools at `out`.
        unsafe { write_joints(c, near, out, n) }
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// The joint damping `B_j` of eq. (32) (`n x n` [N m s/rad]), ROW-major as
/// `mp_joint_stiffness`.
///
/// # Safety
/// As `mp_joint_stiffness`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_damping(
    ctl: *const mp_controller,
    out: *mut f64,
    len: usize,
) -> mp_status {
    let body = |c: &Controller| {
        // SAFETY: forwarded from the caller.
        unsafe { write_matrix(c.model.damping(), out, len) }
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// What the last tick says of itself (`control::Command`'s flags; `mp_get_command_info`).
/// The caller sets `size = sizeof(mp_command_info)`; the library fills the fields that
/// fit in it, zeroes any bytes beyond its own version's, and sets `size` to the bytes it
/// filled. Fields added later are appended at the end, so a caller compiled with an
/// earlier header (the first version ends at `compliance_error`) keeps working.
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct mp_command_info {
    /// `sizeof(mp_command_info)` as the caller compiled it (set by the caller; the
    /// library sets it to the bytes it filled, the smaller of that and its own size).
    pub size: usize,
    /// The rank of what the method inverts (`solver::Solution::rank`).
    pub rank: usize,
    /// The number of points chosen near obstacles (`mp_get_chosen_point` 0 .. this - 1).
    pub chosen_points: usize,
    /// The target is met exactly in the method's model.
    pub realizable: bool,
    /// Every point is restrained by the closed chain: when false, a force at some point
    /// moves it without bound.
    pub bounded: bool,
    /// The closed-chain evaluation ran this tick (`mp_options.evaluate`): the three
    /// fields below are meaningful only then.
    pub evaluated: bool,
    /// `sym(K_theta)` (arm and object) is positive semidefinite.
    pub stable: bool,
    /// The same test on `sym(K_j)` alone: the arm stays stable if the contact is lost.
    pub free_arm_stable: bool,
    /// `||C_true - C*||_F / ||C*||_F` [-]; NaN when unbounded or not evaluated.
    pub compliance_error: f64,
    // The second version: what a real robot needs (`mp_options.command`).
    /// The energy tank's level after the tick [J]; NaN without a tank.
    pub tank_level: f64,
    /// The number of self-motion directions that got the self-motion stiffness (0 when
    /// it is off).
    pub self_motion_directions: usize,
    /// The tank held a stiffness change back this tick (it would have injected more
    /// energy than the tank held): the applied stiffness waits.
    pub held_back: bool,
    /// Some joint saturated (torque or torque-rate limit): `mp_saturation` says by how
    /// much.
    pub saturated: bool,
    /// Some joint is within the position margin of a URDF limit:
    /// `mp_near_position_limit` says which.
    pub near_position_limit: bool,
    /// The contact state the tick used (`mp_set_contact`, or decided from
    /// `mp_set_measured_force` with hysteresis).
    pub in_contact: bool,
}

/// The size of the first published `mp_command_info` (up to `compliance_error`).
const COMMAND_INFO_V1: usize = std::mem::offset_of!(mp_command_info, tank_level);

/// The last tick's flags, into `*out` (set `out->size` first).
///
/// # Safety
/// `ctl` is a live handle that no other thread is using; `out` is NULL or points to
/// `out->size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_get_command_info(
    ctl: *const mp_controller,
    out: *mut mp_command_info,
) -> mp_status {
    let body = |c: &Controller| {
        let command = c.data.command();
        let evaluation = command.evaluation();
        let info = mp_command_info {
            size: std::mem::size_of::<mp_command_info>(),
            rank: command.rank(),
            chosen_points: command.chosen_points().len(),
            realizable: command.realizable(),
            bounded: command.bounded(),
            evaluated: evaluation.is_some(),
            stable: evaluation.is_some_and(|e| e.stable),
            free_arm_stable: evaluation.is_some_and(|e| e.free_arm_stable),
            compliance_error: evaluation
                .and_then(|e| e.compliance_error)
                .unwrap_or(f64::NAN),
            tank_level: command.tank_level().unwrap_or(f64::NAN),
            self_motion_directions: command.self_motion_directions(),
            held_back: command.held_back(),
            saturated: command.saturated(),
            near_position_limit: command.near_position_limit().iter().any(|x| *x),
            in_contact: command.in_contact(),
        };
        // SAFETY: forwarded from the caller.
        unsafe { put_versioned(out, &info, COMMAND_INFO_V1, "out") }
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// A point the last tick chose near an obstacle (`control::Command::chosen_points`).
/// The caller sets `size = sizeof(mp_chosen_point)`, as for `mp_command_info`
/// (`mp_get_chosen_point` fills it).
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct mp_chosen_point {
    /// `sizeof(mp_chosen_point)` as the caller compiled it (set by the caller; the
    /// library sets it to the bytes it filled, as for `mp_command_info`).
    pub size: usize,
    /// The obstacle's index (`mp_obstacle_name`).
    pub obstacle: usize,
    /// The link the point is on: its index among the robot's links (`mp_link_name`).
    pub link: usize,
    /// The point in the link's frame [m].
    pub offset: [f64; 3],
    /// Signed distance to the obstacle [m] (negative when penetrating).
    pub distance: f64,
    /// Unit normal from the link toward the obstacle, base frame.
    pub normal: [f64; 3],
    /// The point frame's orientation relative to the base, ROW-major 3 x 3: its first
    /// axis points toward the obstacle (the stiffness targets are in this frame).
    pub rotation: [f64; 9],
}

/// The `index`-th point the last tick chose (`0 <= index < chosen_points` of
/// `mp_command_info`), in obstacle order.
///
/// # Safety
/// `ctl` is a live handle that no other thread is using; `out` is NULL or points to
/// `out->size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_get_chosen_point(
    ctl: *const mp_controller,
    index: usize,
    out: *mut mp_chosen_point,
) -> mp_status {
    let body = |c: &Controller| {
        let chosen = c.data.command().chosen_points();
        let p = chosen.get(index).ok_or_else(|| {
            Failure::new(
                mp_status::MP_ERR_RANGE,
                format!(
                    "index is {index}, but the last tick chose {} points",
                    chosen.len()
                ),
            )
        })?;
        let point = mp_chosen_point {
            size: std::mem::size_of::<mp_chosen_point>(),
            obstacle: p.obstacle,
            link: p.link.0,
            offset: [p.offset.x, p.offset.y, p.offset.z],
            distance: p.distance,
            normal: [p.normal.x, p.normal.y, p.normal.z],
            rotation: row_major3(p.rotation.matrix()),
        };
        // SAFETY: forwarded from the caller.
        unsafe { put_versioned(out, &point, size_of::<mp_chosen_point>(), "out") }
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// The number of obstacles of the scenario (0 without any).
///
/// # Safety
/// `ctl` is a live handle that no other thread is using; `count` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_obstacle_count(
    ctl: *const mp_controller,
    count: *mut usize,
) -> mp_status {
    // SAFETY: the caller promises `count` is NULL or writable.
    let body = |c: &Controller| unsafe { put(count, c.obstacles.len(), "count") };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// Writes a name of `names` to `buf` (`len` bytes, NUL-terminated).
///
/// # Safety
/// `buf` is NULL or points to `len` writable bytes.
unsafe fn name_of<'a>(
    names: impl ExactSizeIterator<Item = &'a str>,
    index: usize,
    what: &str,
    buf: *mut c_char,
    len: usize,
) -> Outcome {
    if buf.is_null() {
        return Err(Failure::null("buf"));
    }
    let count = names.len();
    let name = names.into_iter().nth(index).ok_or_else(|| {
        Failure::new(
            mp_status::MP_ERR_RANGE,
            format!("{what} index is {index}, but there are {count}"),
        )
    })?;
    // SAFETY: the caller promises `len` writable bytes at `buf`.
    match unsafe { write_text(name, buf, len) } {
        mp_status::MP_OK => Ok(()),
        status => Err(Failure::new(
            status,
            format!("the {what} name '{name}' needs {} bytes", name.len() + 1),
        )),
    }
}

/// The name of obstacle `index` (as in the scenario; `mp_set_obstacle_pose` takes it),
/// NUL-terminated in `buf` (`len` bytes; `MP_ERR_TRUNCATED` if it was cut).
///
/// # Safety
/// `ctl` is a live handle that no other thread is using; `buf` is NULL or points to `len`
/// writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_obstacle_name(
    ctl: *const mp_controller,
    index: usize,
    buf: *mut c_char,
    len: usize,
) -> mp_status {
    let body = |c: &Controller| {
        // SAFETY: forwarded from the caller.
        unsafe {
            name_of(
                c.obstacles.iter().map(String::as_str),
                index,
                "obstacle",
                buf,
                len,
            )
        }
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// The name of the robot's link `index` (`mp_chosen_point.link`), as `mp_obstacle_name`.
///
/// # Safety
/// As `mp_obstacle_name`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_link_name(
    ctl: *const mp_controller,
    index: usize,
    buf: *mut c_char,
    len: usize,
) -> mp_status {
    let body = |c: &Controller| {
        let links = c.links.iter().map(String::as_str);
        // SAFETY: forwarded from the caller.
        unsafe { name_of(links, index, "link", buf, len) }
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// The name of the chain's joint `index` (`0 <= index < n`: the order of `q`), as
/// `mp_obstacle_name`.
///
/// # Safety
/// As `mp_obstacle_name`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_joint_name(
    ctl: *const mp_controller,
    index: usize,
    buf: *mut c_char,
    len: usize,
) -> mp_status {
    let body = |c: &Controller| {
        let names = c.model.chain().variables().iter().map(|v| v.name.as_str());
        // SAFETY: forwarded from the caller.
        unsafe { name_of(names, index, "joint", buf, len) }
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// The pose the next tick uses for obstacle `index` (as set by the scenario or
/// `mp_set_obstacle_pose`): its position (3 doubles [m]) and rotation (9 doubles,
/// ROW-major) in the chain's base frame. Either output may be NULL (not written).
///
/// # Safety
/// `ctl` is a live handle that no other thread is using; `position` is NULL or points to
/// 3 writable doubles, `rotation` NULL or to 9.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_get_obstacle_pose(
    ctl: *const mp_controller,
    index: usize,
    position: *mut f64,
    rotation: *mut f64,
) -> mp_status {
    let body = |c: &Controller| -> Outcome {
        let count = c.obstacles.len();
        let distances = match c.data.distances() {
            Some(d) if index < count => d,
            _ => {
                return Err(Failure::new(
                    mp_status::MP_ERR_RANGE,
                    format!("obstacle index is {index}, but there are {count}"),
                ));
            }
        };
        let pose = distances.obstacle_pose(index);
        if !position.is_null() {
            let out = checked_mut(position, "position")?;
            // SAFETY: non-NULL, aligned, and the caller promises 3 writable doubles.
            unsafe { write(pose.translation.vector.as_slice(), out) };
        }
        if !rotation.is_null() {
            let out = checked_mut(rotation, "rotation")?;
            let rows = row_major3(pose.rotation.to_rotation_matrix().matrix());
            // SAFETY: non-NULL, aligned, and the caller promises 9 writable doubles.
            unsafe { write(&rows, out) };
        }
        Ok(())
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}
