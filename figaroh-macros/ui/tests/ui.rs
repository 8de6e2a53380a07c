//! `robot_model!` errors point at the macro call, with the file and what was wrong.

#[test]
fn compile_errors_point_at_the_macro_call() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
