//! The step sequences that ended by their timeout, as `mdlc trace` and `mdlc run` report them
//! after a run: such a sequence let the behavior go on with a joint short of its target.

use super::say;
use mdlc::vm::{Engine, Role, Timeout};

/// One line per sequence that timed out, in the order they run (the preparation's first).
/// `joints` names the joints by id, `behaviors` the behaviors in the order they run.
pub fn lines(engine: &Engine, joints: &[String], behaviors: &[&str]) -> Vec<String> {
    engine.timeouts().map(|t| line(t, joints, behaviors)).collect()
}

/// Prints [`lines`] on standard error.
pub fn print(engine: &Engine, joints: &[String], behaviors: &[&str]) {
    for l in lines(engine, joints, behaviors) {
        say(&l);
    }
}

fn line(t: &Timeout, joints: &[String], behaviors: &[&str]) -> String {
    let whose = match t.role {
        Role::Prep => "--prep sequence".to_string(),
        Role::Main => "sequence".to_string(),
        Role::Then => format!("`{}`'s sequence", behaviors.get(t.stage).copied().unwrap_or("--then")),
    };
    let mut s = format!("{whose} {} timed out after {:.2} s", t.phase + 1, t.after);
    match t.worst {
        Some((j, off)) => {
            let name = joints.get(j as usize).map_or_else(|| format!("joint {j}"), String::clone);
            if off.is_finite() {
                s.push_str(&format!(": {name} is {off:.1}° from its target"));
            } else {
                s.push_str(&format!(": {name} has no measured angle"));
            }
        }
        None => s.push_str(", before its last sub-step"),
    }
    if t.times > 1 {
        s.push_str(&format!(" ({} times)", t.times));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_names_the_sequence_the_joint_and_how_far() {
        let names = vec!["HeadYaw".to_string(), "LKnee".to_string()];
        let order = ["walk.xml", "kick.xml"];
        let t = Timeout { role: Role::Main, stage: 0, phase: 0, after: 2.0, worst: Some((1, 14.62)), times: 1 };
        assert_eq!(line(&t, &names, &order), "sequence 1 timed out after 2.00 s: LKnee is 14.6° from its target");
        let t = Timeout { role: Role::Prep, stage: 0, phase: 2, after: 0.5, worst: None, times: 3 };
        assert_eq!(line(&t, &names, &order), "--prep sequence 3 timed out after 0.50 s, before its last sub-step (3 times)");
        let t = Timeout { role: Role::Main, stage: 0, phase: 1, after: 0.5, worst: Some((7, f64::NAN)), times: 2 };
        assert_eq!(line(&t, &names, &order), "sequence 2 timed out after 0.50 s: joint 7 has no measured angle (2 times)");
        let t = Timeout { role: Role::Then, stage: 1, phase: 0, after: 1.0, worst: None, times: 1 };
        assert_eq!(line(&t, &names, &order), "`kick.xml`'s sequence 1 timed out after 1.00 s, before its last sub-step");
    }
}
