//! Issue 18, faults while writing results: an output path that is a file, a read-only
//! output folder, a full filesystem. Each gives an error naming the path and leaves the
//! output location as it was (the results are staged and moved into place only when
//! all are written). The read-only and full cases mount a small tmpfs (root only); where
//! that cannot be done they are skipped with a message.
//!
//! The run is the force-plate identification (`models/human`, about a second), which
//! writes five files (summary, parameters, URDF, two plots).

use figaroh_runtime::identification::identify_wrench_command;
use figaroh_tests::models_dir;
use std::path::{Path, PathBuf};
use std::process::Command;

fn project() -> PathBuf {
    models_dir().join("human/identification.yaml")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("figaroh-faults-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The run into `out`, which must fail (`what`: why it should): its error.
fn refused(out: &Path, what: &str) -> String {
    match identify_wrench_command(&project(), Some(out), false, &()) {
        Ok(_) => panic!("written into {}: {what}", out.display()),
        Err(e) => e.to_string(),
    }
}

/// Every entry below `dir` (names), sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// A tmpfs mounted at `dir` with `opts`, unmounted on drop; `None` when mounting is
/// not possible here (not root, no `mount`).
struct Mount(PathBuf);

impl Mount {
    fn new(dir: &Path, opts: &str) -> Option<Mount> {
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", opts, "tmpfs"])
            .arg(dir)
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false);
        ok.then(|| Mount(dir.to_path_buf()))
    }
}

impl Drop for Mount {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn an_output_path_that_is_a_file() {
    let d = scratch("file");
    let out = d.join("results");
    std::fs::write(&out, "mine").unwrap();
    let e = refused(&out, "refused");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains(&out.display().to_string()), "{e}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "mine");
    assert_eq!(listing(&d), vec!["results".to_string()]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_read_only_output_folder() {
    let d = scratch("ro");
    let mnt = d.join("mnt");
    std::fs::create_dir_all(&mnt).unwrap();
    let Some(_m) = Mount::new(&mnt, "ro,size=1m") else {
        eprintln!("skipped: cannot mount a read-only tmpfs here (needs root)");
        return;
    };
    let out = mnt.join("results");
    let e = refused(&out, "refused");
    eprintln!("read-only: {e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains(&mnt.display().to_string()), "{e}");
    assert!(listing(&mnt).is_empty(), "{:?}", listing(&mnt));
    drop(_m);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_full_filesystem() {
    let d = scratch("full");
    let mnt = d.join("mnt");
    std::fs::create_dir_all(&mnt).unwrap();
    // 96 KB: room for the folder and a file or two, not for the five results.
    let Some(_m) = Mount::new(&mnt, "size=96k") else {
        eprintln!("skipped: cannot mount a small tmpfs here (needs root)");
        return;
    };
    // What was there before stays, byte for byte.
    std::fs::create_dir_all(mnt.join("results")).unwrap();
    std::fs::write(mnt.join("results/notes.txt"), "kept").unwrap();
    let out = mnt.join("results");
    let e = refused(&out, "the disk is full");
    eprintln!("full: {e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains(&out.display().to_string()), "{e}");
    assert_eq!(listing(&out), vec!["notes.txt".to_string()]);
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "kept"
    );
    drop(_m);
    std::fs::remove_dir_all(&d).ok();
}
