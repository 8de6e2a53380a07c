//! Writing results without losing anything a user already has.

use crate::Error;
use std::path::Path;

/// Before a command runs: an error naming the first of the files `names` in `dir` that
/// already exists, unless `force` (so that a refused run writes nothing at all).
pub fn refuse_existing(dir: &Path, names: &[String], force: bool) -> Result<(), Error> {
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
