//! Which robot a behavior is for: the one `--robot` names, else the one the file names
//! (`robot="t1"` on the XML root, or the directive `mdlc: robot(t1)` in any language), else
//! [`DEFAULT`]. Every command chooses the same way.

use crate::diag::{did_you_mean, Diag};
use crate::lower::{self, Given};
use crate::robot::Robot;
use crate::span::Span;
use crate::syntax::{ast::File, directive::Directive};
use std::borrow::Cow;

/// The robot of a behavior that names none, for every command.
pub const DEFAULT: &str = "nao";

pub const UNKNOWN_ROBOT: &str = "mdl::target::unknown_robot";
pub const CONFLICTING_ROBOT: &str = "mdl::target::conflicting_robot";
pub const ROBOT_MISMATCH: &str = "mdl::target::robot_mismatch";

const UNKNOWN_JOINT: &str = "mdl::lower::unknown_joint";

/// Where a file names its robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum How {
    /// `robot="..."` on the XML root element.
    Attribute,
    /// `mdlc: robot(...)` in a comment.
    Directive,
}

/// The robot a file names, with the place of the name.
#[derive(Clone, Debug, PartialEq)]
pub struct Declared {
    pub name: String,
    pub span: Span,
    pub how: How,
}

/// The robot `file` and `directives` name, if any. Reports a malformed `robot(...)` directive,
/// two places that name different robots, and a name that is no built-in robot.
pub fn declared(file: Option<&File>, directives: &[Directive], given: Option<&Robot>, diags: &mut Vec<Diag>) -> Option<Declared> {
    let mut found: Vec<Declared> = Vec::new();
    if let Some(r) = file.and_then(File::robot) {
        found.push(Declared { name: r.name.clone(), span: r.span, how: How::Attribute });
    }
    for d in directives.iter().filter(|d| d.name == "robot") {
        match d.single() {
            Ok(arg) => found.push(Declared { name: arg.text.clone(), span: arg.span, how: How::Directive }),
            Err(e) => diags.push(e),
        }
    }
    let first = found.first()?.clone();
    for other in &found[1..] {
        if other.name != first.name {
            diags.push(
                Diag::error(CONFLICTING_ROBOT, format!("the file names two robots, `{}` and `{}`", first.name, other.name), other.span, "this one")
                    .with_label(first.span, "first named here")
                    .with_help("name the robot once (an XML file: `robot=\"...\"` on the root)"),
            );
        }
    }
    // A robot of a robot file is known by the name it gives, when it is the one checked for.
    if Robot::builtin(&first.name).is_none() && given.is_none_or(|g| g.name != first.name) {
        let names = Robot::builtin_names();
        let d = Diag::error(UNKNOWN_ROBOT, format!("unknown robot `{}`", first.name), first.span, "not a built-in robot");
        diags.push(match did_you_mean(&first.name, names.iter().copied()) {
            Some(s) => d.with_help(format!("did you mean `{s}`?")),
            None => d.with_help(format!("a file names a built-in robot ({}); for a robot TOML file or a model directory, pass --robot", names.join(", "))),
        });
        return None;
    }
    Some(first)
}

/// The robot to check against: `given` (`--robot`, warned about when the file names another),
/// else the one the file names, else [`DEFAULT`].
pub fn choose<'r>(given: Option<&'r Robot>, declared: Option<&Declared>, diags: &mut Vec<Diag>) -> Cow<'r, Robot> {
    match (given, declared) {
        (Some(robot), Some(d)) => {
            // `nao0` is another name of `nao`: the robot is the same.
            let named = Robot::builtin(&d.name).map_or_else(|| d.name.clone(), |r| r.name);
            if robot.name != named {
                diags.push(
                    Diag::warning(
                        ROBOT_MISMATCH,
                        format!("the behavior is for `{}`, but it is checked for `{}` (--robot)", d.name, robot.name),
                        d.span,
                        format!("the file says `{}`", d.name),
                    )
                    .with_help(format!("--robot overrides the file; leave it out to use `{}`, or change the file", d.name)),
                );
            }
            Cow::Borrowed(robot)
        }
        (Some(robot), None) => Cow::Borrowed(robot),
        (None, Some(d)) => Cow::Owned(Robot::builtin(&d.name).expect("declared() returns built-in names only without a given robot")),
        (None, None) => Cow::Owned(default_robot()),
    }
}

pub fn default_robot() -> Robot {
    Robot::builtin(DEFAULT).expect("the default robot is built in")
}

/// When `robot` lacks joints the file moves and another built-in robot has them all, says so
/// once, on the first unknown-joint error: the file is most likely for that robot.
pub fn hint_other_robot(file: &File, robot: &Robot, params: &[Given], declared: Option<&Declared>, xml: bool, diags: &mut [Diag]) {
    let Some(first) = (0..diags.len()).filter(|&i| diags[i].code == UNKNOWN_JOINT).min_by_key(|&i| diags[i].span().start) else { return };
    let fits = Robot::builtin_names().iter().filter(|&&n| n != robot.name).find_map(|&name| {
        let other = Robot::builtin(name)?;
        let mut trial = Vec::new();
        lower::lower(file, &other, params, &mut trial);
        (!trial.iter().any(|d| d.code == UNKNOWN_JOINT)).then_some(name)
    });
    let Some(name) = fits else { return };
    let how = if xml { format!("add robot=\"{name}\" to the root element") } else { format!("add the line `# mdlc: robot({name})`") };
    let hint = match declared {
        Some(d) if d.name == name => format!("these are the joints of `{name}`, the robot the file names; leave out --robot"),
        Some(d) if d.name == robot.name => format!("these are the joints of `{name}`, but the file says `{}`; change it to `{name}`", d.name),
        _ => format!("these are the joints of `{name}`; {how} or pass --robot {name}"),
    };
    let d = &mut diags[first];
    d.help = Some(match d.help.take() {
        Some(h) => format!("{h}\n{hint}"),
        None => hint,
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::driver::{check_for, Options};

    fn robot_of(src: &str, given: Option<&Robot>) -> (String, Vec<&'static str>) {
        let (checked, robot) = check_for(src.as_bytes(), given, &Options::default());
        (robot.name.clone(), checked.diags.iter().map(|d| d.code).collect())
    }

    #[test]
    fn the_flag_wins_then_the_file_then_the_default() {
        let t1 = "# mdlc: robot(t1)\nj10 20 2 g4\n";
        assert_eq!(robot_of(t1, None), ("t1".into(), vec![]));
        let nao = Robot::builtin("nao").unwrap();
        assert_eq!(robot_of(t1, Some(&nao)), ("nao".into(), vec![ROBOT_MISMATCH]));
        assert_eq!(robot_of("j8 -60 2 g4\n", None), (DEFAULT.into(), vec![]));
        assert_eq!(robot_of("# mdlc: robot(nao0)\nj8 -60 2 g4\n", Some(&nao)), ("nao".into(), vec![]));
        let xml = "<behavior type=\"slot\" robot=\"k1\"><slot delta=\"100\"><move id=\"HeadYaw\" angle=\"1\"/></slot></behavior>";
        assert_eq!(robot_of(xml, None), ("k1".into(), vec![]));
    }

    #[test]
    fn a_bad_name_or_two_names_are_errors_and_the_default_is_used() {
        assert_eq!(robot_of("# mdlc: robot(t2)\nj8 -60 2 g4\n", None), (DEFAULT.into(), vec![UNKNOWN_ROBOT]));
        assert_eq!(robot_of("# mdlc: robot(t1, k1)\nj8 -60 2 g4\n", None), (DEFAULT.into(), vec![crate::syntax::directive::MALFORMED]));
        let (name, codes) = robot_of("# mdlc: robot(t1)\n# mdlc: robot(k1)\nj10 20 2 g4\n", None);
        assert_eq!((name.as_str(), codes), ("t1", vec![CONFLICTING_ROBOT]));
    }

    #[test]
    fn the_other_robot_is_named_once_and_only_when_it_has_every_joint() {
        let src = "<behavior type=\"slot\"><slot delta=\"100\"><move id=\"Waist\" angle=\"1\"/><move id=\"LHipPitch\" angle=\"1\"/></slot></behavior>";
        let (checked, _) = check_for(src.as_bytes(), None, &Options::default());
        let helps: Vec<_> = checked.diags.iter().map(|d| d.help.clone()).collect();
        assert_eq!(helps.len(), 2);
        assert!(helps[0].as_deref().unwrap().contains("these are the joints of `t1`"), "{helps:?}");
        assert_eq!(helps[1], None);
        // No robot has both the T1's waist and the NAO's thigh: no hint.
        let mixed = "<behavior type=\"slot\"><slot delta=\"100\"><move id=\"Waist\" angle=\"1\"/><move id=\"LThigh2\" angle=\"1\"/></slot></behavior>";
        let (checked, _) = check_for(mixed.as_bytes(), None, &Options::default());
        assert!(checked.diags.iter().all(|d| !d.help.as_deref().unwrap_or("").contains("these are the joints")), "{:?}", checked.diags);
    }
}
