//! Writing results without losing anything a user already has.

use crate::Error;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The peak resident memory of this process so far, in MB (10^6 bytes): the kernel's
/// high-water mark `VmHWM` of `/proc/self/status`, what `/usr/bin/time -v` reports as
/// "Maximum resident set size". `None` where there is no such file (not Linux): the
/// summaries then write `null` (a count of our own allocations would miss the
/// libraries' and would need a global allocator).
pub fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))?
        .trim()
        .strip_suffix("kB")?
        .trim()
        .parse()
        .ok()?;
    Some(kb * 1024.0 / 1e6)
}

/// The staging folders of the runs in progress (`(staging, results folder, whether the
/// run created it)`), for an interrupt to remove ([`abandon_staged_results`]). A commit
/// holds the lock while it moves its files, so an interrupt sees a run either staged
/// (removed) or committed (kept), never half moved.
static ACTIVE: Mutex<Vec<(PathBuf, PathBuf, bool)>> = Mutex::new(Vec::new());

fn active() -> std::sync::MutexGuard<'static, Vec<(PathBuf, PathBuf, bool)>> {
    ACTIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes the staging folder of every run in progress (and its results folder when
/// the run created it and it is empty), as [`Staging`]'s drop would: for a Ctrl-C
/// handler, before the process exits. Returns how many were removed. The lock stays
/// held, so no run commits afterwards.
pub fn abandon_staged_results() -> usize {
    let mut a = active();
    let n = a.len();
    for (tmp, dir, created) in a.drain(..) {
        remove_while_written(&tmp);
        if created {
            let _ = std::fs::remove_dir(&dir);
        }
    }
    std::mem::forget(a);
    n
}

/// Removes the staging folder `tmp` while the run's own thread may still be writing
/// into it (an interrupt does not stop it): a file created between `remove_dir_all`'s
/// listing and its last `rmdir` made that fail, and the folder stayed (seen once in CI,
/// interrupted at 1.3 s). The folder is first renamed, so that no new file can be
/// created through its path, then removed, again if a write already under way landed
/// in it meanwhile (at most about half a second).
fn remove_while_written(tmp: &Path) {
    let mut gone = tmp.with_extension("removing");
    if std::fs::rename(tmp, &gone).is_err() {
        gone = tmp.to_path_buf();
    }
    for _ in 0..100 {
        if std::fs::remove_dir_all(&gone).is_ok() || !gone.exists() {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// Before a command runs: an error naming the first of the files `names` in `dir` that
/// already exists, unless `force` (so that a refused run writes nothing at all).
pub(crate) fn refuse_existing(dir: &Path, names: &[String], force: bool) -> Result<(), Error> {
    if force {
        return Ok(());
    }
    match names.iter().map(|n| dir.join(n)).find(|p| p.exists()) {
        Some(p) => Err(Error::exists(&p)),
        None => Ok(()),
    }
}

/// Writes `contents` to `path`, refusing to replace an existing file unless `force`.
pub fn write_new(path: &Path, contents: &[u8], force: bool) -> Result<(), Error> {
    if path.exists() && !force {
        return Err(Error::exists(path));
    }
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir)
                .map_err(|e| Error::io(dir, "cannot create the folder", &e))?;
        }
    }
    std::fs::write(path, contents).map_err(|e| Error::io(path, "cannot write", &e))
}

/// The outputs of one run, written into a hidden folder inside the results folder and
/// moved into place only when the run has written all of them ([`Staging::commit`]): a
/// run that fails while writing (a full disk, a plot that cannot be drawn) leaves
/// nothing new behind and changes nothing that was there. Dropped without a commit, the
/// staging folder is removed, and the results folder too when this run created it and
/// it is empty. (A process killed mid-run can leave the hidden `.figaroh-partial-*`
/// folder, never a half-written result.)
#[derive(Debug)]
pub(crate) struct Staging {
    dir: PathBuf,
    tmp: PathBuf,
    created_dir: bool,
    committed: bool,
}

impl Staging {
    /// Creates the results folder `dir` if needed and a staging folder in it.
    pub(crate) fn new(dir: &Path) -> Result<Self, Error> {
        let created_dir = !dir.exists();
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "cannot create the folder", &e))?;
        let tmp = dir.join(format!(".figaroh-partial-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&tmp);
        if let Err(e) = std::fs::create_dir(&tmp) {
            if created_dir {
                let _ = std::fs::remove_dir(dir);
            }
            return Err(Error::io(&tmp, "cannot create the folder", &e));
        }
        active().push((tmp.clone(), dir.to_path_buf(), created_dir));
        Ok(Staging {
            dir: dir.to_path_buf(),
            tmp,
            created_dir,
            committed: false,
        })
    }

    /// Where the run writes its files.
    pub(crate) fn path(&self) -> &Path {
        &self.tmp
    }

    /// Moves the staged `files` (paths inside [`Staging::path`]) into the results
    /// folder, refusing to replace a file unless `force`, and returns their final paths.
    /// Every target is checked before the first one is moved.
    pub(crate) fn commit(mut self, files: &[PathBuf], force: bool) -> Result<Vec<PathBuf>, Error> {
        let finals: Vec<PathBuf> = files
            .iter()
            .map(|f| {
                let rel = f.strip_prefix(&self.tmp).unwrap_or(f);
                self.dir.join(rel)
            })
            .collect();
        if !force {
            if let Some(p) = finals.iter().find(|p| p.exists()) {
                return Err(Error::exists(p));
            }
        }
        {
            let mut a = active();
            if !a.iter().any(|(t, _, _)| *t == self.tmp) {
                // Abandoned by an interrupt: the process is exiting.
                return Err(Error::msg("interrupted"));
            }
            for (from, to) in files.iter().zip(&finals) {
                std::fs::rename(from, to)
                    .map_err(|e| Error::io(to, "cannot move the result into place", &e))?;
            }
            self.committed = true;
            a.retain(|(t, _, _)| *t != self.tmp);
        }
        let _ = std::fs::remove_dir_all(&self.tmp);
        Ok(finals)
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            active().retain(|(t, _, _)| *t != self.tmp);
            let _ = std::fs::remove_dir_all(&self.tmp);
            if self.created_dir {
                // Only if empty: nothing of the user's is removed.
                let _ = std::fs::remove_dir(&self.dir);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fresh(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("figaroh-output-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn peak_memory_grows_with_what_was_touched() {
        let before = peak_memory_mb().expect("Linux has /proc/self/status");
        let v = vec![1u8; 64 << 20];
        let after = peak_memory_mb().expect("Linux has /proc/self/status");
        assert!(v.iter().all(|&b| b == 1));
        assert!(
            before > 0.0 && after >= before + 60.0,
            "{before} MB, then {after} MB"
        );
    }

    /// A run that stops after writing some of its files (an error, a panic unwinding)
    /// leaves nothing: not the files, not the folder it created.
    #[test]
    fn an_uncommitted_run_leaves_nothing() {
        let dir = fresh("drop");
        {
            let s = Staging::new(&dir).unwrap();
            std::fs::write(s.path().join("a.txt"), "half").unwrap();
        }
        assert!(!dir.exists());
        // In a folder that was there: the folder and the user's files stay.
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("mine.txt"), "keep").unwrap();
        {
            let s = Staging::new(&dir).unwrap();
            std::fs::write(s.path().join("a.txt"), "half").unwrap();
        }
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left, vec![std::ffi::OsString::from("mine.txt")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The commit checks every target before moving any: one existing file refuses the
    /// whole set (unless `force`), and nothing is moved.
    #[test]
    fn a_commit_moves_all_or_nothing() {
        let dir = fresh("commit");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("b.txt"), "old").unwrap();
        let s = Staging::new(&dir).unwrap();
        let files: Vec<PathBuf> = ["a.txt", "b.txt"]
            .iter()
            .map(|n| s.path().join(n))
            .collect();
        for f in &files {
            std::fs::write(f, "new").unwrap();
        }
        let e = s.commit(&files, false).unwrap_err();
        assert!(matches!(e.kind(), crate::ErrorKind::Exists), "{e}");
        assert!(!dir.join("a.txt").exists());
        assert_eq!(std::fs::read_to_string(dir.join("b.txt")).unwrap(), "old");
        let s = Staging::new(&dir).unwrap();
        let files: Vec<PathBuf> = ["a.txt", "b.txt"]
            .iter()
            .map(|n| s.path().join(n))
            .collect();
        for f in &files {
            std::fs::write(f, "new").unwrap();
        }
        let done = s.commit(&files, true).unwrap();
        assert_eq!(done, vec![dir.join("a.txt"), dir.join("b.txt")]);
        assert_eq!(std::fs::read_to_string(dir.join("b.txt")).unwrap(), "new");
        let left = std::fs::read_dir(&dir).unwrap().count();
        assert_eq!(left, 2, "the staging folder is gone");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
