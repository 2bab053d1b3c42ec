//! Shared helpers: locating files, checking them, rendering diagnostics as the snapshots show them.

use mdlc::diag::{self, Diag, RenderOptions};
use mdlc::driver::{self, Checked, Options};
use mdlc::ir::Motion;
use mdlc::robot::Robot;
use std::path::{Path, PathBuf};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `mdlc ARGS` run in `dir` with `stdin` on its standard input (none: no input), NO_COLOR unset.
/// A run that ends before reading its input (a usage error) closes the pipe; that is not a
/// failure of the test.
pub fn mdlc_in(dir: &Path, args: &[&str], stdin: Option<&[u8]>) -> std::process::Output {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_mdlc"));
    cmd.args(args).current_dir(dir).env_remove("NO_COLOR");
    cmd.stdin(if stdin.is_some() { Stdio::piped() } else { Stdio::null() }).stdout(Stdio::piped()).stderr(Stdio::piped());
    let mut child = cmd.spawn().expect("mdlc runs");
    if let Some(input) = stdin {
        match child.stdin.take().expect("stdin is piped").write_all(input) {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => panic!("cannot write mdlc's input: {e}"),
            _ => {}
        }
    }
    child.wait_with_output().expect("mdlc ends")
}

/// `mdlc ARGS` in the project root, `stdin` on its standard input, as a CLI snapshot shows it:
/// the command, its exit status, standard output and standard error.
pub fn shown(args: &[&str], stdin: Option<&[u8]>) -> String {
    let o = mdlc(args, stdin);
    format!(
        "$ mdlc {}\nexit: {:?}\n----- stdout\n{}----- stderr\n{}",
        args.join(" "),
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// `mdlc ARGS` in the project root.
pub fn mdlc(args: &[&str], stdin: Option<&[u8]>) -> std::process::Output {
    mdlc_in(&root(), args, stdin)
}

/// The FCPCodebase slot behaviors (tests/data/fcpcodebase, with their provenance and licence).
pub fn corpus() -> PathBuf {
    root().join("tests/data/fcpcodebase")
}

/// The recorded server sessions (tests/data/recordings).
pub fn recordings() -> PathBuf {
    root().join("tests/data/recordings")
}

/// Every file below `dir` whose name ends with one of `exts`, sorted.
pub fn files(dir: &Path, exts: &[&str]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else { continue };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if exts.iter().any(|x| p.extension().is_some_and(|e| e == *x)) {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

pub fn nao() -> Robot {
    Robot::builtin("nao").expect("the NAO is built in")
}

/// The NAO as SimSpark runs it (its second server; the default is rcssservermj).
pub fn nao_on_simspark() -> Robot {
    nao().on(mdlc::robot::Protocol::Simspark).expect("the NAO runs on SimSpark")
}

/// Checks a file as `mdlc check` does, which gives the driver the file's name.
pub fn check_file(path: &Path, robot: &Robot, opts: &Options) -> Checked {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    driver::check(&bytes, robot, &opts.for_file(&path.to_string_lossy()))
}

/// `severity code` of each diagnostic, sorted.
pub fn codes(diags: &[Diag]) -> Vec<String> {
    let mut v: Vec<String> = diags.iter().map(|d| format!("{} {}", d.severity, d.code)).collect();
    v.sort();
    v
}

/// Diagnostics as the snapshots show them: unicode, no color, 80 columns.
pub fn render(name: &str, src: &str, diags: &[Diag]) -> String {
    diag::render_human(name, src, diags, RenderOptions { color: false, unicode: true, width: 80 })
}

/// A path relative to the project root, with `/` separators, for messages and snapshot names.
pub fn rel(path: &Path) -> String {
    let p = path.strip_prefix(root()).unwrap_or(path);
    p.to_string_lossy().replace('\\', "/")
}

/// The expectation header of a fixture or example: the first line holding `expect:`, e.g.
/// `<!-- expect: error mdl::check::joint_limit, warning mdl::check::speed_limit -->` or
/// `# expect: nothing`. Optional `robot: NAME` after a `;`.
pub struct Expect {
    pub codes: Vec<String>,
    pub robot: Option<String>,
}

pub fn expectation(src: &str) -> Option<Expect> {
    let line = src.lines().find(|l| l.contains("expect:"))?;
    let body = line.split_once("expect:")?.1;
    let body = body.trim().trim_end_matches("-->").trim();
    let (list, rest) = body.split_once(';').unwrap_or((body, ""));
    let robot = rest.trim().strip_prefix("robot:").map(|r| r.trim().to_string());
    let mut codes: Vec<String> = if list.trim() == "nothing" {
        Vec::new()
    } else {
        list.split(',').map(|c| c.split_whitespace().collect::<Vec<_>>().join(" ")).filter(|c| !c.is_empty()).collect()
    };
    codes.sort();
    Some(Expect { codes, robot })
}

/// The robot a behavior file is written for: its header's `robot:` (a built-in name, or a robot
/// file of tests/fixtures/robots/ by its path from the project root), else the NAO type 4 for
/// the corpus's `r4/` folder (whose files use the toe joints), else the one the file names (as
/// mdlc chooses without --robot).
pub fn robot_for(path: &Path) -> Robot {
    let src = std::fs::read_to_string(path).unwrap_or_default();
    let name = match expectation(&src).and_then(|e| e.robot) {
        Some(r) => r,
        None if path.to_string_lossy().contains("/r4/") => "nao4".to_string(),
        None => driver::check_for(src.as_bytes(), None, &Options::default()).1.name.clone(),
    };
    named_robot(&name)
}

/// A robot a fixture's header names: a built-in name, or a robot file by its path from the
/// project root (`tests/fixtures/robots/no_mirror.toml`).
pub fn named_robot(name: &str) -> Robot {
    if name.ends_with(".toml") {
        return Robot::load(&root().join(name)).unwrap_or_else(|e| panic!("{e}"));
    }
    Robot::builtin(name).unwrap_or_else(|| panic!("no built-in robot `{name}`"))
}

/// The project's Python environment (`.venv`: the server, the XSD validator), made or completed
/// by scripts/setup-python once per test run (as `.ci/run` and the first `mdlc run` do; it does
/// nothing when everything is installed), so `cargo test` works on a fresh machine. Fails, never
/// skips, when that is impossible.
pub fn python_env() -> PathBuf {
    static SETUP: std::sync::Once = std::sync::Once::new();
    SETUP.call_once(|| {
        let out = std::process::Command::new("bash").arg(root().join("scripts/setup-python")).output().expect("bash runs scripts/setup-python");
        assert!(out.status.success(), "scripts/setup-python failed ({}): {}", out.status, String::from_utf8_lossy(&out.stderr));
    });
    root().join(".venv")
}

/// The rcssservermj executable, from the project's Python environment (`python_env`) unless
/// MDLC_RCSSSERVERMJ names another.
pub fn server_executable() -> PathBuf {
    python_env();
    mdlc::server::locate_executable().unwrap_or_else(|e| panic!("{e}"))
}

/// SimSpark, built from third_party/simspark by scripts/setup-simspark once per machine (as
/// `.ci/run` does first; it does nothing when the build is there), so that `cargo test` works on
/// a fresh machine. Fails, never skips, when that is impossible. The real-SimSpark tests run one
/// server at a time, as the rcssservermj ones do ([`one_server_at_a_time`]).
pub fn simspark() -> mdlc::server::simspark::Install {
    static SETUP: std::sync::Once = std::sync::Once::new();
    SETUP.call_once(|| {
        let out = std::process::Command::new("bash").arg(root().join("scripts/setup-simspark")).output().expect("bash runs scripts/setup-simspark");
        assert!(
            out.status.success(),
            "scripts/setup-simspark failed ({}): {}{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    });
    mdlc::server::simspark::locate().unwrap_or_else(|looked| panic!("scripts/setup-simspark ran, but no SimSpark at {looked:?}"))
}

/// Every example and every corpus file.
pub fn behavior_files() -> Vec<PathBuf> {
    let mut paths = files(&root().join("examples"), &["xml", "step"]);
    paths.extend(files(&corpus(), &["xml"]));
    assert!(paths.len() >= 26, "7 examples and 19 corpus files, found {}", paths.len());
    paths
}

/// A behavior file, lowered for its robot.
pub struct Behavior {
    pub name: String,
    pub robot: Robot,
    pub motion: Motion,
}

/// Every example and corpus file, lowered (each must check without errors).
pub fn behaviors() -> Vec<Behavior> {
    behavior_files()
        .into_iter()
        .map(|path| {
            let robot = robot_for(&path);
            let checked = check_file(&path, &robot, &Options::default());
            assert!(!checked.diags.iter().any(|d| d.is_error()), "{}:\n{}", path.display(), render(&rel(&path), &checked.src, &checked.diags));
            let motion = checked.motion.expect("a motion");
            Behavior { name: rel(&path), robot, motion }
        })
        .collect()
}

/// Deterministic pseudo-random numbers (splitmix64), without a dependency.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// True once in `n` draws on average.
    pub fn one_in(&mut self, n: u64) -> bool {
        self.next() % n == 0
    }

    /// Uniform in 0..n.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    pub fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len())]
    }
}

/// The real-server tests (run.rs, server.rs) run one at a time: each server takes about a core,
/// the machine has two, and a server starting beside another one starts slowly.
pub fn one_server_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static REAL_SERVER: std::sync::Mutex<()> = std::sync::Mutex::new(());
    REAL_SERVER.lock().unwrap_or_else(|e| e.into_inner())
}

/// An independent S-expression reader for the tests: a tree of owned strings, built with nothing
/// from mdlc::net.

#[derive(Debug)]
pub enum Tree {
    Atom(String),
    List(Vec<Tree>),
}

pub fn tree(text: &str) -> Vec<Tree> {
    let spaced = text.replace('(', " ( ").replace(')', " ) ");
    let mut stack: Vec<Vec<Tree>> = vec![Vec::new()];
    for tok in spaced.split_whitespace() {
        match tok {
            "(" => stack.push(Vec::new()),
            ")" => {
                let list = stack.pop().expect("balanced");
                stack.last_mut().expect("balanced").push(Tree::List(list));
            }
            a => stack.last_mut().expect("balanced").push(Tree::Atom(a.to_string())),
        }
    }
    assert_eq!(stack.len(), 1, "the recording is balanced");
    stack.pop().unwrap()
}

impl Tree {
    pub fn items(&self) -> &[Tree] {
        match self {
            Tree::List(v) => v,
            Tree::Atom(_) => &[],
        }
    }
    pub fn atom(&self) -> &str {
        match self {
            Tree::Atom(a) => a,
            Tree::List(_) => panic!("not an atom: {self:?}"),
        }
    }
    pub fn head(&self) -> &str {
        match self.items().first() {
            Some(Tree::Atom(a)) => a,
            _ => "",
        }
    }
    /// The numbers of the sub-list tagged `tag`.
    pub fn sub(&self, tag: &str) -> Option<Vec<f64>> {
        self.items().iter().find(|t| t.head() == tag).map(|t| t.items()[1..].iter().map(|a| a.atom().parse().unwrap()).collect())
    }
    pub fn sub_atom(&self, tag: &str) -> Option<&str> {
        self.items().iter().find(|t| t.head() == tag).map(|t| t.items()[1].atom())
    }
    /// The `i`-th item, an atom (`(TCH n lf val 154)`: item 4 is `154`).
    pub fn atom_at(&self, i: usize) -> &str {
        self.items().get(i).unwrap_or_else(|| panic!("no item {i} in {self:?}")).atom()
    }
    /// The sub-list tagged `tag`: `(n hj1)` in `(HJ (n hj1)(ax 0.0))`.
    pub fn get(&self, tag: &str) -> &Tree {
        self.items().iter().find(|t| t.head() == tag).unwrap_or_else(|| panic!("no ({tag} …) in {self:?}"))
    }
    /// The items after the head, as numbers.
    pub fn nums(&self) -> Vec<f64> {
        self.items()[1..].iter().map(|a| a.atom().parse().unwrap_or_else(|_| panic!("not a number: {a:?}"))).collect()
    }
}

/// Sends one length-prefixed frame (both servers' framing).
pub fn send_frame(sock: &mut std::net::TcpStream, payload: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    assert!(!payload.is_empty(), "a zero-length frame desyncs the servers");
    let mut frame = (payload.len() as u32).to_be_bytes().to_vec();
    frame.extend_from_slice(payload);
    sock.write_all(&frame)
}

/// Reads one length-prefixed frame; `None` when the connection ends.
pub fn read_frame(sock: &mut std::net::TcpStream) -> Option<Vec<u8>> {
    use std::io::Read;
    let mut len = [0u8; 4];
    sock.read_exact(&mut len).ok()?;
    let mut body = vec![0u8; u32::from_be_bytes(len) as usize];
    sock.read_exact(&mut body).ok()?;
    Some(body)
}

/// The standing posture of rcssservermj.md §10.1, in degrees, by T1 effector.
pub fn t1_standing_angle(effector: &str) -> f64 {
    match effector {
        "lle1" | "rle1" | "lle5" | "rle5" => -11.5,
        "lle4" | "rle4" => 22.9,
        "lae1" | "rae1" => 11.5,
        "lae2" => -77.0,
        "rae2" => 77.0,
        "lae4" => -28.6,
        "rae4" => 28.6,
        _ => 0.0,
    }
}

/// A scratch directory of this test process (`NAME` says whose), removed when dropped.
pub struct Scratch(pub PathBuf);

impl Scratch {
    pub fn new(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("mdlc-test-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
