figaroh_macros::robot_model!("tests/ui/negative_mass.urdf", floating);

fn main() {}
