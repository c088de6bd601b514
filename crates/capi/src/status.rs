//! Status codes, the failure a call records, the last-error messages, and the panic
//! boundary every entry point runs inside.

use std::cell::RefCell;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// What a call did: `MP_OK`, or why it failed. Every fallible function returns one; the
/// message (which names the file, line, field or argument at fault) is fetched with
/// `mp_last_error`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(non_camel_case_types)]
pub enum mp_status {
    /// Success.
    MP_OK = 0,
    /// A pointer that must not be NULL is NULL.
    MP_ERR_NULL = 1,
    /// A buffer's length does not match the model (`n` is not the number of joints, a
    /// matrix buffer is not `n * n`).
    MP_ERR_LENGTH = 2,
    /// An input holds a NaN or an infinity.
    MP_ERR_NOT_FINITE = 3,
    /// An argument has a bad value: not UTF-8, an unknown method, a matrix that is not a
    /// rotation, a misaligned buffer, an options struct of an unknown size.
    MP_ERR_INVALID = 4,
    /// An index is out of range (a chosen point, an obstacle, a link).
    MP_ERR_RANGE = 5,
    /// No obstacle of the model has this name.
    MP_ERR_UNKNOWN_NAME = 6,
    /// The scenario could not be loaded: I/O, TOML syntax or schema, a bad field, the
    /// URDF (the message names the file, line and field).
    MP_ERR_SCENARIO = 7,
    /// The tick failed inside the controller (a decomposition that did not converge).
    MP_ERR_CONTROL = 8,
    /// The handle is not a live controller: freed already, or never made here.
    MP_ERR_HANDLE = 9,
    /// The message did not fit the buffer: it was cut (and NUL-terminated).
    MP_ERR_TRUNCATED = 10,
    /// A panic inside multipoint (a broken internal invariant: a bug). The controller it
    /// happened in refuses every further call with this code: free it and build another.
    MP_ERR_INTERNAL = 11,
}

/// A failed call: its status and its message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Failure {
    /// The code returned.
    pub(crate) status: mp_status,
    /// What `mp_last_error` gives.
    pub(crate) message: String,
}

impl Failure {
    /// A failure with `status` and `message`.
    pub(crate) fn new(status: mp_status, message: impl Into<String>) -> Self {
        Failure {
            status,
            message: message.into(),
        }
    }

    /// A NULL pointer passed as `what`.
    pub(crate) fn null(what: &str) -> Self {
        Failure::new(mp_status::MP_ERR_NULL, format!("{what} is NULL"))
    }

    /// A controller error, with the code its kind deserves.
    pub(crate) fn control(e: &multipoint::control::Error) -> Self {
        use multipoint::control::Error;
        use multipoint::numeric::InputError;
        let status = match e {
            Error::Input(InputError::Dimension { .. }) => mp_status::MP_ERR_LENGTH,
            Error::Input(InputError::NonFinite { .. }) => mp_status::MP_ERR_NOT_FINITE,
            Error::UnknownObstacle { .. } => mp_status::MP_ERR_UNKNOWN_NAME,
            _ => mp_status::MP_ERR_CONTROL,
        };
        Failure::new(status, multipoint::error::message(e))
    }
}

/// Shorthand for the calls' bodies.
pub(crate) type Outcome<T = ()> = Result<T, Failure>;

/// The text of a panic's payload.
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_owned());
    format!("internal error in multipoint (a bug, please report it): {what}")
}

thread_local! {
    /// The last failure of a call on this thread that had no controller to keep it (the
    /// constructors, a NULL or dead handle): `mp_last_error(NULL, ...)`.
    static THREAD_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
}

/// Keeps `f` as this thread's last error and returns its status.
pub(crate) fn record_on_thread(f: Failure) -> mp_status {
    THREAD_ERROR.with(|e| *e.borrow_mut() = f.message);
    f.status
}

/// Runs `f` with this thread's last error.
pub(crate) fn with_thread_error<T>(f: impl FnOnce(&str) -> T) -> T {
    THREAD_ERROR.with(|e| f(&e.borrow()))
}

/// Runs `body` so that no panic leaves it: a panic becomes [`mp_status::MP_ERR_INTERNAL`]
/// with the panic's message; a failure becomes its status. Failures are kept as this
/// thread's last error (calls without a controller).
pub(crate) fn guard(body: impl FnOnce() -> Outcome) -> mp_status {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => mp_status::MP_OK,
        Ok(Err(f)) => record_on_thread(f),
        Err(payload) => record_on_thread(Failure::new(
            mp_status::MP_ERR_INTERNAL,
            panic_message(payload.as_ref()),
        )),
    }
}

/// Copies `text` into the caller's `buf` of `len` bytes, NUL-terminated, cut to fit:
/// `MP_OK` if it fitted, `MP_ERR_TRUNCATED` if it was cut (a `len` of 0 writes nothing).
///
/// # Safety
/// `buf` points to `len` writable bytes (or `len` is 0).
pub(crate) unsafe fn write_text(text: &str, buf: *mut std::ffi::c_char, len: usize) -> mp_status {
    if len == 0 {
        // No room even for the NUL.
        return mp_status::MP_ERR_TRUNCATED;
    }
    // Cut at a character boundary so the C side never gets half a UTF-8 sequence.
    let mut n = text.len().min(len - 1);
    while !text.is_char_boundary(n) {
        n -= 1;
    }
    // SAFETY: the caller promises `len` writable bytes at `buf`; `n + 1 <= len`, and the
    // source is our own string, which cannot overlap the caller's buffer.
    unsafe {
        std::ptr::copy_nonoverlapping(text.as_ptr(), buf.cast::<u8>(), n);
        *buf.add(n) = 0;
    }
    if n == text.len() {
        mp_status::MP_OK
    } else {
        mp_status::MP_ERR_TRUNCATED
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_the_internal_error_code_with_its_message() {
        let status = guard(|| panic!("broken invariant on purpose"));
        assert_eq!(status, mp_status::MP_ERR_INTERNAL);
        with_thread_error(|m| {
            assert!(m.contains("broken invariant on purpose"), "{m}");
            assert!(m.starts_with("internal error"), "{m}");
        });
    }

    #[test]
    fn a_failure_is_kept_as_the_threads_last_error() {
        let status = guard(|| Err(Failure::null("q")));
        assert_eq!(status, mp_status::MP_ERR_NULL);
        with_thread_error(|m| assert_eq!(m, "q is NULL"));
    }

    #[test]
    fn text_is_cut_at_a_character_boundary_and_terminated() {
        // "é" is two bytes: a 3-byte buffer holds "a" and the NUL, not half of "é".
        let mut buf = [0x7f_u8; 3];
        // SAFETY: buf has 3 writable bytes.
        let status = unsafe { write_text("aé", buf.as_mut_ptr().cast(), buf.len()) };
        assert_eq!(status, mp_status::MP_ERR_TRUNCATED);
        assert_eq!(&buf[..2], b"a\0");
        let mut buf = [0x7f_u8; 4];
        // SAFETY: buf has 4 writable bytes.
        let status = unsafe { write_text("aé", buf.as_mut_ptr().cast(), buf.len()) };
        assert_eq!(status, mp_status::MP_OK);
        assert_eq!(&buf, "aé\0".as_bytes());
    }
}
