//! First contact with the front end, through the `mdlc` binary: what a new user's slips give
//! (an unknown element, an upper-case sequence, an empty or misnamed file, a `--param` out of
//! range, an unclosed slot) and how a step script's timeout is carried into the bytecode and
//! reported. Each case is an insta snapshot of the command, its exit status and its output.

use crate::support::*;

/// Runs `mdlc args` in the project root with `stdin`; the exit status, stdout and stderr.
fn run(args: &[&str], stdin: &[u8]) -> (Option<i32>, Vec<u8>, String) {
    let o = mdlc(args, Some(stdin));
    (o.status.code(), o.stdout, String::from_utf8_lossy(&o.stderr).into_owned())
}

/// A scratch folder of this test process, shown as `$TMP` in the snapshots (made only by the
/// test that writes into it, which removes it).
fn tmp() -> String {
    std::env::temp_dir().join(format!("mdlc-frontend-{}", std::process::id())).to_string_lossy().into_owned()
}

/// The command, its exit status and its output, as the snapshots show them.
fn shown(args: &[&str], stdin: &[u8]) -> String {
    let (code, out, err) = run(args, stdin);
    let out = String::from_utf8_lossy(&out);
    let text = format!("$ mdlc {}\nexit: {code:?}\n----- stdout\n{out}----- stderr\n{err}", args.join(" "));
    text.replace(&tmp(), "$TMP")
}

#[test]
fn a_misspelt_move_is_an_error_and_the_kick_does_not_build() {
    let out = format!("{}/kick.mdlb", tmp());
    insta::assert_snapshot!(shown(&["build", "tests/fixtures/slot/fail/unknown_element.xml", "-o", &out], b""));
    assert!(!std::path::Path::new(&out).exists());
}

#[test]
fn an_upper_case_sequence_is_a_comment_with_a_warning() {
    insta::assert_snapshot!(shown(&["check", "-"], b"j6 30 2 j7 30 2 g4\nJ8 -60 2 J9 -60 2 g4\nJ1 is the head joint\n"));
}

#[test]
fn an_empty_file_is_an_error_whatever_its_name() {
    let mut all = String::new();
    for (args, stdin) in [
        (&["check", "tests/fixtures/step/fail/empty_file.step"][..], &b""[..]),
        (&["check", "-"], b""),
        (&["check", "-"], b"\xef\xbb\xbf \n\t\n"),
        (&["trace", "-"], b"\n\n"),
    ] {
        all.push_str(&shown(args, stdin));
        all.push('\n');
    }
    insta::assert_snapshot!(all);
}

#[test]
fn a_step_script_named_xml_is_refused_unless_the_language_is_given() {
    let mut all = String::new();
    for args in [&["check", "tests/fixtures/xml/fail/not_xml.xml"][..], &["check", "--lang", "step", "tests/fixtures/xml/fail/not_xml.xml"]] {
        all.push_str(&shown(args, b""));
        all.push('\n');
    }
    // Standard input has no name: what it starts with decides.
    let script = std::fs::read(root().join("tests/fixtures/xml/fail/not_xml.xml")).unwrap();
    all.push_str(&shown(&["check", "-"], &script));
    insta::assert_snapshot!(all);
}

#[test]
fn a_param_outside_its_range_is_refused_before_any_analysis() {
    let mut all = String::new();
    // example1's ankles get warnings from the analysis: none of them may appear.
    let squat_and_example = ["check", "examples/t1/squat.xml", "examples/nao/example1.xml", "--robot", "t1", "--param", "depth=99"];
    for args in [
        &["check", "examples/t1/squat.xml", "--robot", "t1", "--param", "depth=99"][..],
        &squat_and_example,
        &["trace", "examples/t1/squat.xml", "--robot", "t1", "--param", "depth=-1"],
        &["build", "examples/t1/squat.xml", "--robot", "t1", "--param", "depth=21", "-o", &format!("{}/squat.mdlb", tmp())],
    ] {
        all.push_str(&shown(args, b""));
        all.push('\n');
    }
    insta::assert_snapshot!(all);
}

#[test]
fn a_slot_left_open_is_reported_where_it_was_opened() {
    insta::assert_snapshot!(shown(&["check", "tests/fixtures/xml/fail/unclosed_slot.xml"], b""));
}

/// A sequence that never converges (tolerance 0 on the trace's plant, which approaches a target
/// without reaching it) ends by the script's timeout, in the source and in its bytecode.
const TIMES_OUT: &[u8] = b"# mdlc: timeout(0.5)\nj8 -60 0 g2\nw3\nj8 -20 0 j9 -30 40 g4 N2\nj8 0 90\n";

/// The lines of `mdlc trace` about timeouts (its summary line is not this module's subject).
fn timeout_lines(args: &[&str], stdin: &[u8]) -> String {
    let (code, _, err) = run(args, stdin);
    let lines: Vec<&str> = err.lines().filter(|l| l.contains("timed out")).collect();
    format!("$ mdlc {}\nexit: {code:?}\n{}\n", args.join(" "), lines.join("\n"))
}

#[test]
fn trace_reports_each_sequence_that_ended_by_its_timeout() {
    let mut all = timeout_lines(&["trace", "-"], TIMES_OUT);
    all.push_str(&timeout_lines(&["trace", "--repeat", "2", "-"], TIMES_OUT));
    // Without the directive, the 2 s default.
    all.push_str(&timeout_lines(&["trace", "-"], b"j8 -60 0 g2\n"));
    // Converged sequences report nothing (60° to 2° at gain 8 takes about 0.43 s).
    all.push_str(&timeout_lines(&["trace", "-"], b"j8 -60 2 g8\nw3\n"));
    insta::assert_snapshot!(all);
}

#[test]
fn the_timeout_is_compiled_into_the_bytecode() {
    std::fs::create_dir_all(tmp()).unwrap();
    let path = format!("{}/times_out.mdlb", tmp());
    let (code, _, err) = run(&["build", "-", "-o", &path], TIMES_OUT);
    assert_eq!(code, Some(0), "{err}");
    let mdlb = std::fs::read(&path).unwrap();
    std::fs::remove_dir_all(tmp()).unwrap();
    assert_eq!(&mdlb[..6], [&b"MDLB"[..], &mdlc::bc::encode::VERSION.to_le_bytes()].concat());
    let (_, listing, _) = run(&["disasm", "-"], &mdlb);
    let phases: Vec<String> = String::from_utf8_lossy(&listing).lines().filter(|l| l.starts_with("phase")).map(String::from).collect();
    let mut all = format!("$ mdlc build - -o $TMP/times_out.mdlb; mdlc disasm - < $TMP/times_out.mdlb | grep ^phase\n{}\n", phases.join("\n"));
    all.push_str(&timeout_lines(&["trace", "-"], &mdlb));
    insta::assert_snapshot!(all);
}

#[test]
fn a_bad_timeout_is_an_error_at_its_value() {
    let mut all = String::new();
    for script in [&b"# mdlc: timeout(0)\nj8 0 2\n"[..], b"# mdlc: timeout(2000)\nj8 0 2\n", b"# mdlc: timeout()\nj8 0 2\n"] {
        all.push_str(&shown(&["check", "-"], script));
        all.push('\n');
    }
    all.push_str(&shown(
        &["check", "-"],
        b"<!-- mdlc: timeout(1) -->\n<behavior type=\"slot\"><slot delta=\"200\"><move id=\"8\" angle=\"-20\"/></slot></behavior>\n",
    ));
    insta::assert_snapshot!(all);
}
