//! Accessors: the model's sizes and names, the scenario's configuration, and what the
//! last tick commanded (`K_j`, its flags, the chosen points). None of them allocates when
//! it succeeds, so they may run inside the loop.

use std::ffi::c_char;

use crate::controller::{Controller, mp_controller, read_controller};
use crate::status::{Failure, Outcome, mp_status, write_text};
use crate::tick::{joints, output, write};

/// The library's version, `MAJOR.MINOR.PATCH`, NUL-terminated, static.
#[unsafe(no_mangle)]
pub extern "C" fn mp_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// Writes `value` to the caller's `out`.
///
/// # Safety
/// `out` is NULL or writable.
unsafe fn put<T>(out: *mut T, value: T, what: &str) -> Outcome {
    if out.is_null() {
        return Err(Failure::null(what));
    }
    if !out.is_aligned() {
        return Err(Failure::new(
            mp_status::MP_ERR_INVALID,
            format!("{what} is misaligned"),
        ));
    }
    // SAFETY: non-NULL, aligned, and the caller promises it is writable.
    unsafe { out.write(value) };
    Ok(())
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
    let body = |c: &Controller| -> Outcome {
        let out = output(out, "out")?;
        joints(c, n)?;
        // SAFETY: checked non-NULL and aligned; the caller promises `n` doubles of room.
        unsafe { write(&c.q, out) };
        Ok(())
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// Writes an `n x n` column-major nalgebra matrix to the caller's buffer of `len`
/// doubles, ROW-major (C's order: `out[i * n + j]` is row i, column j).
///
/// # Safety
/// `out` is NULL or points to `len` writable doubles.
unsafe fn write_matrix(
    c: &Controller,
    m: &nalgebra::DMatrix<f64>,
    out: *mut f64,
    len: usize,
) -> Outcome {
    let out = output(out, "out")?;
    let n = c.model.dof();
    if len != n * n {
        return Err(Failure::new(
            mp_status::MP_ERR_LENGTH,
            format!(
                "len is {len}, but the matrix is {n} x {n} = {} doubles",
                n * n
            ),
        ));
    }
    for i in 0..n {
        for j in 0..n {
            // SAFETY: `i * n + j < n * n = len`, and the caller promises `len` doubles of
            // room at the aligned, non-NULL `out`.
            unsafe { out.add(i * n + j).write(m[(i, j)]) };
        }
    }
    Ok(())
}

/// The joint stiffness `K_j` of the last `mp_step` (`n x n` [N m/rad, or N/m for a
/// prismatic joint]; zero before the first), written ROW-major to `out`
/// (`out[i * n + j]` = row i, column j), which holds `len = n * n` doubles.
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
        unsafe { write_matrix(c, c.data.command().joint_stiffness(), out, len) }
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
        unsafe { write_matrix(c, c.model.damping(), out, len) }
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}

/// What the last tick says of itself (`control::Command`'s flags; `mp_get_command_info`). The caller sets
/// `size = sizeof(mp_command_info)` and the library fills the fields that fit in it, so
/// fields added later (appended at the end) do not break older callers.
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct mp_command_info {
    /// `sizeof(mp_command_info)` as the caller compiled it (set by the caller, kept).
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
}

/// Copies the part of `value` that fits in the caller's `out->size` bytes, keeping
/// `out->size` (a versioned output struct whose first field is its size).
///
/// # Safety
/// `out` is NULL or points to `out->size` writable bytes starting with a `size_t`.
unsafe fn put_versioned<T: Copy>(out: *mut T, value: &T, what: &str) -> Outcome {
    if out.is_null() {
        return Err(Failure::null(what));
    }
    if !out.is_aligned() {
        return Err(Failure::new(
            mp_status::MP_ERR_INVALID,
            format!("{what} is misaligned"),
        ));
    }
    // SAFETY: non-NULL and aligned for T, whose first field is a usize (repr(C)).
    let size = unsafe { out.cast::<usize>().read() };
    let ours = std::mem::size_of::<T>();
    // This is the first version: nothing smaller was ever published.
    if size < ours {
        return Err(Failure::new(
            mp_status::MP_ERR_INVALID,
            format!("{what}->size is {size}; set it to sizeof (at least {ours} bytes here)"),
        ));
    }
    let skip = std::mem::size_of::<usize>();
    // SAFETY: the caller promises `size >= ours` writable bytes; we copy bytes
    // `skip .. ours` of our value over theirs (the size field stays), and the two cannot
    // overlap (ours is on our stack).
    unsafe {
        std::ptr::copy_nonoverlapping(
            std::ptr::from_ref(value).cast::<u8>().add(skip),
            out.cast::<u8>().add(skip),
            ours - skip,
        );
    }
    Ok(())
}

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
        };
        // SAFETY: forwarded from the caller.
        unsafe { put_versioned(out, &info, "out") }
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
    /// `sizeof(mp_chosen_point)` as the caller compiled it (set by the caller, kept).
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
        let r = p.rotation.matrix();
        let point = mp_chosen_point {
            size: std::mem::size_of::<mp_chosen_point>(),
            obstacle: p.obstacle,
            link: p.link.0,
            offset: [p.offset.x, p.offset.y, p.offset.z],
            distance: p.distance,
            normal: [p.normal.x, p.normal.y, p.normal.z],
            rotation: std::array::from_fn(|k| r[(k / 3, k % 3)]),
        };
        // SAFETY: forwarded from the caller.
        unsafe { put_versioned(out, &point, "out") }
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
            let out = output(position, "position")?;
            // SAFETY: non-NULL, aligned, and the caller promises 3 writable doubles.
            unsafe { write(pose.translation.vector.as_slice(), out) };
        }
        if !rotation.is_null() {
            let out = output(rotation, "rotation")?;
            let r = pose.rotation.to_rotation_matrix();
            let rows: [f64; 9] = std::array::from_fn(|k| r[(k / 3, k % 3)]);
            // SAFETY: non-NULL, aligned, and the caller promises 9 writable doubles.
            unsafe { write(&rows, out) };
        }
        Ok(())
    };
    // SAFETY: the caller promises a live handle used by this thread alone.
    unsafe { read_controller(ctl, body) }
}
