//! `imc_bag`: record a live ROS 2 graph into a rosbag2 (MCAP) bag, and plot
//! a bag or a run summary into figures. (Subcommands follow.)

fn main() {
    eprintln!("imc_bag: subcommands record and plot are not implemented yet");
    std::process::exit(2);
}
