//! The one headless GPU context of an image-test process (`render`, `frames`): created on first
//! use on the software adapter, shared by every test, and held by one test at a time so that
//! timings and readbacks do not interleave.

use safe_lirl::render::GpuContext;
use std::sync::{LazyLock, Mutex, MutexGuard};

static GPU: LazyLock<Result<GpuContext, String>> =
    LazyLock::new(|| GpuContext::new_headless().map_err(|e| e.to_string()));
static LOCK: Mutex<()> = Mutex::new(());

/// The shared context and the guard that makes it this test's until dropped.
pub fn gpu() -> (MutexGuard<'static, ()>, &'static GpuContext) {
    let guard = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    match &*GPU {
        Ok(g) => (guard, g),
        Err(e) => panic!("{e}"),
    }
}
