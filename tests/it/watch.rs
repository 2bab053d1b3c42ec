//! `mdlc check FILE --watch`: the binary watching a file while it is saved as editors save it
//! (written in place, or written to a temporary file renamed over it), each save checked again
//! within a second and once.

use crate::support::Scratch;
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant};

const FIXED: &str = "# mdlc: robot(nao)\nj8 -60 2 j9 -60 2 g5\n";
const BROKEN: &str = "# mdlc: robot(nao)\nj8 -600 2 j9 -60 2 g5\n";
const CLEAN: &str = "checked 1 file: 0 errors, 0 warnings";
const ONE_ERROR: &str = "checked 1 file: 1 error, 0 warnings";
/// The longest a re-check may take from a save to its result (the acceptance bound).
const WITHIN: Duration = Duration::from_secs(1);

/// A watching `mdlc`, killed (by its own handle) and reaped when dropped, whatever the test did;
/// its standard error read line by line, each line with when it came.
struct Watching {
    child: Child,
    lines: Receiver<(Instant, String)>,
    seen: Vec<String>,
}

impl Watching {
    fn start(dir: &Path, args: &[&str]) -> Watching {
        let mut child = Command::new(env!("CARGO_BIN_EXE_mdlc"))
            .args(args)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("mdlc starts");
        let stderr = child.stderr.take().expect("stderr is piped");
        let (send, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines() {
                let Ok(line) = line else { break };
                if send.send((Instant::now(), line)).is_err() {
                    break;
                }
            }
        });
        Watching { child, lines, seen: Vec::new() }
    }

    /// Reads standard error until the line `wanted`, at most until `deadline`; when it came.
    fn until(&mut self, wanted: &str, deadline: Instant) -> Instant {
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok((at, line)) => {
                    let found = line == wanted;
                    self.seen.push(line);
                    if found {
                        return at;
                    }
                }
                Err(_) => panic!("no `{wanted}` in time; standard error so far:\n{}", self.seen.join("\n")),
            }
        }
    }

    /// The `[watch] ... changed` headers seen so far.
    fn reruns(&self) -> usize {
        self.seen.iter().filter(|l| l.starts_with("[watch] ") && l.contains(" changed: ")).count()
    }
}

impl Drop for Watching {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// How an editor saves a file.
#[derive(Clone, Copy, Debug)]
enum Save {
    /// Truncated and written.
    InPlace,
    /// A temporary file written beside it and renamed over it.
    RenamedOver,
}

impl Save {
    fn save(self, file: &Path, text: &str) {
        match self {
            Save::InPlace => std::fs::write(file, text).unwrap(),
            Save::RenamedOver => {
                let temp = file.with_extension("step.tmp");
                std::fs::write(&temp, text).unwrap();
                std::fs::rename(&temp, file).unwrap();
            }
        }
    }
}

#[test]
fn check_watch_checks_each_save_again_within_a_second_whether_written_in_place_or_renamed_over() {
    let dir = Scratch::new("watch-saves");
    let file = dir.0.join("bend.step");
    std::fs::write(&file, BROKEN).unwrap();
    let mut mdlc = Watching::start(&dir.0, &["check", "bend.step", "--watch", "--color", "never"]);
    // The first check, before any save (a debug build starting on a busy machine: generous).
    mdlc.until(ONE_ERROR, Instant::now() + Duration::from_secs(30));
    assert!(mdlc.seen.iter().any(|l| l.contains("target -600° is outside the range of `LKnee`")), "{:?}", mdlc.seen);
    mdlc.until("[watch] waiting for bend.step to change (Ctrl-C stops)", Instant::now() + WITHIN);

    // Fixed in place, broken by a rename over it (a new file), fixed in place again (the new file
    // is watched too).
    let saves = [(Save::InPlace, FIXED, CLEAN), (Save::RenamedOver, BROKEN, ONE_ERROR), (Save::InPlace, FIXED, CLEAN)];
    for (k, (how, text, result)) in saves.into_iter().enumerate() {
        let saved = Instant::now();
        how.save(&file, text);
        let checked = mdlc.until(result, saved + WITHIN);
        eprintln!("check --watch: save {} ({how:?}), checked again in {:.0} ms", k + 1, (checked - saved).as_secs_f64() * 1e3);
        assert_eq!(mdlc.reruns(), k + 1, "one save, one re-check: {:?}", mdlc.seen);
        let last = mdlc.seen.iter().rposition(|l| l.starts_with("[watch] ")).unwrap();
        assert_eq!(mdlc.seen[last], "[watch] bend.step changed: checking again (Ctrl-C stops)");
        let diagnosed = mdlc.seen[last..].iter().any(|l| l.contains("target -600° is outside the range of `LKnee`"));
        assert_eq!(diagnosed, text == BROKEN, "the new file's result: {:?}", &mdlc.seen[last..]);
    }
    // Nothing more comes of the last save.
    std::thread::sleep(Duration::from_millis(300));
    mdlc.seen.extend(mdlc.lines.try_iter().map(|(_, line)| line));
    assert_eq!(mdlc.reruns(), 3, "one save, one re-check: {:?}", mdlc.seen);
}

#[test]
fn ctrl_c_ends_a_watch_with_status_130() {
    let dir = Scratch::new("watch-ctrl-c");
    std::fs::write(dir.0.join("bend.step"), FIXED).unwrap();
    let mut mdlc = Watching::start(&dir.0, &["check", "bend.step", "--watch"]);
    mdlc.until("[watch] waiting for bend.step to change (Ctrl-C stops)", Instant::now() + Duration::from_secs(30));
    let pid = libc::pid_t::try_from(mdlc.child.id()).unwrap();
    // SAFETY: kill(2) on the pid of the child this test started and has not reaped.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
    let end = Instant::now() + Duration::from_secs(10);
    let status = loop {
        if let Some(status) = mdlc.child.try_wait().unwrap() {
            break status;
        }
        assert!(Instant::now() < end, "mdlc still watching 10 s after Ctrl-C");
        std::thread::sleep(Duration::from_millis(10));
    };
    assert_eq!(status.code(), Some(mdlc::server::EXIT_INTERRUPTED));
}
