//! The `mdlc` binary: exit codes, output formats, standard input, color.

use crate::support::*;
use std::process::{Command, Output};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const BAD_SLOT: &[u8] = br#"<behavior name="x" type="slot">
  <slot name="a" delta="200">
    <move id="&LKnee;" angle="20"/>
    <move id="9" angle="-60" kp="-1"/>
  </slot>
</behavior>
"#;

/// Each command as [`shown`] shows it, one after the other: one snapshot for a test's cases.
fn all_shown(cases: &[(&[&str], Option<&[u8]>)]) -> String {
    cases.iter().map(|(args, stdin)| shown(args, *stdin)).collect::<Vec<_>>().join("\n")
}

#[test]
fn a_clean_file_exits_zero_and_says_so() {
    insta::assert_snapshot!(shown(&["check", "examples/nao/bend_stretch.step"], None));
}

#[test]
fn errors_exit_one_and_are_rendered_with_code_label_and_help() {
    insta::assert_snapshot!(shown(&["check", "--color", "never", "-"], Some(BAD_SLOT)));
}

#[test]
fn warnings_fail_only_with_deny_warnings() {
    let src: &[u8] = br#"<behavior name="x" type="slot"><slot name="a" delta="200"><move id="9" angle="-60" kp="-1"/></slot></behavior>"#;
    insta::assert_snapshot!(all_shown(&[(&["check", "-"], Some(src)), (&["check", "--deny-warnings", "-"], Some(src))]));
}

#[test]
fn json_output_is_one_parseable_object_per_diagnostic() {
    let o = mdlc(&["check", "--format", "json", "-"], Some(BAD_SLOT));
    assert_eq!(o.status.code(), Some(1));
    let lines: Vec<serde_json::Value> = String::from_utf8(o.stdout).unwrap().lines().map(|l| serde_json::from_str(l).expect("valid JSON")).collect();
    assert_eq!(lines.len(), 2);
    let limit = lines.iter().find(|v| v["code"] == "mdl::check::joint_limit").expect("the limit error");
    assert_eq!(limit["severity"], "error");
    assert_eq!(limit["file"], "<stdin>");
    assert_eq!(limit["line"], 3);
    let start = limit["start"].as_u64().unwrap() as usize;
    assert_eq!(&BAD_SLOT[start..limit["end"].as_u64().unwrap() as usize], b"20");
    assert!(limit["labels"][0]["primary"].as_bool().unwrap());
    assert!(limit["help"].is_string());
    let gain = lines.iter().find(|v| v["code"] == "mdl::check::negative_gain").unwrap();
    assert_eq!(gain["severity"], "warning");
}

#[test]
fn several_files_are_checked_in_one_call() {
    insta::assert_snapshot!(shown(&["check", "examples/nao/bend_stretch.step", "examples/nao/example1.xml"], None));
}

#[test]
fn usage_errors_and_unreadable_files_exit_two() {
    insta::assert_snapshot!(all_shown(&[
        (&["check"], None),
        (&["check", "--format", "yaml", "x.xml"], None),
        (&["check", "no/such/file.xml"], None),
        (&["check", "--robot", "nao9", "examples/nao/bend_stretch.step"], None),
        (&["check", "--param", "A1", "examples/nao/bend_stretch.step"], None),
    ]));
}

#[test]
fn color_always_colors_and_no_color_is_honoured_by_auto() {
    let o = mdlc(&["check", "--color", "always", "-"], Some(BAD_SLOT));
    assert!(stderr(&o).contains('\u{1b}'), "escape codes with --color always");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_mdlc"));
    let o = cmd.args(["check", "examples/nao/kick.xml"]).current_dir(root()).env("NO_COLOR", "1").output().unwrap();
    assert!(!stderr(&o).contains('\u{1b}'));
}

#[test]
fn the_robot_subcommand_lists_joints_and_sensors() {
    insta::assert_snapshot!(shown(&["robot", "nao"], None));
}

/// Every example and corpus file, with the robot it is written for.
fn behaviors() -> Vec<(std::path::PathBuf, String)> {
    behavior_files().into_iter().map(|p| (p.clone(), robot_for(&p).name)).collect()
}

#[test]
fn build_disasm_and_trace_work_on_every_example_and_corpus_file() {
    let dir = std::env::temp_dir().join(format!("mdlc-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (path, robot) in behaviors() {
        let file = path.to_str().unwrap();
        let name = rel(&path);
        let out = dir.join("b.mdlb");
        let o = mdlc(&["build", file, "--robot", &robot, "-o", out.to_str().unwrap()], None);
        assert!(o.status.success(), "{name}: build failed: {}", stderr(&o));
        assert!(stderr(&o).contains("wrote"), "{name}: {}", stderr(&o));
        // The file disassembles to exactly what the source compiles to (without source lines).
        let from_file = mdlc(&["disasm", out.to_str().unwrap()], None);
        assert!(from_file.status.success(), "{name}: disasm of the .mdlb failed: {}", stderr(&from_file));
        let listing = String::from_utf8(from_file.stdout).unwrap();
        assert!(listing.starts_with(&format!("program for robot {robot}\n")), "{name}: {listing}");
        let from_source = mdlc(&["disasm", file, "--robot", &robot], None);
        assert!(from_source.status.success(), "{name}: disasm failed: {}", stderr(&from_source));
        let strip = |s: &str| s.lines().map(|l| l.split("  # ").next().unwrap().trim_end().to_string()).collect::<Vec<_>>();
        assert_eq!(strip(&listing), strip(&String::from_utf8(from_source.stdout).unwrap()), "{name}");
        let (csv, svg) = (dir.join("t.csv"), dir.join("t.svg"));
        let o = mdlc(&["trace", file, "--robot", &robot, "--duration", "1", "--csv", csv.to_str().unwrap(), "--svg", svg.to_str().unwrap()], None);
        assert!(o.status.success(), "{name}: trace failed: {}", stderr(&o));
        let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
        assert_eq!(rows, 1 + 51, "{name}: a header and one row per tick of 1 s");
        assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"), "{name}: an SVG");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_damaged_bytecode_file_is_refused_with_the_reason() {
    let dir = std::env::temp_dir().join(format!("mdlc-damaged-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("kick.mdlb");
    assert!(mdlc(&["build", "examples/nao/kick.xml", "-o", out.to_str().unwrap()], None).status.success());
    let mut bytes = std::fs::read(&out).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x40;
    std::fs::write(&out, &bytes).unwrap();
    let shown = shown(&["disasm", out.to_str().unwrap()], None).replace(dir.to_str().unwrap(), "$TMP");
    std::fs::remove_dir_all(&dir).unwrap();
    insta::assert_snapshot!(shown);
}

#[test]
fn run_options_no_server_takes_are_refused_before_any_server_starts() {
    let mut shown = Vec::new();
    for args in [
        &["examples/t1/stand.xml", "--repeat", "0"][..],
        &["examples/t1/stand.xml", "--protocol", "simspark"][..],
        &["examples/t1/stand.xml", "--plot", "no-such-dir/run.svg"][..],
        &["examples/t1/stand.xml", "--plot", "run.png"][..],
        &["examples/t1/stand.xml", "--record", "no-such-dir/run.csv"][..],
        &["examples/t1/stand.xml", "--beam", "nan", "0", "0"][..],
        &["examples/t1/stand.xml", "--beam", "0", "1e12", "0"][..],
        &["examples/t1/stand.xml", "--team", "a b"][..],
        &["examples/t1/stand.xml", "--unum", "100"][..],
        &["examples/nao/bend_stretch.step", "--robot", "nao", "--server", "127.0.0.1:1", "--protocol", "simspark", "--unum", "12"][..],
    ] {
        let args = [&["run"][..], args].concat();
        let o = mdlc(&args, None);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("started rcssservermj") && !err.contains("connect"), "{args:?}: {err}");
        shown.push(format!("$ mdlc {}\nexit: {:?}\n----- stderr\n{err}", args.join(" "), o.status.code()));
    }
    insta::assert_snapshot!(shown.join("\n"));
}

#[test]
fn a_param_that_names_no_parameter_or_leaves_its_range_is_refused_not_silently_run() {
    insta::assert_snapshot!(all_shown(&[
        (&["trace", "examples/t1/squat.xml", "--robot", "t1", "--param", "dept=5"], None),
        (&["trace", "examples/t1/squat.xml", "--robot", "t1", "--param", "depth=50"], None),
        (&["check", "examples/t1/squat.xml", "--robot", "t1", "--param", "depth=-1"], None),
        (&["build", "examples/nao/example1.xml", "--param", "3=1", "-o", "-"], None),
        (&["check", "examples/nao/example1.xml", "--param", "zz=1"], None),
        (&["run", "examples/t1/stand.xml", "--prep", "examples/t1/squat.xml", "--param", "deph=1"], None),
        (&["trace", "tests/golden/v1.mdlb", "--param", "x=1"], None),
        // Given to the preparation, a parameter is no typo (and the run goes on to connect).
        (&["run", "examples/t1/stand.xml", "--prep", "examples/t1/squat.xml", "--param", "depth=1", "--server", "127.0.0.1:1"], None),
    ]));
    let o = mdlc(&["trace", "examples/t1/squat.xml", "--robot", "t1", "--param", "depth=5"], None);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_folder_is_walked_as_ripgrep_walks_skipping_hidden_ignored_and_other_xml() {
    let dir = std::env::temp_dir().join(format!("mdlc-it-walk-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let bad = r#"<behavior type="slot"><slot delta="400"><move id="8" angle="-400"/></slot></behavior>"#;
    let good = r#"<behavior type="slot"><slot delta="400"><move id="8" angle="-40"/></slot></behavior>"#;
    for (name, text) in [
        ("good.xml", good),
        // A typo of the root is a behavior with an error, and is checked.
        ("typo.xml", "<behaviour type=\"slot\"></behaviour>"),
        (".venv/lib/test.xml", bad),
        ("build/out.xml", bad),
        ("robot/robot.xml", "<mujoco model=\"x\"><worldbody/></mujoco>"),
        (".gitignore", "build/\n"),
    ] {
        let path = dir.join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }
    let o = mdlc(&["check", &dir.to_string_lossy()], None);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("typo.xml") && !err.contains("test.xml") && !err.contains("out.xml") && !err.contains("robot.xml"), "{err}");
    assert!(err.ends_with("checked 2 files: 1 error, 0 warnings\n"), "{err}");
    // Named on the command line, another format's file is checked and says what it is.
    let o = mdlc(&["check", &dir.join("robot/robot.xml").to_string_lossy()], None);
    assert!(o.status.code() == Some(1) && stderr(&o).contains("unexpected_root"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_compiled_behavior_given_to_check_is_named_as_one() {
    let out = std::env::temp_dir().join(format!("mdlc-it-check-mdlb-{}.mdlb", std::process::id()));
    let o = mdlc(&["build", "examples/nao/kick.xml", "-o", &out.to_string_lossy()], None);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = mdlc(&["check", &out.to_string_lossy()], None);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("mdl::syntax::binary_file") && err.contains("compiled behavior") && err.contains("mdlc disasm"), "{err}");
    // Nothing of its bytes is echoed.
    assert!(!err.contains("MDLB") && err.len() < 600, "{err}");
    std::fs::remove_file(out).unwrap();
}

#[test]
fn a_missing_robot_file_and_a_huge_parameter_are_named_for_what_they_are() {
    let o = mdlc(&["trace", "examples/nao/kick.xml", "--robot", "./nope.toml"], None);
    assert!(o.status.code() == Some(2) && stderr(&o).contains("`./nope.toml`: there is no such file"), "{}", stderr(&o));
    let o = mdlc(&["trace", "examples/nao/kick.xml", "--param", "kick_kp=1e999"], None);
    assert!(o.status.code() == Some(2) && stderr(&o).contains("`1e999` is too large"), "{}", stderr(&o));
    // A Unicode minus on the command line is the minus it stands for.
    let o = mdlc(&["trace", "examples/nao/kick.xml", "--param", "kick_hip=\u{2212}5"], None);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = mdlc(&["trace", "examples/t1/wave.xml", "--duration", "0.04"], None);
    assert!(stderr(&o).contains(": 3 ticks, 0.04 s"), "{}", stderr(&o));
}

#[test]
fn the_step_script_of_the_language_reference_converges_in_trace() {
    let o = mdlc(&["trace", "examples/nao/bend_stretch.step"], None);
    let (out, err) = (String::from_utf8_lossy(&o.stdout), stderr(&o));
    assert!(o.status.success() && !err.contains("timed out"), "{err}");
    assert!(out.starts_with("joint") && out.lines().next().unwrap().contains("target rate (°/s)"), "{out}");
    // The example in docs/language.md is the shipped file's sequence.
    let doc = std::fs::read_to_string(crate::support::root().join("docs/language.md")).unwrap();
    let file = std::fs::read_to_string(crate::support::root().join("examples/nao/bend_stretch.step")).unwrap();
    let bend = file.lines().find(|l| l.starts_with("j6 30")).unwrap();
    assert!(doc.contains(bend), "docs/language.md shows `{bend}`");
}

#[test]
fn a_space_file_or_xml_read_as_a_step_script_is_not_a_behavior() {
    for args in [&["check", "examples/nao/pfs_forward_walk.space.toml"][..], &["check", "--lang", "step", "examples/nao/kick.xml"][..]] {
        let o = mdlc(args, None);
        let err = stderr(&o);
        assert!(o.status.code() == Some(1) && err.contains("mdl::syntax::not_a_behavior"), "{args:?}: {err}");
    }
    // A step script of comments only is still a behavior that moves nothing: a warning.
    let o = mdlc(&["check", "-"], Some(b"# nothing yet\n"));
    assert!(o.status.code() == Some(0) && stderr(&o).contains("empty_behavior"), "{}", stderr(&o));
}
