//! The `figaroh` binary: exit codes, one-line errors, nothing overwritten.

use std::path::PathBuf;
use std::process::Command;

fn figaroh() -> Command {
    Command::new(env!("CARGO_BIN_EXE_figaroh"))
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn inspect_lists_joints_and_base_parameters() {
    let out = figaroh()
        .args(["inspect"])
        .arg(repo().join("models/ur10/ur10_robot.urdf"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).unwrap();
    assert!(s.contains("shoulder_pan_joint"), "{s}");
    assert!(s.contains("base parameters, dynamic model: 36"), "{s}");
    assert!(
        s.contains("base parameters, static (gravity only) model: 10"),
        "{s}"
    );
}

#[test]
fn a_bad_urdf_is_one_line_on_stderr() {
    let dir = std::env::temp_dir().join(format!("figaroh-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.urdf");
    std::fs::write(&bad, "<robot name=\"x\"><link name=\"a\">").unwrap();
    let out = figaroh().arg("inspect").arg(&bad).output().unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8(out.stderr).unwrap();
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.starts_with("error: ") && e.contains("bad.urdf:1:"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn regressor_output_is_not_overwritten_without_force() {
    let dir = std::env::temp_dir().join(format!("figaroh-cli-o-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out_file = dir.join("out.json");
    std::fs::write(&out_file, "precious").unwrap();
    let run = |force: bool| {
        let mut c = figaroh();
        c.arg("regressor")
            .arg(repo().join("tests/fixtures/urdf/double_pendulum.urdf"))
            .arg("--states")
            .arg(repo().join("tests/fixtures/double_pendulum.json"))
            .arg("-o")
            .arg(&out_file);
        if force {
            c.arg("--force");
        }
        c.output().unwrap()
    };
    let o = run(false);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    assert_eq!(std::fs::read_to_string(&out_file).unwrap(), "precious");
    let o = run(true);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out_file).unwrap()).unwrap();
    assert_eq!(doc["base_parameters"]["rank"], 6);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_states_file_for_another_robot_is_named() {
    let out = figaroh()
        .arg("regressor")
        .arg(repo().join("tests/fixtures/urdf/ur10_robot.urdf"))
        .arg("--states")
        .arg(repo().join("tests/fixtures/double_pendulum.json"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8(out.stderr).unwrap();
    assert!(
        e.contains("joints[0].name 'joint1' is not a moving joint of robot 'ur10'"),
        "{e}"
    );
}

/// A reader that closes the pipe early (`| head -c 100`): the command ends quietly, with
/// no panic message (issue 18: "failed printing to stdout: Broken pipe").
#[test]
fn a_closed_pipe_ends_the_command_quietly() {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = figaroh()
        .arg("regressor")
        .arg(repo().join("tests/fixtures/urdf/ur10_robot.urdf"))
        .arg("--states")
        .arg(repo().join("tests/fixtures/ur10.json"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 100];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The read end is dropped here: the rest of the output meets a closed pipe.
    let out = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "status {:?}: {e}", out.status);
    assert!(!e.contains("panicked"), "{e}");
}

/// Issue 18: Ctrl-C (SIGINT) at several moments of a TX40 identification (before,
/// during and after the results are written): the run either finished (exit 0, all its
/// files) or was interrupted (exit 130, a one-line message, the results folder as it was:
/// here holding only the user's own file). Never a part of the results, never the
/// hidden staging folder.
#[test]
fn an_interrupted_run_leaves_the_folder_as_it_was() {
    let base = std::env::temp_dir().join(format!("figaroh-sigint-{}", std::process::id()));
    let mut outcomes = Vec::new();
    for (k, delay_ms) in [150u64, 400, 700, 1000, 1300, 1600].into_iter().enumerate() {
        let out = base.join(format!("run{k}"));
        let _ = std::fs::remove_dir_all(&out);
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("mine.txt"), "keep").unwrap();
        let mut child = figaroh()
            .args(["identify"])
            .arg(repo().join("models/staubli_tx40/identification.yaml"))
            .arg("-o")
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status();
        let status = child.wait().unwrap();
        let mut err = String::new();
        use std::io::Read;
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        let mut names: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        match status.code() {
            Some(0) => assert_eq!(names.len(), 10, "{delay_ms} ms: {names:?}"),
            Some(130) => {
                assert_eq!(names, vec!["mine.txt".to_string()], "{delay_ms} ms");
                assert!(
                    err.trim_end().ends_with("nothing was written") || err.contains("were removed"),
                    "{err}"
                );
            }
            other => panic!("{delay_ms} ms: exit {other:?}: {err}"),
        }
        assert_eq!(
            std::fs::read_to_string(out.join("mine.txt")).unwrap(),
            "keep"
        );
        outcomes.push((delay_ms, status.code()));
    }
    eprintln!("interrupts (delay ms, exit): {outcomes:?}");
    std::fs::remove_dir_all(&base).ok();
}

/// Issue 18, item 7: every command line the README shows in its `sh` blocks runs as
/// written (from a scratch folder holding a link to `models/`, so that the README's
/// relative paths resolve and its outputs land there) and exits 0. Lines with
/// placeholders (`ROBOT.urdf`) or needing Python are listed below and checked to be
/// exactly those, so that a new concrete command in the README is run here too.
/// `figaroh-codegen` is the one `cargo test --workspace` builds beside `figaroh`
/// (skipped with a message when it is absent, as in `cargo test -p figaroh-runtime`).
#[test]
fn every_readme_command_line_runs() {
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let mut lines = Vec::new();
    let mut in_sh = false;
    for l in readme.lines() {
        if l.trim_start().starts_with("```") {
            in_sh = !in_sh && l.trim() == "```sh";
            continue;
        }
        let l = l.trim();
        if in_sh && !l.is_empty() && !l.starts_with('#') {
            lines.push(l.to_string());
        }
    }
    let not_run = [
        "cargo test --workspace",
        "pip install pin",
        "python3 tools/pinocchio_states.py ROBOT.urdf -o ref.json",
        "figaroh regressor ROBOT.urdf --states ref.json -o ours.json",
        "python3 tools/compare_states.py ref.json ours.json",
    ];
    let scratch = std::env::temp_dir().join(format!("figaroh-readme-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scratch);
    std::fs::create_dir_all(&scratch).unwrap();
    std::os::unix::fs::symlink(repo().join("models"), scratch.join("models")).unwrap();
    let bin_dir = PathBuf::from(env!("CARGO_BIN_EXE_figaroh"))
        .parent()
        .unwrap()
        .to_path_buf();
    // "# also tiago, talos": the same line for those robots.
    let mut expanded = Vec::new();
    for l in &lines {
        expanded.push(l.clone());
        if let Some((cmd, also)) = l.split_once("# also ") {
            let robot = cmd
                .split("models/")
                .nth(1)
                .and_then(|r| r.split('/').next());
            for other in also.split(',').map(str::trim) {
                if let Some(r) = robot {
                    expanded.push(cmd.replace(r, other).trim().to_string());
                }
            }
        }
    }
    let (mut ran, mut skipped) = (Vec::new(), 0);
    for line in &expanded {
        if not_run.contains(&line.as_str()) {
            continue;
        }
        // The command and its words, a trailing comment dropped.
        let words: Vec<&str> = line.split('#').next().unwrap().split_whitespace().collect();
        let (program, args): (PathBuf, Vec<&str>) = match words.as_slice() {
            ["cargo", "run", "--release", "-p", "figaroh-runtime", "--bin", "figaroh", "--", rest @ ..] => {
                (PathBuf::from(env!("CARGO_BIN_EXE_figaroh")), rest.to_vec())
            }
            ["cargo", "run", "--release", "-p", "figaroh-codegen", "--", rest @ ..] => {
                (bin_dir.join("figaroh-codegen"), rest.to_vec())
            }
            ["figaroh", rest @ ..] => (PathBuf::from(env!("CARGO_BIN_EXE_figaroh")), rest.to_vec()),
            _ => panic!("README command line not run by this test and not listed: {line}"),
        };
        if !program.exists() {
            eprintln!("skipped (not built in this run): {line}");
            skipped += 1;
            continue;
        }
        // The README shows the TX40 identification twice (same folder): --force lets the
        // second run write.
        let mut cmd = Command::new(&program);
        cmd.args(&args).current_dir(&scratch);
        if args.first() == Some(&"identify") || args.first() == Some(&"calibrate") {
            cmd.arg("--force");
        }
        let out = cmd.output().unwrap();
        assert!(
            out.status.success(),
            "{line}: exit {:?}\n{}",
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        );
        ran.push(line.clone());
    }
    eprintln!("README command lines run: {ran:#?}");
    // Six concrete lines (one skipped when `figaroh-codegen` was not built).
    assert!(ran.len() + skipped >= 6, "{ran:?}, {skipped} skipped");
    std::fs::remove_dir_all(&scratch).ok();
}
