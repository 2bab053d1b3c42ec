//! Lint levels on the command line and in files (`--allow`, `--warn`, `--deny`, `mdlc: allow(...)`),
//! and the FCP clamp idiom reported once per file: snapshots of what `mdlc` prints.

use crate::support::*;
use std::path::Path;
use std::process::Output;

/// `mdlc ARGS` in the corpus folder: files are named relative to it in the snapshots.
fn in_corpus(args: &[&str]) -> Output {
    mdlc_in(&corpus(), args, None)
}

fn corpus_files() -> Vec<String> {
    let all: Vec<String> = files(&corpus(), &["xml"]).iter().map(|p| p.strip_prefix(corpus()).unwrap().to_string_lossy().replace('\\', "/")).collect();
    assert_eq!(all.len(), 19, "the corpus has 19 files");
    all
}

/// Exit status and standard error (standard output only when there is some).
fn shown(o: &Output) -> String {
    let mut s = format!("status: {:?}\n----- stderr\n{}", o.status.code(), String::from_utf8_lossy(&o.stderr));
    if !o.stdout.is_empty() {
        s.push_str(&format!("----- stdout\n{}", String::from_utf8_lossy(&o.stdout)));
    }
    s
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Two constant targets past the range of the left leg pitch (-25..100°), as the get-ups have.
const CLAMPING: &[u8] = br#"<behavior description="Get up" auto_head="0">
    <slot delta="0.3">
        <move id="6" angle="265"/>
        <move id="7" angle="130"/>
    </slot>
</behavior>
"#;

fn with_directive(directive: &str) -> Vec<u8> {
    let mut v = format!("<!-- mdlc: {directive} -->\n").into_bytes();
    v.extend_from_slice(CLAMPING);
    v
}

#[test]
fn the_corpus_prints_one_clamp_warning_per_file() {
    let mut args = vec!["check"];
    let names = corpus_files();
    args.extend(names.iter().map(String::as_str));
    let o = in_corpus(&args);
    assert_eq!(o.status.code(), Some(0));
    insta::assert_snapshot!(shown(&o));
}

#[test]
fn verbose_lists_every_clamped_target_and_so_does_warn_of_the_code() {
    let o = in_corpus(&["check", "--verbose", "r2/Get_Up_Back.xml"]);
    assert_eq!(o.status.code(), Some(0));
    insta::assert_snapshot!(shown(&o));
    for args in [["check", "--warn", "joint_limit_clamped", "r2/Get_Up_Back.xml"], ["check", "--warn", "mdl::check::joint_limit_clamped", "r2/Get_Up_Back.xml"]]
    {
        assert_eq!(stderr(&in_corpus(&args)), stderr(&o), "{args:?}");
    }
}

#[test]
fn a_few_clamped_targets_are_all_labelled_in_the_one_warning() {
    insta::assert_snapshot!(shown(&mdlc(&["check", "-"], Some(CLAMPING))));
}

#[test]
fn allow_hides_a_code_on_the_command_line() {
    let mut args = vec!["check", "--allow", "joint_limit_clamped"];
    let names = corpus_files();
    args.extend(names.iter().map(String::as_str));
    insta::assert_snapshot!(shown(&in_corpus(&args)), @r"
    status: Some(0)
    ----- stderr
    checked 19 files: 0 errors, 0 warnings
    ");
}

#[test]
fn deny_warnings_makes_warnings_errors_and_the_old_flag_still_works() {
    let o = mdlc(&["check", "--deny", "warnings", "-"], Some(CLAMPING));
    assert_eq!(o.status.code(), Some(1));
    insta::assert_snapshot!(shown(&o));
    assert_eq!(shown(&mdlc(&["check", "--deny-warnings", "-"], Some(CLAMPING))), shown(&o));
    // The allowed code stays allowed: `--deny warnings` only turns the warnings left into errors.
    insta::assert_snapshot!(shown(&mdlc(&["check", "--deny", "warnings", "--allow", "joint_limit_clamped", "-"], Some(CLAMPING))), @r"
    status: Some(0)
    ----- stderr
    checked 1 file: 0 errors, 0 warnings
    ");
}

#[test]
fn denied_warnings_are_errors_in_json_too() {
    let o = mdlc(&["check", "--format", "json", "--deny", "joint_limit_clamped", "-"], Some(CLAMPING));
    assert_eq!(o.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    insta::assert_snapshot!(serde_json::to_string_pretty(&v).unwrap(), @r#"
    {
      "code": "mdl::check::joint_limit_clamped",
      "column": 29,
      "end": 100,
      "file": "<stdin>",
      "help": "the runtime clips targets to their joint's range, as the FCP get-ups rely on; `--verbose` lists each target, `mdlc: allow(joint_limit_clamped)` in the file hides this\na warning made an error by `--deny joint_limit_clamped`",
      "labels": [
        {
          "column": 29,
          "end": 100,
          "line": 3,
          "message": "`LThigh2`: 265° clamped to 100°",
          "primary": true,
          "start": 97
        },
        {
          "column": 29,
          "end": 135,
          "line": 4,
          "message": "`RThigh2`: 130° clamped to 100°",
          "primary": false,
          "start": 132
        }
      ],
      "line": 3,
      "message": "2 targets will be clamped to their joint's range (on `LThigh2`, `RThigh2`)",
      "severity": "error",
      "start": 97
    }
    "#);
}

#[test]
fn bad_codes_on_the_command_line_are_usage_errors() {
    let cases: [&[&str]; 4] = [
        &["check", "--allow", "joint_limit_clampd", "-"],
        &["check", "--deny", "warning", "-"],
        &["check", "--allow", "mdl::check::joint_limit", "-"],
        &["check", "--allow", "joint_limit_clamped", "--deny", "mdl::check::joint_limit_clamped", "-"],
    ];
    let out: Vec<String> = cases.iter().map(|args| format!("$ mdlc {}\n{}", args.join(" "), shown(&mdlc(args, Some(CLAMPING))))).collect();
    insta::assert_snapshot!(out.join("\n"), @r"
    $ mdlc check --allow joint_limit_clampd -
    status: Some(2)
    ----- stderr
    error: --allow joint_limit_clampd: unknown diagnostic code `joint_limit_clampd`; did you mean `joint_limit_clamped`?

    $ mdlc check --deny warning -
    status: Some(2)
    ----- stderr
    error: --deny warning: unknown diagnostic code `warning`; did you mean `warnings`?

    $ mdlc check --allow mdl::check::joint_limit -
    status: Some(2)
    ----- stderr
    error: --allow mdl::check::joint_limit: `mdl::check::joint_limit` is an error: only warnings can be allowed; an error stays an error; fix what it reports

    $ mdlc check --allow joint_limit_clamped --deny mdl::check::joint_limit_clamped -
    status: Some(2)
    ----- stderr
    error: `mdl::check::joint_limit_clamped` is given both --allow and --deny: choose one
    ");
}

#[test]
fn the_file_overrides_the_command_line() {
    // The file allows what the command line denies ...
    let allowed = with_directive("allow(joint_limit_clamped)");
    insta::assert_snapshot!(shown(&mdlc(&["check", "--deny", "warnings", "-"], Some(&allowed))), @r"
    status: Some(0)
    ----- stderr
    checked 1 file: 0 errors, 0 warnings
    ");
    // ... and denies what it allows, pointing at where.
    let denied = with_directive("deny(joint_limit_clamped)");
    let o = mdlc(&["check", "--allow", "joint_limit_clamped", "-"], Some(&denied));
    assert_eq!(o.status.code(), Some(1));
    insta::assert_snapshot!("the_file_denies_what_the_command_line_allows", shown(&o));
}

#[test]
fn levels_apply_to_every_subcommand_that_reads_a_behavior() {
    let out = std::env::temp_dir().join(format!("mdlc-lints-{}.mdlb", std::process::id()));
    let out = out.to_string_lossy().into_owned();
    let cases: [&[&str]; 5] = [
        &["build", "--deny", "joint_limit_clamped", "-", "-o", &out],
        &["disasm", "--deny", "warnings", "-"],
        &["trace", "--deny", "warnings", "-"],
        &["run", "--robot", "nao", "--server", "127.0.0.1:9", "--deny", "warnings", "-"],
        &["disasm", "--allow", "joint_limit_clamped", "-"],
    ];
    let mut shown_all = Vec::new();
    for args in cases {
        let o = mdlc(args, Some(CLAMPING));
        let err = stderr(&o);
        // The header line of the diagnostic: its severity and message.
        let header = err.lines().find(|l| l.contains('×') || l.contains('⚠')).unwrap_or("(no diagnostic)");
        shown_all.push(format!("$ mdlc {} ...\nstatus: {:?}\n{}", args[..3].join(" "), o.status.code(), header.trim()));
    }
    assert!(!Path::new(&out).exists(), "a denied warning stops the build before writing");
    insta::assert_snapshot!(shown_all.join("\n"), @r"
    $ mdlc build --deny joint_limit_clamped ...
    status: Some(1)
    × 2 targets will be clamped to their joint's range (on `LThigh2`, `RThigh2`)
    $ mdlc disasm --deny warnings ...
    status: Some(1)
    × 2 targets will be clamped to their joint's range (on `LThigh2`, `RThigh2`)
    $ mdlc trace --deny warnings ...
    status: Some(1)
    × 2 targets will be clamped to their joint's range (on `LThigh2`, `RThigh2`)
    $ mdlc run --robot nao ...
    status: Some(1)
    × 2 targets will be clamped to their joint's range (on `LThigh2`, `RThigh2`)
    $ mdlc disasm --allow joint_limit_clamped ...
    status: Some(0)
    (no diagnostic)
    ");
}

#[test]
fn a_step_script_sets_levels_in_a_comment_line() {
    // Every move commented out: `empty_behavior`, a warning the file makes an error.
    let src = b"# mdlc: deny(warnings)\n# j8 -60 2 j9 -60 2 g4\n";
    let o = mdlc(&["check", "-"], Some(src));
    assert_eq!(o.status.code(), Some(1));
    insta::assert_snapshot!(shown(&o), @r"
    status: Some(1)
    ----- stderr
    mdl::check::empty_behavior

      × this behavior moves no joint
       ╭─[<stdin>:1:1]
     1 │ # mdlc: deny(warnings)
       · ▲            ────┬───
       · │                ╰── denied here
       · ╰── nothing to run
     2 │ # j8 -60 2 j9 -60 2 g4
       ╰────
      help: a warning made an error by `deny` in this file
      = explain: mdlc explain mdl::check::empty_behavior
    checked 1 file: 1 error, 0 warnings
    ");
}
