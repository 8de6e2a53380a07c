//! The generated code's variants for targets with AVX2: a part with 5 to 15 `sin_cos`
//! calls batches them into one `rt::sin_cos_n` only where `rt::BATCH_SIN_COS`
//! (`cfg!(target_feature = "avx2")`) holds, and a dense twin's parts clear its
//! structural zeros only where `rt::SPREAD_ZEROS` (the same condition) holds, so the
//! tests, built for the default target, run neither. Here the shipped UR10 module (its
//! `sin_cos` batches) and TIAGo's (its dense regressor shares the parts of
//! `regressor_nonzeros`) are compiled again by `rustc -C target-feature=+avx2` into a
//! child program, which prints every public function's outputs at 8 states; they must
//! be bitwise the default build's (the batch computes the same `sin_cos`, lane by lane;
//! the zeros are the same zeros), and the dense regressor its non-zeros with zeros
//! elsewhere in both. Skipped (with a message) where the CPU has no AVX2 or `rustc` is
//! not on the path.

mod ur10 {
    mod m {
        pub use figaroh_generated::ur10::*;
    }
    include!("avx2/probe.rs");
}
mod tiago {
    mod m {
        pub use figaroh_generated::tiago::*;
    }
    include!("avx2/probe.rs");
}

#[test]
fn avx2_build_of_the_ur10_module_is_bitwise_the_default_build() {
    avx2_build_is_bitwise_the_default_build("ur10", "if rt::BATCH_SIN_COS", ur10::probe_outputs);
}

#[test]
fn avx2_build_of_the_tiago_module_is_bitwise_the_default_build() {
    avx2_build_is_bitwise_the_default_build("tiago", "if rt::SPREAD_ZEROS", tiago::probe_outputs);
}

/// Builds `generated/src/{name}.rs` for AVX2 in a child program (which must hold
/// `variant`, the code that differs) and compares its outputs with `default_outputs`,
/// the default build's.
fn avx2_build_is_bitwise_the_default_build(
    name: &str,
    variant: &str,
    default_outputs: fn() -> String,
) {
    #[cfg(target_arch = "x86_64")]
    let has_avx2 = std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    let has_avx2 = false;
    if !has_avx2 {
        eprintln!("skipped: this CPU has no AVX2");
        return;
    }
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let module = root.join(format!("../generated/src/{name}.rs"));
    let source = std::fs::read_to_string(&module).expect("the shipped module");
    assert!(
        source.contains(variant),
        "the {name} module has no `{variant}`: nothing to test"
    );
    let dir = std::env::temp_dir().join(format!("figaroh-avx2-{name}-{}", std::process::id()));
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
        "rustc -C target-feature=+avx2 on the {name} module failed:\n{}",
        String::from_utf8_lossy(&built.stderr)
    );
    let run = std::process::Command::new(&exe).output().unwrap();
    assert!(run.status.success(), "the AVX2 probe failed");
    let avx2 = String::from_utf8(run.stdout).unwrap();
    let default = default_outputs();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(avx2.lines().count(), default.lines().count());
    for (x, y) in avx2.lines().zip(default.lines()) {
        let f = y.split(' ').next().unwrap();
        assert_eq!(
            x, y,
            "{name} {f}: the AVX2 build differs from the default build"
        );
    }
    let one = format!("regressor_is_its_nonzeros {:016x}", 1.0f64.to_bits());
    assert_eq!(
        default
            .lines()
            .filter(|l| l.starts_with("regressor_is"))
            .count(),
        8
    );
    for l in default.lines().filter(|l| l.starts_with("regressor_is")) {
        assert_eq!(l, one, "{name}: the dense regressor is not its non-zeros");
    }
}
