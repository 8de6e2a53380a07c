//! The generated code's variant for targets with AVX2: a part with 5 to 15 `sin_cos`
//! calls batches them into one `rt::sin_cos_n` only where `rt::BATCH_SIN_COS`
//! (`cfg!(target_feature = "avx2")`) holds, so the tests, built for the default target,
//! run the calls one by one. Here the shipped UR10 module is compiled again by `rustc -C target-feature=+avx2` into a child
//! program, which prints every public function's outputs at 8 states; they must be
//! bitwise the default build's (the batch computes the same `sin_cos`, lane by lane).
//! Skipped (with a message) where the CPU has no AVX2 or `rustc` is not on the path.

mod m {
    pub use figaroh_generated::ur10::*;
}
include!("avx2/probe.rs");

#[test]
fn avx2_build_of_the_ur10_module_is_bitwise_the_default_build() {
    #[cfg(target_arch = "x86_64")]
    let has_avx2 = std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    let has_avx2 = false;
    if !has_avx2 {
        eprintln!("skipped: this CPU has no AVX2");
        return;
    }
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let module = root.join("../generated/src/ur10.rs");
    let source = std::fs::read_to_string(&module).expect("the shipped UR10 module");
    assert!(
        source.contains("if rt::BATCH_SIN_COS"),
        "the UR10 module has no AVX2 variant: nothing to test"
    );
    let dir = std::env::temp_dir().join(format!("figaroh-avx2-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The child reads the module and the probe where they are (`{:?}`: as string literals).
    std::fs::write(
        dir.join("main.rs"),
        format!(
            "#[allow(dead_code, unused)]\n#[path = {:?}]\nmod m;\ninclude!({:?});\n\
             fn main() {{\n    print!(\"{{}}\", probe_outputs());\n}}\n",
            module.display().to_string(),
            root.join("it/avx2/probe.rs").display().to_string(),
        ),
    )
    .unwrap();
    let exe = dir.join("probe");
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let built = std::process::Command::new(&rustc)
        .args([
            "--edition",
            "2021",
            "-C",
            "opt-level=1",
            "-C",
            "target-feature=+avx2",
        ])
        .arg("-o")
        .arg(&exe)
        .arg(dir.join("main.rs"))
        .output();
    let built = match built {
        Ok(b) => b,
        Err(e) => {
            eprintln!("skipped: cannot run {rustc}: {e}");
            return;
        }
    };
    assert!(
        built.status.success(),
        "rustc -C target-feature=+avx2 on the UR10 module failed:\n{}",
        String::from_utf8_lossy(&built.stderr)
    );
    let run = std::process::Command::new(&exe).output().unwrap();
    assert!(run.status.success(), "the AVX2 probe failed");
    let avx2 = String::from_utf8(run.stdout).unwrap();
    let default = probe_outputs();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(avx2.lines().count(), default.lines().count());
    for (x, y) in avx2.lines().zip(default.lines()) {
        let name = y.split(' ').next().unwrap();
        assert_eq!(
            x, y,
            "{name}: the AVX2 build differs from the default build"
        );
    }
}
