//! `mdlc robot [NAME]`: what a robot model declares (joints, limits, sensors), for authors.

use super::exit;
use mdlc::ir::check::num;
use mdlc::lower::JOINT_PREFIX;
use mdlc::robot::Robot;
use std::fmt::Write as _;
use std::io::Write as _;

pub fn run(robot: &Robot) -> i32 {
    let mut out = String::new();
    let _ = writeln!(out, "{}: {}", robot.name, robot.description);
    let _ = writeln!(out);
    let _ = writeln!(out, "{:>3} {:>4}  {:<12} {:<20} {:>8} {:>8} {:>9}", "id", "fcp", "name", "aliases", "min °", "max °", "max °/s");
    for j in &robot.joints {
        let fcp = match (j.fcp_id, j.fcp_sign < 0.0) {
            (Some(id), true) => format!("{id}-"),
            (Some(id), false) => id.to_string(),
            (None, _) => "-".into(),
        };
        let _ = writeln!(out, 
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
    let _ = writeln!(out);
    let _ = writeln!(out, "variables: t (s, time since the phase began), {JOINT_PREFIX}<name> (°, measured angle)");
    for s in &robot.sensors {
        let _ = writeln!(out, "  {:<10} {:>8} .. {:<8} {:<6} {}", s.name, num(s.min), num(s.max), s.unit, s.doc);
    }
    let _ = writeln!(out);
    let _ = writeln!(out, "FCP ids marked `-` are re-signed in the FCP dialect (FCP angle = -raw angle).");
    // A closed pipe (`mdlc robot | head`) is not an error worth reporting.
    let _ = std::io::stdout().write_all(out.as_bytes());
    exit::OK
}
