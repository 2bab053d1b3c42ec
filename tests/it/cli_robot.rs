//! The `mdlc` binary on first contact: the robot a behavior names, `check DIR`, `--color`
//! everywhere, JSON for unreadable files and robots, `mdlc explain`, and every `--help`.

use crate::support::*;
use std::process::Output;

/// Exit status, standard output and standard error, as one snapshot.
fn shown(o: &Output) -> String {
    format!("status: {:?}\n----- stdout\n{}----- stderr\n{}", o.status.code(), String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// A fresh directory under the system's temporary one, removed by the caller.
fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("mdlc-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The T1's standing posture without `robot="t1"`: the NAO, the default, has none of its joints.
const T1_UNDECLARED: &[u8] = br#"<behavior name="Stand" type="slot">
  <slot name="posture" delta="1000">
    <move id="Waist" angle="0" />
    <move id="LHipPitch" angle="-11.5" />
    <move id="RHipPitch" angle="-11.5" />
  </slot>
</behavior>
"#;

#[test]
fn every_example_checks_clean_for_the_robot_it_names_with_no_flag() {
    for path in files(&root().join("examples"), &["xml", "step"]) {
        let o = mdlc(&["check", "--color", "never", &rel(&path)], None);
        assert_eq!(o.status.code(), Some(0), "{}", shown(&o));
    }
    insta::assert_snapshot!(shown(&mdlc(&["check", "examples/t1/stand.xml"], None)));
}

#[test]
fn every_example_builds_with_no_flag_for_its_robot() {
    let dir = temp_dir("build-examples");
    let mut out = String::new();
    for path in files(&root().join("examples"), &["xml", "step"]) {
        let target = dir.join(path.with_extension("mdlb").file_name().unwrap());
        let o = mdlc(&["build", &rel(&path), "-o", target.to_str().unwrap()], None);
        assert_eq!(o.status.code(), Some(0), "{}", shown(&o));
        // The warnings some examples expect are snapshotted by examples.rs; here, what was built.
        let err = String::from_utf8_lossy(&o.stderr).replace(dir.to_str().unwrap(), "[tmp]");
        assert!(!err.contains("  × "), "{}: no errors\n{err}", rel(&path));
        out.push_str(&format!("{}: {}\n", rel(&path), err.lines().last().unwrap()));
    }
    std::fs::remove_dir_all(&dir).unwrap();
    insta::assert_snapshot!(out);
}

#[test]
fn joints_of_another_robot_say_which_robot_once_per_file() {
    insta::assert_snapshot!(shown(&mdlc(&["check", "--color", "never", "-"], Some(T1_UNDECLARED))));
}

#[test]
fn a_step_script_names_its_robot_with_a_directive() {
    // T1 ids: j10 is the waist, j20 the right knee (0 to 134°); on the NAO j20 is the left
    // elbow (-90 to 1°), so without the directive the file is checked for the NAO and fails.
    let body = "j10 20 2 j20 60 2 g4\n";
    let declared = format!("# mdlc: robot(t1)\n{body}");
    let with = mdlc(&["check", "-"], Some(declared.as_bytes()));
    let without = mdlc(&["check", "-"], Some(body.as_bytes()));
    insta::assert_snapshot!(format!("===== with the directive\n{}===== without\n{}", shown(&with), shown(&without)));
}

#[test]
fn a_robot_flag_that_disagrees_with_the_file_is_a_warning_naming_both() {
    let declared = String::from_utf8_lossy(T1_UNDECLARED).replace("type=\"slot\"", "type=\"slot\" robot=\"t1\"");
    insta::assert_snapshot!(shown(&mdlc(&["check", "--color", "never", "--robot", "nao", "-"], Some(declared.as_bytes()))));
}

#[test]
fn an_unknown_robot_in_the_file_is_an_error_with_a_suggestion() {
    let src = b"<behavior name=\"Nod\" type=\"slot\" robot=\"T-1\">\n  <slot delta=\"500\"><move id=\"Head2\" angle=\"20\"/></slot>\n</behavior>\n";
    insta::assert_snapshot!(shown(&mdlc(&["check", "-"], Some(src))));
    let src = b"# mdlc: robot(asimo)\nj8 -60 2 g4\n";
    insta::assert_snapshot!(shown(&mdlc(&["check", "-"], Some(src))));
}

#[test]
fn the_fcp_dialect_names_its_robot_on_its_root_too() {
    // FCP id 22 is a toe, which only the NAO of type 4 has.
    let body = "auto_head=\"0\">\n  <slot delta=\"0.5\"><move id=\"22\" angle=\"10\"/></slot>\n</behavior>\n";
    let with = mdlc(&["check", "--color", "never", "-"], Some(format!("<behavior description=\"Toe\" robot=\"nao4\" {body}").as_bytes()));
    let without = mdlc(&["check", "--color", "never", "-"], Some(format!("<behavior description=\"Toe\" {body}").as_bytes()));
    insta::assert_snapshot!(format!("===== robot=\"nao4\"\n{}===== no robot\n{}", shown(&with), shown(&without)));
}

#[test]
fn trace_and_disasm_use_the_robot_a_bytecode_file_was_built_for() {
    let dir = temp_dir("mdlb-robot");
    let mdlb = dir.join("stand.mdlb");
    let mdlb = mdlb.to_str().unwrap();
    assert!(mdlc(&["build", "examples/t1/stand.xml", "-o", mdlb], None).status.success());
    let redact = |o: Output| shown(&o).replace(mdlb, "[tmp]/stand.mdlb");
    let disasm = mdlc(&["disasm", mdlb], None);
    assert_eq!(disasm.status.code(), Some(0));
    let listing = String::from_utf8_lossy(&disasm.stdout).lines().next().unwrap().to_string();
    let mut out = format!("disasm, first line: {listing}\n");
    for args in [&["trace", mdlb][..], &["trace", mdlb, "--robot", "t1"], &["trace", mdlb, "--robot", "nao"], &["disasm", mdlb, "--robot", "k1"]] {
        out.push_str(&format!("===== mdlc {}\n{}", args.join(" ").replace(mdlb, "[tmp]/stand.mdlb"), redact(mdlc(args, None))));
    }
    std::fs::remove_dir_all(&dir).unwrap();
    insta::assert_snapshot!(out);
}

#[test]
fn check_of_a_directory_checks_its_behavior_files_sorted_and_counts_them() {
    let dir = temp_dir("check-dir");
    std::fs::create_dir_all(dir.join("b/deeper")).unwrap();
    std::fs::write(dir.join("a.xml"), T1_UNDECLARED).unwrap();
    std::fs::write(dir.join("b/deeper/c.step"), "# mdlc: robot(nao)\nj8 -60 2 g4\n").unwrap();
    std::fs::write(dir.join("b/bad.step"), "j99 1 1 g4\n").unwrap();
    std::fs::write(dir.join("notes.txt"), "not a behavior").unwrap();
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    let human = mdlc_in(&dir, &["check", "--color", "never", "."], None);
    let json = mdlc_in(&dir, &["check", "--format", "json", "."], None);
    let files: Vec<String> = String::from_utf8_lossy(&json.stdout)
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            format!("{} {}", v["file"].as_str().unwrap(), v["code"].as_str().unwrap())
        })
        .collect();
    let empty = mdlc_in(&dir, &["check", "empty"], None);
    std::fs::remove_dir_all(&dir).unwrap();
    insta::assert_snapshot!(format!("{}\n===== json: file and code\n{}\n===== empty\n{}", shown(&human), files.join("\n"), shown(&empty)));
}

#[test]
fn every_command_that_prints_diagnostics_takes_color() {
    // A T1 file (whose server mdlc starts, so `run` gets as far as the diagnostics) with an
    // error: the T1 has no joint 99.
    let bad = b"# mdlc: robot(t1)\nj99 30 2 g4\n";
    let mut out = String::new();
    for cmd in ["check", "build", "disasm", "trace", "run"] {
        // `build` of standard input needs -o; nothing is written, as the file has an error.
        let args = |color: &'static str| if cmd == "build" { vec![cmd, "--color", color, "-", "-o", "x.mdlb"] } else { vec![cmd, "--color", color, "-"] };
        let never = mdlc(&args("never"), Some(bad));
        let always = mdlc(&args("always"), Some(bad));
        assert_eq!(always.status.code(), Some(1), "{cmd}: {}", shown(&always));
        assert!(String::from_utf8_lossy(&always.stderr).contains('\u{1b}'), "{cmd}: --color always colors");
        out.push_str(&format!("===== mdlc {cmd} --color never -\n{}", shown(&never)));
    }
    assert!(!root().join("x.mdlb").exists());
    insta::assert_snapshot!(out);
}

#[test]
fn an_unreadable_file_is_a_json_record_like_a_diagnostic() {
    let o = mdlc(&["check", "--format", "json", "no/such/file.xml", "examples/nao/kick.xml"], None);
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout).lines().map(|l| serde_json::from_str(l).expect("JSON")).collect();
    let pretty: Vec<String> = lines.iter().map(|v| serde_json::to_string_pretty(v).unwrap()).collect();
    insta::assert_snapshot!(format!("status: {:?}\n{}\n----- stderr\n{}", o.status.code(), pretty.join("\n"), String::from_utf8_lossy(&o.stderr)));
}

#[test]
fn robot_tables_are_aligned_and_say_what_dash_means() {
    for name in ["nao", "t1"] {
        let o = mdlc(&["robot", name], None);
        assert_eq!(o.status.code(), Some(0));
        insta::assert_snapshot!(format!("robot_{name}"), String::from_utf8_lossy(&o.stdout));
    }
}

#[test]
fn robot_json_is_one_object_with_every_joint_and_sensor() {
    let o = mdlc(&["robot", "t1", "--format", "json"], None);
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(text.lines().count(), 1, "one line");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["joints"].as_array().unwrap().len(), 23);
    insta::assert_snapshot!(serde_json::to_string_pretty(&v).unwrap());
}

#[test]
fn explain_prints_the_entry_of_a_code_given_whole_short_or_by_its_last_part() {
    let whole = mdlc(&["explain", "mdl::check::joint_limit"], None);
    assert_eq!(whole.status.code(), Some(0));
    for short in ["check::joint_limit", "joint_limit", "`mdl::check::joint_limit`"] {
        assert_eq!(mdlc(&["explain", short], None).stdout, whole.stdout, "{short}");
    }
    insta::assert_snapshot!(shown(&whole));
    insta::assert_snapshot!(shown(&mdlc(&["explain", "io::unreadable"], None)));
}

#[test]
fn explain_of_an_unknown_code_exits_two_with_a_suggestion() {
    let mut out = String::new();
    for code in ["joint_limt", "mdl::check::jointlimit", "frobnicate"] {
        out.push_str(&format!("===== mdlc explain {code}\n{}", shown(&mdlc(&["explain", code], None))));
    }
    insta::assert_snapshot!(out);
}

#[test]
fn every_subcommand_has_its_own_help() {
    for cmd in ["check", "build", "mirror", "disasm", "trace", "run", "eval", "optimize", "compare", "server", "robot", "explain", "view"] {
        let o = mdlc(&[cmd, "--help"], None);
        assert_eq!(o.status.code(), Some(0));
        let help = String::from_utf8(o.stdout).unwrap();
        assert!(!help.contains("for run") && !help.contains("for check"), "{cmd}: help written for another command");
        insta::assert_snapshot!(format!("help_{cmd}"), help);
    }
    insta::assert_snapshot!("help", String::from_utf8(mdlc(&["--help"], None).stdout).unwrap());
}

#[test]
fn the_custom_robot_of_docs_robots_md_loads_and_checks_a_behavior_for_it() {
    let doc = std::fs::read_to_string(root().join("docs/robots.md")).unwrap();
    let file = std::fs::read_to_string(root().join("tests/fixtures/robots/arm.toml")).unwrap();
    assert!(doc.contains(file.trim_end()), "docs/robots.md shows tests/fixtures/robots/arm.toml as it is");
    let o = mdlc(&["robot", "tests/fixtures/robots/arm.toml"], None);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && out.contains("Shoulder") && out.contains("gyro.x"), "{out}{}", String::from_utf8_lossy(&o.stderr));
    // A behavior names the file's robot by the name it gives.
    let step = b"# mdlc: robot(arm)\nj0 45 2 j1 90 2 g4\n";
    let o = mdlc(&["check", "--robot", "tests/fixtures/robots/arm.toml", "-"], Some(step));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Without --robot, `arm` is not a built-in robot.
    let o = mdlc(&["check", "-"], Some(step));
    assert!(o.status.code() == Some(1) && String::from_utf8_lossy(&o.stderr).contains("unknown_robot"));
}
