//! The checks every C argument goes through, in one place: a pointer is not NULL and is
//! aligned, a string is UTF-8, a buffer has the model's length, a versioned struct has a
//! known size; and the copies out to the caller's buffers (row-major matrices, memmove
//! for buffers that may alias an input, versioned structs filled up to their size).

use std::ffi::{CStr, c_char};

use nalgebra::{DMatrix, Matrix3};

use crate::status::{Failure, Outcome, mp_status};

/// `p` checked: not NULL (`MP_ERR_NULL`), aligned for `T` (`MP_ERR_INVALID`). `what`
/// names the argument in the message.
pub(crate) fn checked<T>(p: *const T, what: &str) -> Outcome<*const T> {
    if p.is_null() {
        return Err(Failure::null(what));
    }
    if !p.is_aligned() {
        return Err(Failure::new(
            mp_status::MP_ERR_INVALID,
            format!("{what} is not aligned for {}", c_type::<T>()),
        ));
    }
    Ok(p)
}

/// [`checked`] for an output pointer.
pub(crate) fn checked_mut<T>(p: *mut T, what: &str) -> Outcome<*mut T> {
    checked(p.cast_const(), what).map(<*const T>::cast_mut)
}

/// The C name of `T` for messages.
fn c_type<T>() -> &'static str {
    match std::any::type_name::<T>() {
        "f64" => "double",
        "bool" => "bool",
        "usize" => "size_t",
        other => other.rsplit("::").next().unwrap_or(other),
    }
}

/// `n` doubles at `p` (checked as [`checked`]).
///
/// # Safety
/// `p` is NULL or points to `n` readable doubles that do not change during the call.
pub(crate) unsafe fn slice<'a>(p: *const f64, n: usize, what: &str) -> Outcome<&'a [f64]> {
    let p = checked(p, what)?;
    // SAFETY: non-NULL and aligned; the caller promises `n` readable doubles.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// `N` doubles at `p` (checked as [`checked`]), copied.
///
/// # Safety
/// `p` is NULL or points to `N` readable doubles.
pub(crate) unsafe fn array<const N: usize>(p: *const f64, what: &str) -> Outcome<[f64; N]> {
    let p = checked(p, what)?;
    // SAFETY: non-NULL and aligned; the caller promises `N` readable doubles.
    Ok(unsafe { p.cast::<[f64; N]>().read() })
}

/// A NUL-terminated UTF-8 string argument.
///
/// # Safety
/// `s` is NULL or points to a NUL-terminated string that outlives the call.
pub(crate) unsafe fn text<'a>(s: *const c_char, what: &str) -> Outcome<&'a str> {
    if s.is_null() {
        return Err(Failure::null(what));
    }
    // SAFETY: non-NULL, and the caller promises a NUL-terminated string that outlives the
    // call (what we keep, we copy).
    let c = unsafe { CStr::from_ptr(s) };
    c.to_str().map_err(|e| {
        Failure::new(
            mp_status::MP_ERR_INVALID,
            format!("{what} is not UTF-8: {e}"),
        )
    })
}

/// Copies `values` to the caller's `out` (memmove: `out` may be one of the inputs).
///
/// # Safety
/// `out` is non-NULL, aligned and has room for `values.len()` values.
pub(crate) unsafe fn write<T: Copy>(values: &[T], out: *mut T) {
    // SAFETY: the caller's promise; `copy` allows overlap.
    unsafe { std::ptr::copy(values.as_ptr(), out, values.len()) };
}

/// A 3 x 3 matrix ROW-major (`r[3 * i + j]` is row i, column j).
pub(crate) fn row_major3(m: &Matrix3<f64>) -> [f64; 9] {
    std::array::from_fn(|k| m[(k / 3, k % 3)])
}

/// An `n x n` (column-major) nalgebra matrix to the caller's buffer of `len` doubles,
/// ROW-major (`out[i * n + j]` is row i, column j).
///
/// # Safety
/// `out` is NULL or points to `len` writable doubles.
pub(crate) unsafe fn write_matrix(m: &DMatrix<f64>, out: *mut f64, len: usize) -> Outcome {
    let out = checked_mut(out, "out")?;
    let (rows, cols) = m.shape();
    // The message is built only on failure: the tick's accessors allocate nothing.
    if len != rows * cols {
        return Err(Failure::new(
            mp_status::MP_ERR_LENGTH,
            format!(
                "len is {len}, but the matrix is {rows} x {cols} = {} doubles",
                rows * cols
            ),
        ));
    }
    for i in 0..rows {
        for j in 0..cols {
            // SAFETY: `i * cols + j < rows * cols = len`, and the caller promises `len`
            // doubles of room at the aligned, non-NULL `out`.
            unsafe { out.add(i * cols + j).write(m[(i, j)]) };
        }
    }
    Ok(())
}

/// Writes `value` to the caller's `out`.
///
/// # Safety
/// `out` is NULL or writable.
pub(crate) unsafe fn put<T>(out: *mut T, value: T, what: &str) -> Outcome {
    let out = checked_mut(out, what)?;
    // SAFETY: non-NULL, aligned, and the caller promises it is writable.
    unsafe { out.write(value) };
    Ok(())
}

/// The size a caller compiled a versioned struct with (its first field, a `size_t`),
/// checked: at least `first`, the size of the struct's first published version
/// (`MP_ERR_INVALID` otherwise).
///
/// # Safety
/// `p` is NULL or points to a struct whose first field is a `size_t`.
unsafe fn declared_size<T>(p: *const T, first: usize, what: &str) -> Outcome<usize> {
    let p = checked(p, what)?;
    // SAFETY: non-NULL and aligned for T, whose first field is a usize (repr(C)).
    let size = unsafe { p.cast::<usize>().read() };
    if size < first {
        return Err(Failure::new(
            mp_status::MP_ERR_INVALID,
            format!(
                "{what}->size is {size}; set it to sizeof (at least {first} bytes, the first version)"
            ),
        ));
    }
    Ok(size)
}

/// Fills the caller's versioned output struct (first field `size`, set by the caller to
/// the `sizeof` it was compiled with) from `value`: the bytes of the fields both know
/// (`min(size, sizeof T)`), zero beyond (fields of a newer header this library does not
/// know), and `size` set to the bytes filled, so a newer caller sees which of its fields
/// this library filled. `first` is the size of the struct's first version; a smaller
/// `size` is refused.
///
/// # Safety
/// `out` is NULL or points to `out->size` writable bytes starting with a `size_t`.
pub(crate) unsafe fn put_versioned<T: Copy>(
    out: *mut T,
    value: &T,
    first: usize,
    what: &str,
) -> Outcome {
    // SAFETY: forwarded from the caller.
    let size = unsafe { declared_size(out.cast_const(), first, what) }?;
    let ours = std::mem::size_of::<T>();
    let filled = size.min(ours);
    let skip = std::mem::size_of::<usize>();
    let bytes = out.cast::<u8>();
    // SAFETY: the caller promises `size` writable bytes at `out` (checked non-NULL and
    // aligned); bytes `skip .. filled` come from our value (on our stack, no overlap),
    // bytes `filled .. size` are zeroed, and the size field gets `filled`.
    unsafe {
        std::ptr::copy_nonoverlapping(
            std::ptr::from_ref(value).cast::<u8>().add(skip),
            bytes.add(skip),
            filled - skip,
        );
        std::ptr::write_bytes(bytes.add(filled), 0, size - filled);
        out.cast::<usize>().write(filled);
    }
    Ok(())
}

/// Reads the caller's versioned input struct into `T`: a struct of the first version's
/// size `first` (an older header) keeps `T::default()`'s later fields; one of `T`'s size
/// is read whole; a larger one (a newer header) is accepted only if the bytes this
/// library does not know are zero (the rule of Linux's `clone3` and `openat2`). Other
/// sizes are refused. NULL gives `T::default()`.
///
/// # Safety
/// `p` is NULL or points to `p->size` readable bytes whose fields are valid for `T`'s
/// (C's `bool` is 0 or 1, pointers are NULL or point to what the field's doc says).
pub(crate) unsafe fn read_versioned<T: Copy + Default>(
    p: *const T,
    first: usize,
    what: &str,
) -> Outcome<T> {
    let mut out = T::default();
    if p.is_null() {
        return Ok(out);
    }
    // SAFETY: forwarded from the caller.
    let size = unsafe { declared_size(p, first, what) }?;
    let ours = std::mem::size_of::<T>();
    if size > ours {
        // SAFETY: the caller promises `size` readable bytes at `p`, and `size > ours`.
        let extra = unsafe { std::slice::from_raw_parts(p.cast::<u8>().add(ours), size - ours) };
        if extra.iter().any(|b| *b != 0) {
            return Err(Failure::new(
                mp_status::MP_ERR_INVALID,
                format!(
                    "{what}->size is {size}: it sets fields this library ({ours} bytes, version {}) does not know",
                    env!("CARGO_PKG_VERSION")
                ),
            ));
        }
    } else if size != ours && size != first {
        return Err(Failure::new(
            mp_status::MP_ERR_INVALID,
            format!(
                "{what}->size is {size}: neither a published version ({first} or {ours} bytes)"
            ),
        ));
    }
    let known = size.min(ours);
    let skip = std::mem::size_of::<usize>();
    // SAFETY: `known` readable bytes at `p` (the caller's promise), copied over the
    // default's first `known` bytes: whole fields of the version the caller has, after
    // the size field (the default keeps ours). `T` is `Copy` (plain fields).
    unsafe {
        std::ptr::copy_nonoverlapping(
            p.cast::<u8>().add(skip),
            std::ptr::from_mut(&mut out).cast::<u8>().add(skip),
            known - skip,
        );
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A versioned struct: version 1 ends after `a`, version 2 adds `b`.
    #[repr(C)]
    #[derive(Debug, Clone, Copy, PartialEq)]
    struct Two {
        size: usize,
        a: f64,
        b: f64,
    }

    impl Default for Two {
        fn default() -> Self {
            Two {
                size: std::mem::size_of::<Two>(),
                a: 1.0,
                b: 2.0,
            }
        }
    }

    const FIRST: usize = std::mem::offset_of!(Two, b);

    #[test]
    fn an_older_callers_output_struct_is_filled_up_to_its_size_and_no_further() {
        // A caller of version 1 with a guard word after its struct: the guard stays.
        let mut buf = [f64::from_bits(0x5555_5555_5555_5555); 3];
        buf[0] = f64::from_bits(FIRST as u64);
        let value = Two {
            size: 0,
            a: 7.0,
            b: 8.0,
        };
        // SAFETY: buf holds 24 writable bytes, aligned for Two; size says 16.
        unsafe { put_versioned(buf.as_mut_ptr().cast::<Two>(), &value, FIRST, "out") }.unwrap();
        assert_eq!(buf[0].to_bits(), FIRST as u64);
        assert_eq!(buf[1], 7.0);
        assert_eq!(buf[2].to_bits(), 0x5555_5555_5555_5555);
    }

    #[test]
    fn a_newer_callers_output_struct_gets_zeros_beyond_ours_and_our_size() {
        let mut buf = [f64::from_bits(0x5555_5555_5555_5555); 4];
        buf[0] = f64::from_bits(32);
        let value = Two {
            size: 0,
            a: 7.0,
            b: 8.0,
        };
        // SAFETY: buf holds 32 writable bytes, aligned for Two.
        unsafe { put_versioned(buf.as_mut_ptr().cast::<Two>(), &value, FIRST, "out") }.unwrap();
        assert_eq!(buf[0].to_bits(), 24, "size becomes the bytes filled");
        assert_eq!((buf[1], buf[2]), (7.0, 8.0));
        assert_eq!(buf[3].to_bits(), 0);
        // Smaller than the first version: refused, nothing written.
        buf[0] = f64::from_bits(8);
        // SAFETY: as above.
        let e = unsafe { put_versioned(buf.as_mut_ptr().cast::<Two>(), &value, FIRST, "out") };
        assert_eq!(e.unwrap_err().status, mp_status::MP_ERR_INVALID);
    }

    #[test]
    fn an_older_callers_input_struct_keeps_the_defaults_of_the_fields_it_lacks() {
        let old = [f64::from_bits(FIRST as u64), 7.0];
        // SAFETY: `old` holds 16 readable bytes, aligned for Two, size 16.
        let read = unsafe { read_versioned(old.as_ptr().cast::<Two>(), FIRST, "options") };
        let read = read.unwrap();
        assert_eq!((read.a, read.b), (7.0, 2.0));
        // A newer caller: accepted with zeros beyond ours, refused otherwise.
        let mut new = [f64::from_bits(40), 7.0, 8.0, 0.0, 0.0];
        // SAFETY: 40 readable bytes.
        let read = unsafe { read_versioned(new.as_ptr().cast::<Two>(), FIRST, "options") };
        assert_eq!(read.unwrap().b, 8.0);
        new[4] = 1.0;
        // SAFETY: as above.
        let e = unsafe { read_versioned(new.as_ptr().cast::<Two>(), FIRST, "options") };
        assert_eq!(e.unwrap_err().status, mp_status::MP_ERR_INVALID);
        // A size between the versions cuts a field: refused.
        new[0] = f64::from_bits(20);
        // SAFETY: 40 readable bytes, size says 20.
        let e = unsafe { read_versioned(new.as_ptr().cast::<Two>(), FIRST, "options") };
        assert_eq!(e.unwrap_err().status, mp_status::MP_ERR_INVALID);
    }
}
