//! Every change to emitted code is reviewed: the double pendulum's generated module is
//! an `insta` snapshot (`cargo insta review`, or `INSTA_UPDATE=always` to accept).

use figaroh_codegen::Config;
use std::path::PathBuf;

fn pendulum() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/urdf/double_pendulum.urdf")
}

#[test]
fn double_pendulum_module() {
    let g = Config::new()
        .urdf(pendulum())
        .module_name("double_pendulum")
        .generate()
        .unwrap();
    insta::assert_snapshot!(g.to_file_string());
}

#[test]
fn double_pendulum_with_friction_and_offsets() {
    let g = Config::new()
        .urdf(pendulum())
        .extras(figaroh_codegen::params::Extras::ALL)
        .frames(vec!["link2".into()])
        .max_ops_per_function(40)
        .generate()
        .unwrap();
    // Split into parts of at most 40 operations: the part/slot machinery in a small case.
    insta::assert_snapshot!(g.to_file_string());
}

#[test]
fn operation_counts_are_reported() {
    let g = Config::new().urdf(pendulum()).generate().unwrap();
    insta::assert_snapshot!(g.report());
}

#[test]
fn double_pendulum_over_four_states() {
    let g = Config::new()
        .urdf(pendulum())
        .module_name("double_pendulum")
        .x4(true)
        .generate()
        .unwrap();
    // `regressor_nonzeros_x4` and `base_regressor_x4`: every input, slot and output entry
    // indexed by the lane `l` of the loop around the body, the zeros filling all lanes.
    let text = g.to_file_string();
    let first = text
        .find("of [`LANES`] states at once")
        .expect("an x4 function");
    let rest = &text[text[..first].rfind('\n').map_or(0, |n| n + 1)..];
    let end = rest
        .find("pub fn static_base_regressor")
        .unwrap_or(rest.len());
    insta::assert_snapshot!(&rest[..end]);
}
