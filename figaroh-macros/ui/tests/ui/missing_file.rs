figaroh_macros::robot_model!("no/such/robot.urdf");

fn main() {}
