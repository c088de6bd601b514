//! A panic hook that records each panic's place and message instead of printing it, for
//! the tests that feed hostile input to a loader and must name the case that panicked.

use std::panic::PanicHookInfo;
use std::sync::{Arc, Mutex};

/// A panic hook, as `std::panic::take_hook` returns it.
type Hook = Box<dyn Fn(&PanicHookInfo<'_>) + Sync + Send + 'static>;

/// The hook installed by [`PanicLog::install`]: every panic on any thread is recorded as
/// `"at file:line: message"`. Dropping the log puts the previous hook back.
pub struct PanicLog {
    seen: Arc<Mutex<Vec<String>>>,
    previous: Option<Hook>,
}

impl std::fmt::Debug for PanicLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PanicLog")
            .field("seen", &self.seen)
            .finish_non_exhaustive()
    }
}

impl PanicLog {
    /// Replaces the panic hook with one that records (the previous hook is kept, and
    /// restored on drop).
    pub fn install() -> PanicLog {
        let seen: Arc<Mutex<Vec<String>>> = Arc::default();
        let sink = Arc::clone(&seen);
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let entry = describe(info);
            if let Ok(mut s) = sink.lock() {
                s.push(entry);
            }
        }));
        PanicLog {
            seen,
            previous: Some(previous),
        }
    }

    /// The last panic recorded (empty if none).
    pub fn last(&self) -> String {
        self.seen
            .lock()
            .map(|s| s.last().cloned().unwrap_or_default())
            .unwrap_or_default()
    }

    /// How many panics were recorded.
    pub fn count(&self) -> usize {
        self.seen.lock().map(|s| s.len()).unwrap_or_default()
    }
}

impl Drop for PanicLog {
    fn drop(&mut self) {
        if let Some(previous) = self.previous.take() {
            std::panic::set_hook(previous);
        }
    }
}

/// `"at file:line: message"` of a panic (the message when it is a string).
fn describe(info: &PanicHookInfo<'_>) -> String {
    let place = info
        .location()
        .map(|l| format!("at {}:{}", l.file(), l.line()))
        .unwrap_or_default();
    let message = info
        .payload()
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| {
            info.payload()
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
        })
        .unwrap_or_default();
    format!("{place}: {message}")
}
