//! `mdlc robot [NAME]`: what a robot model declares (joints, limits, sensors), for authors.

use super::exit;
use mdlc::ir::check::num;
use mdlc::lower::JOINT_PREFIX;
use mdlc::robot::Robot;

pub fn run(robot: &Robot) -> i32 {
    println!("{}: {}", robot.name, robot.description);
    println!();
    println!("{:>3} {:>4}  {:<12} {:<20} {:>8} {:>8} {:>9}", "id", "fcp", "name", "aliases", "min °", "max °", "max °/s");
    for j in &robot.joints {
        let fcp = match (j.fcp_id, j.fcp_sign < 0.0) {
            (Some(id), true) => format!("{id}-"),
            (Some(id), false) => id.to_string(),
            (None, _) => "-".into(),
        };
        println!(
            "{:>3} {:>4}  {:<12} {:<20} {:>8} {:>8} {:>9}",
            j.id,
            fcp,
            j.name,
            j.aliases.join(","),
            num(j.min),
            num(j.max),
            num(j.max_speed)
        );
    }
    println!();
    println!("variables: t (s, time since the phase began), {JOINT_PREFIX}<name> (°, measured angle)");
    for s in &robot.sensors {
        println!("  {:<10} {:>8} .. {:<8} {:<6} {}", s.name, num(s.min), num(s.max), s.unit, s.doc);
    }
    println!();
    println!("FCP ids marked `-` are re-signed in the FCP dialect (FCP angle = -raw angle).");
    exit::OK
}
