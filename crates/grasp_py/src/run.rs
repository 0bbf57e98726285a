//! The one way into the core: detach from the interpreter, run, catch panics, map errors.

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use pyo3::prelude::*;

use crate::errors::{InternalError, PyGraspError};

/// How often [`run_polled`] looks in on the interpreter while the core works:
/// the longest a Ctrl-C waits before problems stop being started, and the
/// period of progress reports.
const POLL: Duration = Duration::from_millis(100);

/// Runs `f` with the GIL released (other Python threads run meanwhile).
///
/// A panic inside `f` becomes [`InternalError`] instead of a `PanicException`;
/// a [`grasp_core::Error`] becomes its `PinchGraspError` subclass.
///
/// # Errors
/// As described above.
pub(crate) fn run<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> grasp_core::Result<T> + Send,
{
    outcome(py.detach(|| catch_unwind(AssertUnwindSafe(f))))
}

/// Runs `f` as a job of `pool` (`None`: rayon's global pool), as [`run`]
/// does, while the calling thread waits with the GIL released; every [`POLL`]
/// it takes the GIL back to check for pending signals (Ctrl-C) and to call
/// `tick` (progress reports).
///
/// A signal, or an error raised by `tick`, sets `cancel` (which `f` is to
/// watch: problems not yet started are then skipped), waits for `f` to return
/// and raises that error. Unlike work cut into chunks with a signal check
/// between them, `f` runs as one piece: how soon a Ctrl-C takes effect does
/// not depend on how long a chunk of problems takes (512 avoiding solves on
/// the YCB mug, about 10 ms each, took seconds).
///
/// # Errors
/// As for [`run`], or the signal's or `tick`'s exception.
pub(crate) fn run_polled<T, F>(
    py: Python<'_>,
    pool: Option<&rayon::ThreadPool>,
    cancel: &AtomicBool,
    f: F,
    tick: impl FnMut() -> PyResult<()>,
) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> grasp_core::Result<T> + Send,
{
    // The calling thread is no worker of the pool: it waits in place, and the
    // scope's end (after the job's message) waits for nothing more.
    match pool {
        Some(p) => p.in_place_scope(|scope| spawn_and_wait(scope, py, cancel, f, tick)),
        None => rayon::in_place_scope(|scope| spawn_and_wait(scope, py, cancel, f, tick)),
    }
}

/// [`run_polled`] within `scope`: `f` spawned into it, the polling here.
fn spawn_and_wait<'scope, T, F>(
    scope: &rayon::Scope<'scope>,
    py: Python<'_>,
    cancel: &AtomicBool,
    f: F,
    mut tick: impl FnMut() -> PyResult<()>,
) -> PyResult<T>
where
    T: Send + 'scope,
    F: FnOnce() -> grasp_core::Result<T> + Send + 'scope,
{
    let (sender, mut receiver) = mpsc::channel();
    scope.spawn(move |_| {
        // The receiver outlives this job (the loop below ends only on a
        // message), so the send cannot fail.
        let _ = sender.send(catch_unwind(AssertUnwindSafe(f)));
    });
    let mut interrupted: Option<PyErr> = None;
    loop {
        // The receiver goes into the detached closure and back: it is `Send`
        // but not `Sync`, so it cannot be borrowed there.
        let (message, back) = py.detach(move || (receiver.recv_timeout(POLL), receiver));
        receiver = back;
        match message {
            Ok(done) => {
                let result = outcome(done);
                return match interrupted {
                    Some(e) => Err(e),
                    None => result,
                };
            }
            Err(RecvTimeoutError::Timeout) => {
                if interrupted.is_none() {
                    if let Err(e) = py.check_signals().and_then(|()| tick()) {
                        cancel.store(true, Ordering::Relaxed);
                        interrupted = Some(e);
                    }
                }
            }
            Err(RecvTimeoutError::Disconnected) => {
                return Err(internal_error("the batch job ended without an answer"))
            }
        }
    }
}

/// A caught panic as [`InternalError`], a core error as its Python exception.
fn outcome<T>(caught: std::thread::Result<grasp_core::Result<T>>) -> PyResult<T> {
    match caught {
        Ok(result) => result.map_err(|e| PyGraspError(e).into()),
        Err(payload) => Err(internal_error(&panic_detail(payload.as_ref()))),
    }
}

/// [`InternalError`] with `detail` after the one prefix all such errors share.
fn internal_error(detail: &str) -> PyErr {
    InternalError::new_err(format!(
        "internal error in pinchgrasp (please report): {detail}"
    ))
}

/// The message of a panic payload.
fn panic_detail(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic payload".to_owned())
}
