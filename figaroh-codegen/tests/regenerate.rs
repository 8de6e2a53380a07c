//! Every checked-in generated module says in its second line how to regenerate it
//! ("Regenerate with: figaroh-codegen URDF FLAGS -o <this file>"): running the command
//! with exactly those flags (the files they name found through `generated/manifest.txt`)
//! gives the file byte for byte.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn the_header_command_regenerates_every_shipped_module() {
    let root = repo();
    let manifest = std::fs::read_to_string(root.join("generated/manifest.txt")).unwrap();
    let mut checked = 0;
    for line in manifest
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let words: Vec<&str> = line.split_whitespace().collect();
        let (module, urdf) = (words[0], words[1]);
        // The files the manifest's options name, by their file names.
        let files: Vec<&str> = words[2..]
            .iter()
            .copied()
            .filter(|w| !w.starts_with("--"))
            .collect();
        let file = root.join(format!("generated/src/{module}.rs"));
        let text = std::fs::read_to_string(&file).unwrap();
        let second = text.lines().nth(1).unwrap();
        let name = Path::new(urdf).file_name().unwrap().to_str().unwrap();
        let prefix = format!("// Regenerate with: figaroh-codegen {name}");
        let flags = second
            .strip_prefix(&prefix)
            .and_then(|r| r.split(" -o <this file>").next())
            .unwrap_or_else(|| panic!("{module}: {second}"));
        assert!(
            !flags.contains('('),
            "{module}: flags the command line lacks: {flags}"
        );
        let args: Vec<String> = flags
            .split_whitespace()
            .map(|a| {
                match files
                    .iter()
                    .find(|f| Path::new(f).file_name().unwrap().to_str() == Some(a))
                {
                    Some(f) => root.join(f).display().to_string(),
                    None => a.to_string(),
                }
            })
            .collect();
        let out = Command::new(env!("CARGO_BIN_EXE_figaroh-codegen"))
            .arg(root.join(urdf))
            .args(&args)
            .current_dir(&root)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{module}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.stdout == text.as_bytes(),
            "{module}: `figaroh-codegen {urdf}{flags}` does not give generated/src/{module}.rs"
        );
        checked += 1;
    }
    assert_eq!(checked, 8, "the manifest's modules");
}
