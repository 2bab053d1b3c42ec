//! docs/tutorial.md, run: every file it writes and every command it shows, in order, in an empty
//! directory, each command's output (standard error, then standard output) held to the one the
//! tutorial shows. Text must match exactly; numbers exactly for what runs offline, within 15 %
//! (or 0.05) for what a physics server measures; process ids, ports, CPU and cycle times, late
//! cycles, how long the ball was followed and the lines of a search (whose path follows what it
//! measures) are compared as text only. A command whose shown output has a miette error (`×`) must fail, every other succeed.
//!
//! `MDLC_BLESS_TUTORIAL=1` writes the outputs of this run into the tutorial instead.

use crate::support::{one_server_at_a_time, root, simspark, Scratch};
use std::path::Path;
use std::process::Command;

/// What the tutorial does, in order.
enum Step {
    /// ```` ```xml NAME ````: the file written whole.
    File { name: String, text: String },
    /// ```` ```xml NAME:LINE ````: that line of the file replaced.
    Edit { name: String, line: usize, text: String },
    /// A `$ mdlc ...` line of a ```` ```console ```` block and the output shown under it; `at`
    /// is the index of its line in the document.
    Run { command: String, shown: Vec<String>, at: usize },
}

fn steps(doc: &str) -> Vec<Step> {
    let lines: Vec<&str> = doc.lines().collect();
    let mut steps = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let Some(info) = lines[i].strip_prefix("```").filter(|s| !s.is_empty()) else {
            i += 1;
            continue;
        };
        let end = (i + 1..lines.len()).find(|&k| lines[k] == "```").unwrap_or_else(|| panic!("line {}: the block does not end", i + 1));
        let body = &lines[i + 1..end];
        let mut words = info.split_whitespace();
        match (words.next(), words.next()) {
            (Some("console"), None) => {
                for (k, l) in body.iter().enumerate() {
                    if let Some(command) = l.strip_prefix("$ ") {
                        let shown = body[k + 1..].iter().take_while(|l| !l.starts_with("$ ")).map(|l| l.to_string()).collect();
                        steps.push(Step::Run { command: command.to_string(), shown, at: i + 1 + k });
                    }
                }
            }
            (Some(_), Some(target)) => {
                let text = body.iter().map(|l| format!("{l}\n")).collect();
                match target.split_once(':') {
                    Some((name, line)) => steps.push(Step::Edit { name: name.into(), line: line.parse().expect("NAME:LINE"), text }),
                    None => steps.push(Step::File { name: target.into(), text }),
                }
            }
            _ => {}
        }
        i = end + 1;
    }
    steps
}

/// Runs `command` (`mdlc ARGS`, no quoting) in `dir`: its exit status and standard error then
/// standard output, by line.
fn run(command: &str, dir: &Path) -> (i32, Vec<String>) {
    let mut words = command.split_whitespace();
    assert_eq!(words.next(), Some("mdlc"), "`{command}`: the tutorial runs mdlc only");
    let out = Command::new(env!("CARGO_BIN_EXE_mdlc")).args(words).current_dir(dir).env_remove("NO_COLOR").output().expect("mdlc starts");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stderr), String::from_utf8_lossy(&out.stdout));
    (out.status.code().unwrap_or(-1), text.lines().map(|l| l.trim_end().to_string()).collect())
}

/// A line's text with every number replaced by `#`, and its numbers.
fn split(line: &str) -> (String, Vec<f64>) {
    let (mut text, mut numbers) = (String::new(), Vec::new());
    let b = line.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let sign = b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit) && (i == 0 || !b[i - 1].is_ascii_alphanumeric());
        if b[i].is_ascii_digit() || sign {
            let (start, mut point) = (i, false);
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || (!point && b[i] == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit))) {
                point |= b[i] == b'.';
                i += 1;
            }
            numbers.push(line[start..i].parse().expect("a number"));
            text.push('#');
        } else {
            let c = line[i..].chars().next().expect("a char");
            text.push(c);
            i += c.len_utf8();
        }
    }
    (text, numbers)
}

/// Whether a line's numbers vary from run to run by nature (how long the ball was followed is
/// checked in steps of 0.2 s, against SimSpark's monitor frames, which come in bursts).
fn varies(line: &str, command: &str) -> bool {
    command.starts_with("mdlc optimize") || ["pid ", "µs", "CPU ", "late ", "followed "].iter().any(|w| line.contains(w))
}

/// Why `got` is not the output the tutorial shows for `command`, if it is not.
fn differs(command: &str, shown: &[String], got: &[String]) -> Option<String> {
    if shown.len() != got.len() {
        return Some(format!("{} lines shown, {} printed", shown.len(), got.len()));
    }
    let offline = !["mdlc run", "mdlc eval", "mdlc optimize"].iter().any(|c| command.starts_with(c));
    for (s, g) in shown.iter().zip(got) {
        let ((st, sn), (gt, gn)) = (split(s), split(g));
        if st != gt {
            return Some(format!("`{s}` shown, `{g}` printed"));
        }
        if varies(s, command) {
            continue;
        }
        for (a, b) in sn.iter().zip(&gn) {
            let close = if offline { a == b } else { (a - b).abs() <= (0.15 * a.abs()).max(0.05) };
            if !close {
                return Some(format!("{a} shown, {b} printed, in `{g}`"));
            }
        }
    }
    None
}

#[test]
fn every_command_of_the_tutorial_prints_what_the_tutorial_shows() {
    let path = root().join("docs/tutorial.md");
    let doc = std::fs::read_to_string(&path).expect("docs/tutorial.md");
    let steps = steps(&doc);
    assert!(steps.iter().filter(|s| matches!(s, Step::Run { .. })).count() >= 10, "the tutorial runs its commands");
    if doc.contains("--server simspark") {
        simspark();
    }
    let _one = one_server_at_a_time();
    let scratch = Scratch::new("tutorial");
    let dir = &scratch.0;
    let bless = std::env::var_os("MDLC_BLESS_TUTORIAL").is_some();
    let mut blessed: Vec<String> = doc.lines().map(str::to_string).collect();
    let mut failures = Vec::new();
    // Outputs written back from the last command, so that earlier lines keep their indices.
    let mut outputs: Vec<(usize, usize, Vec<String>)> = Vec::new();
    for step in &steps {
        match step {
            Step::File { name, text } => std::fs::write(dir.join(name), text).expect("write the tutorial's file"),
            Step::Edit { name, line, text } => {
                let old = std::fs::read_to_string(dir.join(name)).expect("the file the tutorial edits");
                let mut lines: Vec<String> = old.lines().map(|l| format!("{l}\n")).collect();
                assert!(*line >= 1 && *line <= lines.len(), "{name}:{line}: no such line");
                lines[line - 1] = text.clone();
                std::fs::write(dir.join(name), lines.concat()).expect("write the edit");
            }
            Step::Run { command, shown, at } => {
                let (status, got) = run(command, dir);
                eprintln!("$ {command}\n{}\n(exit {status})", got.join("\n"));
                let want_failure = shown.iter().any(|l| l.contains('×'));
                if (status != 0) != want_failure || status < 0 {
                    failures.push(format!("`{command}` exited {status}"));
                }
                if let Some(why) = differs(command, shown, &got) {
                    failures.push(format!("`{command}`: {why}"));
                }
                outputs.push((at + 1, shown.len(), got));
            }
        }
    }
    drop(scratch);
    if bless {
        for (from, n, got) in outputs.into_iter().rev() {
            blessed.splice(from..from + n, got);
        }
        std::fs::write(&path, blessed.join("\n") + "\n").expect("write docs/tutorial.md");
        return;
    }
    assert!(failures.is_empty(), "docs/tutorial.md is not what mdlc does (MDLC_BLESS_TUTORIAL=1 writes what it does):\n{}", failures.join("\n"));
}

#[test]
fn numbers_are_split_from_the_text_with_their_signs() {
    assert_eq!(split("moved -0.015 m left, RKnee at 0.98 s"), ("moved # m left, RKnee at # s".to_string(), vec![-0.015, 0.98]));
    assert_eq!(split("0.00–2.10 s"), ("#–# s".to_string(), vec![0.0, 2.1]));
    assert_eq!(split("on 127.0.0.1:38775").1, [127.0, 0.1, 38775.0]);
    assert!(differs("mdlc run x", &["went 2.28 m".into()], &["went 2.31 m".into()]).is_none());
    assert!(differs("mdlc run x", &["went 2.28 m".into()], &["went 3.28 m".into()]).is_some());
    assert!(differs("mdlc trace x", &["106 ticks".into()], &["107 ticks".into()]).is_some());
    assert!(differs("mdlc run x", &["started (pid 1)".into()], &["started (pid 99)".into()]).is_none());
}
