//! The opaque controller handle: what it holds, how it is made from a scenario, how it is
//! freed, and how every other call reaches it.

use std::collections::BTreeSet;
use std::ffi::c_char;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::Mutex;

use multipoint::Scenario;
use multipoint::control::{ControlData, ControlModel};
use multipoint::solver::Method;

use multipoint::error::message;

use crate::ffi::{read_versioned, text};
use crate::status::{Failure, Outcome, guard, mp_status, panic_message, record_on_thread};

/// A controller: the model built from a scenario and validated once, its data (every
/// buffer sized once: `mp_step` allocates nothing), and the scenario's configuration.
/// Opaque: C sees only `mp_controller *`.
///
/// One controller serves one loop. It may be moved to another thread between calls (it
/// is `Send`), but two threads must never call into the same controller at once (it is
/// not `Sync`: a tick mutates its data). Different controllers are independent.
#[allow(non_camel_case_types)]
#[derive(Debug)]
pub struct mp_controller {
    _private: [u8; 0],
}

/// Marks a live [`Controller`] ("mpctl ok"): a call on memory without it is refused.
const LIVE: u64 = 0x6d70_6374_6c20_6f6b;

/// What an `mp_controller *` points to.
#[derive(Debug)]
pub(crate) struct Controller {
    /// [`LIVE`] while the controller lives; overwritten when it is freed.
    magic: u64,
    /// The controller's model.
    pub(crate) model: ControlModel,
    /// Its data.
    pub(crate) data: ControlData,
    /// The scenario's configuration `[state] q` [rad or m].
    pub(crate) q: Vec<f64>,
    /// Each obstacle's name, by index.
    pub(crate) obstacles: Vec<String>,
    /// Each link's name of the robot, by `LinkId`.
    pub(crate) links: Vec<String>,
    /// The message of this controller's last failed call.
    last_error: String,
    /// A call panicked: the data may be half updated, so every further call is refused.
    broken: bool,
}

// The C ABI promises that a controller may move between threads.
const _: fn() = || {
    fn send<T: Send>() {}
    send::<Controller>();
};

/// The addresses of the live controllers: `mp_controller_free` looks a handle up here
/// before it touches it, so a second free of the same handle is refused, not undefined.
static HANDLES: Mutex<BTreeSet<usize>> = Mutex::new(BTreeSet::new());

/// The live-handle set (a panic while it was held cannot leave it inconsistent: inserts
/// and removes are single operations).
fn handles() -> std::sync::MutexGuard<'static, BTreeSet<usize>> {
    HANDLES
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Options of a new controller. Make one with `mp_options_default()` and change the
/// fields you need; `size` tells the library which version of this struct the caller was
/// compiled with, so fields added later (appended at the end) do not break older callers:
/// a caller compiled with the first version (without `command`) keeps working.
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Debug, Clone, Copy)]
pub struct mp_options {
    /// `sizeof(mp_options)` as the caller compiled it (set by `mp_options_default`).
    pub size: usize,
    /// The method, NUL-terminated: `"paper"`, `"active-stiffness"`, `"free-end"` or
    /// `"exact"`; NULL for the scenario's `[solver] method`. Copied: it need not outlive
    /// the call.
    pub method: *const c_char,
    /// Whether every tick also evaluates the closed chain (`C_true`, stability: costs
    /// about as much as the tick again; `mp_get_command_info` reports it). Default false.
    pub evaluate: bool,
    /// What a real robot needs of the command: the keys of a scenario's `[command]`
    /// section as TOML text, without the header (README "On a real robot"), e.g.
    /// `"preset = \"robot\"\ntorque_limit = [320, 320, 176, 176, 110, 40, 40]\n"`. They
    /// set the stiffness transition and start ramp, the energy tank, the torque limits
    /// [N m] and the torque-rate limit [N m/s], the position-limit margin and repulsion,
    /// how contact is detected (`contact_detection = "wrench"` with `contact_make` and
    /// `contact_lose` [N]), the free-arm floor and the self-motion stiffness. The text
    /// replaces the scenario's `[command]` section as a whole; NULL keeps the scenario's.
    /// A bad key or value is `MP_ERR_SCENARIO`, and the message names `[command] <key>`.
    /// Copied. (Added in the second version of this struct.)
    pub command: *const c_char,
}

/// The size of the first published `mp_options` (without `command`).
const OPTIONS_V1: usize = std::mem::offset_of!(mp_options, command);

impl Default for mp_options {
    fn default() -> Self {
        mp_options {
            size: std::mem::size_of::<mp_options>(),
            method: std::ptr::null(),
            evaluate: false,
            command: std::ptr::null(),
        }
    }
}

/// The options with every field at its default and `size` set.
#[unsafe(no_mangle)]
pub extern "C" fn mp_options_default() -> mp_options {
    mp_options::default()
}

impl Controller {
    /// A controller of `scenario` with `options`.
    ///
    /// # Safety
    /// `options.method` and `options.command` are NULL or NUL-terminated strings.
    unsafe fn new(scenario: Scenario, options: &mp_options) -> Outcome<Controller> {
        let method = if options.method.is_null() {
            None
        } else {
            // SAFETY: the caller promises a NUL-terminated string.
            let name = unsafe { text(options.method, "options->method") }?;
            Some(name.parse::<Method>().map_err(|e| {
                Failure::new(mp_status::MP_ERR_INVALID, format!("options->method: {e}"))
            })?)
        };
        let mut model = scenario.model_for(method);
        if !options.command.is_null() {
            // SAFETY: the caller promises a NUL-terminated string.
            let command = unsafe { text(options.command, "options->command") }?;
            let origin = format!("{} options->command", scenario.name());
            let robot = multipoint::command::robot_options_from_toml(command, &origin)
                .map_err(|e| scenario_failure(&e))?;
            model = model.with_robot(robot).map_err(|e| {
                Failure::new(
                    mp_status::MP_ERR_SCENARIO,
                    format!("{origin}: [command]: {}", message(&e)),
                )
            })?;
        }
        let mut data = ControlData::new(&model);
        data.set_evaluation(options.evaluate);
        let obstacles = model.obstacles().map_or_else(Vec::new, |o| {
            (0..o.scene.obstacle_count())
                .map(|i| o.scene.obstacle_name(i).to_owned())
                .collect()
        });
        Ok(Controller {
            magic: LIVE,
            model,
            data,
            links: scenario
                .robot
                .links
                .iter()
                .map(|l| l.name.clone())
                .collect(),
            q: scenario.q,
            obstacles,
            last_error: String::new(),
            broken: false,
        })
    }

    /// Hands the controller to C: boxed, registered as live, written to `out`.
    fn publish(self, out: *mut *mut mp_controller) {
        let ptr = Box::into_raw(Box::new(self));
        handles().insert(ptr as usize);
        // SAFETY: `out` was checked non-NULL and aligned by the constructor, and the caller
        // promises it is writable.
        unsafe { *out = ptr.cast::<mp_controller>() };
    }

    /// Checks that a joint vector's length `n` is the model's number of joints.
    pub(crate) fn check_joints(&self, n: usize) -> Outcome {
        let m = self.model.dof();
        if n != m {
            return Err(Failure::new(
                mp_status::MP_ERR_LENGTH,
                format!("n is {n}, but the controller's chain has {m} joints"),
            ));
        }
        Ok(())
    }

    /// The controller's last error.
    pub(crate) fn last_error(&self) -> &str {
        &self.last_error
    }
}

/// Checks the constructors' `out` and clears it (so a failed call leaves NULL there).
///
/// # Safety
/// `out` is NULL or writable.
unsafe fn clear_out(out: *mut *mut mp_controller) -> Outcome {
    if out.is_null() {
        return Err(Failure::null("out"));
    }
    if !out.is_aligned() {
        return Err(Failure::new(
            mp_status::MP_ERR_INVALID,
            "out is not aligned for a pointer",
        ));
    }
    // SAFETY: non-NULL, aligned, and the caller promises it is writable.
    unsafe { *out = std::ptr::null_mut() };
    Ok(())
}

/// A scenario failure: the facade's message names the file, line and field.
fn scenario_failure(e: &multipoint::Error) -> Failure {
    Failure::new(mp_status::MP_ERR_SCENARIO, message(e))
}

/// Builds a controller from the scenario file at `path` (TOML, the schema of DESIGN.md;
/// relative paths in it resolve against its directory), with `options` (NULL: the
/// defaults), and writes it to `*out`. On failure `*out` is NULL and
/// `mp_last_error(NULL, ...)` says why (file, line, field).
///
/// Loading reads the URDF and meshes and allocates: do it before the loop starts.
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `options` is NULL or points to a valid
/// `mp_options` of `options->size` bytes; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_controller_from_file(
    path: *const c_char,
    options: *const mp_options,
    out: *mut *mut mp_controller,
) -> mp_status {
    guard(|| {
        // SAFETY: the caller's promises on `out`, `path` and `options`, forwarded.
        unsafe { clear_out(out) }?;
        // SAFETY: as above.
        let path = unsafe { text(path, "path") }?;
        // SAFETY: as above.
        let options = unsafe { read_versioned(options, OPTIONS_V1, "options") }?;
        let scenario = Scenario::load(path).map_err(|e| scenario_failure(&e))?;
        // SAFETY: `read_versioned` kept the caller's `method` and `command`, strings or NULL.
        unsafe { Controller::new(scenario, &options) }?.publish(out);
        Ok(())
    })
}

/// Builds a controller from scenario TOML text, read as if it were the file at `path`
/// (relative paths in it resolve against `path`'s directory; NULL: the working
/// directory, and messages name the text `<toml>`), with `options` (NULL: the defaults),
/// and writes it to `*out`. On failure `*out` is NULL and `mp_last_error(NULL, ...)`
/// says why.
///
/// # Safety
/// `toml` is NULL or a NUL-terminated string, and so is `path`; `options` is NULL or
/// points to a valid `mp_options` of `options->size` bytes; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_controller_from_toml(
    toml: *const c_char,
    path: *const c_char,
    options: *const mp_options,
    out: *mut *mut mp_controller,
) -> mp_status {
    guard(|| {
        // SAFETY: the caller's promises on `out`, `toml`, `path` and `options`, forwarded.
        unsafe { clear_out(out) }?;
        // SAFETY: as above.
        let toml = unsafe { text(toml, "toml") }?;
        let path = if path.is_null() {
            "<toml>"
        } else {
            // SAFETY: as above.
            unsafe { text(path, "path") }?
        };
        // SAFETY: as above.
        let options = unsafe { read_versioned(options, OPTIONS_V1, "options") }?;
        let scenario =
            Scenario::from_toml(toml, Path::new(path)).map_err(|e| scenario_failure(&e))?;
        // SAFETY: `read_versioned` kept the caller's `method` and `command`, strings or NULL.
        unsafe { Controller::new(scenario, &options) }?.publish(out);
        Ok(())
    })
}

/// Frees a controller. NULL is a no-op (`MP_OK`), as for `free`. A handle that is not
/// live (freed already) is refused with `MP_ERR_HANDLE` and nothing is touched, unless a
/// controller made since has been given the same address by the allocator (then that one
/// is freed): set your pointer to NULL after freeing it. Not allowed while another thread
/// is inside a call on the same controller.
///
/// # Safety
/// `ctl` is NULL or was returned by a constructor of this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_controller_free(ctl: *mut mp_controller) -> mp_status {
    guard(|| {
        if ctl.is_null() {
            return Ok(());
        }
        if !handles().remove(&(ctl as usize)) {
            return Err(Failure::new(
                mp_status::MP_ERR_HANDLE,
                format!("{ctl:p} is not a live controller (freed twice?)"),
            ));
        }
        let ptr = ctl.cast::<Controller>();
        // SAFETY: the address was in the live set, so it came from `Box::into_raw` in
        // `publish` and has not been freed; removing it from the set first means no other
        // free can reach it.
        let mut boxed = unsafe { Box::from_raw(ptr) };
        // Calls on the freed memory are undefined behaviour, but one that reads a
        // recycled block without the marker is at least refused.
        boxed.magic = 0;
        drop(boxed);
        Ok(())
    })
}

/// The controller behind `ctl`, checked: not NULL, aligned, marked live (a controller
/// broken by a panic included: its message can still be read).
///
/// # Safety
/// `ctl` is NULL or a live handle (calls on a freed handle are undefined behaviour; the
/// marker catches some) that no other thread is using.
unsafe fn live<'a>(ctl: *const mp_controller) -> Outcome<&'a mut Controller> {
    if ctl.is_null() {
        return Err(Failure::null("ctl"));
    }
    let ptr = ctl.cast::<Controller>().cast_mut();
    if !ptr.is_aligned() {
        return Err(Failure::new(
            mp_status::MP_ERR_HANDLE,
            format!("{ctl:p} is not a controller (misaligned)"),
        ));
    }
    // SAFETY: non-NULL and aligned; the caller promises a live handle, made by `publish`
    // from a `Box<Controller>`, and that no other thread is inside a call on it, so this
    // is the only reference for the duration of the call.
    let c = unsafe { &mut *ptr };
    if c.magic != LIVE {
        return Err(Failure::new(
            mp_status::MP_ERR_HANDLE,
            format!("{ctl:p} is not a live controller"),
        ));
    }
    Ok(c)
}

/// [`live`], and not broken by a panic.
///
/// # Safety
/// As [`live`].
unsafe fn resolve<'a>(ctl: *const mp_controller) -> Outcome<&'a mut Controller> {
    // SAFETY: forwarded from the caller.
    let c = unsafe { live(ctl) }?;
    if c.broken {
        return Err(Failure::new(
            mp_status::MP_ERR_INTERNAL,
            "an earlier call on this controller panicked (a bug): free it and build another",
        ));
    }
    Ok(c)
}

/// Runs `body` on the controller behind `ctl`, inside the panic boundary: a failure is
/// kept as the controller's last error (or the thread's, when there is no controller)
/// and its status returned; a panic marks the controller broken.
///
/// # Safety
/// As [`resolve`].
pub(crate) unsafe fn with_controller(
    ctl: *const mp_controller,
    body: impl FnOnce(&mut Controller) -> Outcome,
) -> mp_status {
    // SAFETY: forwarded from the caller.
    let c = match unsafe { resolve(ctl) } {
        Ok(c) => c,
        Err(f) => return record_on_thread(f),
    };
    match catch_unwind(AssertUnwindSafe(|| body(&mut *c))) {
        Ok(Ok(())) => mp_status::MP_OK,
        Ok(Err(f)) => {
            c.last_error = f.message;
            f.status
        }
        Err(payload) => {
            c.broken = true;
            c.last_error = panic_message(payload.as_ref());
            mp_status::MP_ERR_INTERNAL
        }
    }
}

/// Reads the controller behind `ctl` for an accessor (which changes nothing but the last
/// error).
///
/// # Safety
/// As [`resolve`].
pub(crate) unsafe fn read_controller(
    ctl: *const mp_controller,
    body: impl FnOnce(&Controller) -> Outcome,
) -> mp_status {
    // SAFETY: forwarded from the caller.
    unsafe { with_controller(ctl, |c| body(c)) }
}

/// The message of the last failed call on `ctl`, or, with `ctl` NULL, of the last failed
/// call on this thread that had no controller to keep it (the constructors, a call with a
/// NULL or dead handle). Written to `buf` (`len` bytes), NUL-terminated; an empty string
/// if nothing failed. Returns `MP_ERR_TRUNCATED` if the message was cut to fit
/// (`mp_last_error_length` gives the room it needs).
///
/// # Safety
/// `ctl` is NULL or a live handle; `buf` points to `len` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_last_error(
    ctl: *const mp_controller,
    buf: *mut c_char,
    len: usize,
) -> mp_status {
    let write = |text: &str| {
        if buf.is_null() {
            return mp_status::MP_ERR_NULL;
        }
        // SAFETY: the caller promises `len` writable bytes at `buf`.
        unsafe { crate::status::write_text(text, buf, len) }
    };
    if ctl.is_null() {
        return crate::status::with_thread_error(write);
    }
    // SAFETY: the caller promises a live handle (a broken one still has its message).
    match unsafe { live(ctl) } {
        Ok(c) => write(c.last_error()),
        Err(f) => record_on_thread(f),
    }
}

/// The length in bytes (without the NUL) of the message `mp_last_error` would write.
///
/// # Safety
/// `ctl` is NULL or a live handle; `len` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mp_last_error_length(
    ctl: *const mp_controller,
    len: *mut usize,
) -> mp_status {
    if len.is_null() || !len.is_aligned() {
        return record_on_thread(Failure::null("len"));
    }
    let n = if ctl.is_null() {
        crate::status::with_thread_error(str::len)
    } else {
        // SAFETY: the caller promises a live handle.
        match unsafe { live(ctl) } {
            Ok(c) => c.last_error().len(),
            Err(f) => return record_on_thread(f),
        }
    };
    // SAFETY: non-NULL, aligned, and the caller promises it is writable.
    unsafe { *len = n };
    mp_status::MP_OK
}
