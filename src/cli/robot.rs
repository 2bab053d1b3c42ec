//! `mdlc robot [NAME]`: what a robot model declares (joints, limits, sensors), for authors.

use super::{Error, Format};
use mdlc::ir::check::num;
use mdlc::lower::JOINT_PREFIX;
use mdlc::robot::{Protocol, Robot, Server};
use std::fmt::Write as _;
use std::io::Write as _;

pub fn run(robot: &Robot, format: Format, entities: bool) -> Result<(), Error> {
    let mut out = match format {
        _ if entities => robot.entities(),
        Format::Human => table(robot),
        Format::Json => json(robot).to_string(),
    };
    if format == Format::Json {
        out.push('\n');
    }
    // A closed pipe (`mdlc robot | head`) is not an error worth reporting.
    let _ = std::io::stdout().write_all(out.as_bytes());
    Ok(())
}

/// One server of the robot, for a reader: `rcssmj: model nao0 (built in), velocity control, …`.
fn server_line(s: &Server) -> String {
    let mut line = format!("{}: model {}", s.protocol.name(), s.model);
    if s.mjcf.is_some() {
        line.push_str(" (built-in MJCF)");
    }
    if s.protocol == Protocol::Rcssmj {
        line.push_str(&format!(", {} control", s.control.name()));
        if let Some(g) = s.velocity_gain {
            line.push_str(&format!(", velocity servo {} N·m·s/rad", num(g)));
        }
    }
    line
}

/// The joints as rows of cells, each column as wide as its widest cell.
fn table(robot: &Robot) -> String {
    let mut rows: Vec<[String; 7]> = vec![["id", "fcp", "name", "aliases", "min °", "max °", "max °/s"].map(String::from)];
    for j in &robot.joints {
        let fcp = match (j.fcp_id, j.fcp_sign < 0.0) {
            (Some(id), true) => format!("{id}*"),
            (Some(id), false) => id.to_string(),
            (None, _) => "-".into(),
        };
        let aliases = if j.aliases.is_empty() { "-".to_string() } else { j.aliases.join(",") };
        rows.push([j.id.to_string(), fcp, j.name.clone(), aliases, num(j.min), num(j.max), num(j.max_speed)]);
    }
    let width = |c: usize| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0);
    let w: Vec<usize> = (0..7).map(width).collect();
    let mut out = String::new();
    let _ = writeln!(out, "{}: {}", robot.name, robot.description);
    for (i, server) in robot.servers.iter().enumerate() {
        let _ = writeln!(out, "{} {}", if i == 0 { "runs on" } else { "     or" }, server_line(server));
    }
    let _ = writeln!(out);
    for r in &rows {
        // Numbers right-aligned, names left-aligned; the fcp column keeps its digits aligned
        // whether or not a `*` follows them.
        let fcp = if r[1].ends_with('*') { r[1].clone() } else { format!("{} ", r[1]) };
        let line = format!(
            "{:>w0$} {:>w1$}  {:<w2$}  {:<w3$}  {:>w4$}  {:>w5$}  {:>w6$}",
            r[0],
            fcp,
            r[2],
            r[3],
            r[4],
            r[5],
            r[6],
            w0 = w[0].max(3),
            w1 = w[1] + 1,
            w2 = w[2],
            w3 = w[3],
            w4 = w[4],
            w5 = w[5],
            w6 = w[6]
        );
        let _ = writeln!(out, "{}", line.trim_end());
    }
    let _ = writeln!(out, "{}", legend(robot));
    let _ = writeln!(out);
    let _ = writeln!(out, "variables: t (s, time since the phase began), {JOINT_PREFIX}<name> (°, measured angle)");
    let sw = robot.sensors.iter().map(|s| s.name.chars().count()).max().unwrap_or(0);
    let lw = robot.sensors.iter().map(|s| num(s.min).chars().count()).max().unwrap_or(0);
    let hw = robot.sensors.iter().map(|s| num(s.max).chars().count()).max().unwrap_or(0);
    let uw = robot.sensors.iter().map(|s| s.unit.chars().count()).max().unwrap_or(0);
    for s in &robot.sensors {
        let _ = writeln!(out, "  {:<sw$}  {:>lw$} .. {:<hw$}  {:<uw$}  {}", s.name, num(s.min), num(s.max), s.unit, s.doc);
    }
    let _ = writeln!(out, "torso forward axis: {} (the frame of the sensors and the pose)", robot.torso_forward.name());
    out
}

fn legend(robot: &Robot) -> String {
    let mut s = String::from("fcp: the joint's id in the FCP dialect; `-`: none");
    if robot.joints.iter().any(|j| j.fcp_id.is_some() && j.fcp_sign < 0.0) {
        s.push_str("; `*`: re-signed there (FCP angle = -raw angle)");
    }
    s
}

fn json(robot: &Robot) -> serde_json::Value {
    let joints: Vec<_> = robot
        .joints
        .iter()
        .map(|j| {
            let names: Vec<&str> = std::iter::once(j.name.as_str()).chain(j.aliases.iter().map(String::as_str)).collect();
            serde_json::json!({
                "id": j.id,
                "names": names,
                "fcp_id": j.fcp_id,
                "fcp_sign": j.fcp_sign,
                "range": [j.min, j.max],
                "speed": j.max_speed,
                "gains": j.pd.map(|g| serde_json::json!({ "kp": g.kp, "kd": g.kd })),
                "mirror": robot.mirror_table.then(|| serde_json::json!({ "joint": robot.joints[j.mirror as usize].name, "sign": j.mirror_sign })),
            })
        })
        .collect();
    let sensors: Vec<_> = robot
        .sensors
        .iter()
        .map(|s| {
            let mirror = robot.mirror_table.then(|| serde_json::json!({ "sensor": robot.sensors[s.mirror as usize].name, "sign": s.mirror_sign }));
            serde_json::json!({ "name": s.name, "unit": s.unit, "range": [s.min, s.max], "doc": s.doc, "mirror": mirror })
        })
        .collect();
    let g = robot.default_gains;
    serde_json::json!({
        "name": robot.name,
        "description": robot.description,
        "protocol": robot.server.protocol.name(),
        "servers": robot.servers.iter().map(|s| serde_json::json!({
            "protocol": s.protocol.name(),
            "model": s.model,
            "builtin_mjcf": s.mjcf.is_some(),
            "control": (s.protocol == Protocol::Rcssmj).then(|| s.control.name()),
            "velocity_gain": s.velocity_gain,
        })).collect::<Vec<_>>(),
        "default_gains": { "kp": g.kp, "ki": g.ki, "kd": g.kd },
        "torso_forward": robot.torso_forward.name(),
        "joints": joints,
        "sensors": sensors,
    })
}
