// trybuild compiles this in target/tests/trybuild/figaroh-macros-ui: the path climbs back to the repository.
figaroh_macros::robot_model!("../../../../figaroh-macros/ui/tests/ui/negative_mass.urdf");

fn main() {}
