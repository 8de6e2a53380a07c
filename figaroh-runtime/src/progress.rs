//! Progress of long work, reported by the library and shown by whoever drives it (the
//! `figaroh` command draws a bar on standard error; a library user may log it or
//! ignore it with `&()`). The library itself draws nothing.

/// Receives progress reports: a step's name when it starts (with its amount of work
/// if known), then increments.
pub trait Progress: Sync {
    /// A new step starts; `total` units of work if known.
    fn step(&self, name: &str, total: Option<u64>);
    /// `n` more units of the current step are done.
    fn inc(&self, _n: u64) {}
}

/// No report.
impl Progress for () {
    fn step(&self, _: &str, _: Option<u64>) {}
}
