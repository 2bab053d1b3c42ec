//! The step sequences that ended by their timeout, as `mdlc trace` and `mdlc run` report them
//! after a run: such a sequence let the behavior go on with a joint short of its target.

use super::say;
use mdlc::vm::{Engine, Role, Timeout};

/// One line per sequence that timed out, in the order they run (the preparation's first).
/// `joints` names the joints by id.
pub fn lines(engine: &Engine, joints: &[String]) -> Vec<String> {
    engine.timeouts().map(|t| line(t, joints)).collect()
}

/// Prints [`lines`] on standard error.
pub fn print(engine: &Engine, joints: &[String]) {
    for l in lines(engine, joints) {
        say(&l);
    }
}

fn line(t: &Timeout, joints: &[String]) -> String {
    let whose = match t.role {
        Role::Prep => "--prep sequence",
        Role::Main => "sequence",
        Role::Then => "--then sequence",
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
        let t = Timeout { role: Role::Main, phase: 0, after: 2.0, worst: Some((1, 14.62)), times: 1 };
        assert_eq!(line(&t, &names), "sequence 1 timed out after 2.00 s: LKnee is 14.6° from its target");
        let t = Timeout { role: Role::Prep, phase: 2, after: 0.5, worst: None, times: 3 };
        assert_eq!(line(&t, &names), "--prep sequence 3 timed out after 0.50 s, before its last sub-step (3 times)");
        let t = Timeout { role: Role::Main, phase: 1, after: 0.5, worst: Some((7, f64::NAN)), times: 2 };
        assert_eq!(line(&t, &names), "sequence 2 timed out after 0.50 s: joint 7 has no measured angle (2 times)");
    }
}
