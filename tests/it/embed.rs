//! The embeddings (bindings/, docs/embedding.md) built from this checkout and run: the Python
//! package's tests (bindings/python/tests), which hold its engine to `mdlc trace` on every
//! example, and examples/python/agent.py, a team's agent of its own, on a SimSpark that `mdlc
//! serve` started; the C library (bindings/c) through its API test, held to `mdlc trace` bit for
//! bit on every example, and examples/c/agent.c on a SimSpark.

use crate::support::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The project's Python (scripts/setup-python makes it, with NumPy).
fn python() -> PathBuf {
    root().join(".venv/bin/python")
}

/// The profile the tests were built with, and so the embeddings are (the library is shared).
fn profile() -> &'static str {
    if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    }
}

/// `cargo build -p PACKAGE` in the tests' profile, with `extra` arguments.
fn cargo_build(package: &str, extra: &[&str]) {
    let mut build = Command::new(env!("CARGO"));
    build.args(["build", "--locked", "-p", package]).args(extra).current_dir(root()).env("PYO3_PYTHON", python());
    if profile() == "release" {
        build.arg("--release");
    }
    assert!(build.status().expect("cargo runs").success(), "cargo build -p {package} failed");
}

/// Builds the extension module of bindings/python as maturin does, and lays the package out in
/// a fresh directory: what `pip install ./bindings/python` installs, from this checkout.
fn python_package() -> tempfile_dir::Dir {
    cargo_build("mdlc-python", &["--features", "pyo3/extension-module"]);
    let dir = tempfile_dir::Dir::new("mdlc-python");
    let package = dir.path().join("mdlc");
    std::fs::create_dir_all(&package).unwrap();
    for f in ["__init__.py", "__init__.pyi", "py.typed"] {
        std::fs::copy(root().join("bindings/python/python/mdlc").join(f), package.join(f)).unwrap();
    }
    let built = root().join("target").join(profile()).join("lib_mdlc.so");
    std::fs::copy(&built, package.join("_mdlc.abi3.so")).unwrap_or_else(|e| panic!("{}: {e}", built.display()));
    dir
}

/// Builds the C library and compiles `sources` against it with the documented command
/// (docs/embedding.md), into `dir`; the executable's path.
fn c_program(dir: &Path, name: &str, source: &str) -> PathBuf {
    let lib = root().join("target").join(profile());
    let exe = dir.join(name);
    let out = Command::new("cc")
        .args(["-O2", "-Wall", "-Wextra", "-Werror", "-Ibindings/c/include", source, "-L"])
        .arg(&lib)
        .arg("-lmdlc_c")
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .args(["-lm", "-o"])
        .arg(&exe)
        .current_dir(root())
        .output()
        .expect("cc runs");
    assert!(out.status.success(), "cc {source}: {}", String::from_utf8_lossy(&out.stderr));
    exe
}

fn c_library() {
    static BUILD: std::sync::Once = std::sync::Once::new();
    BUILD.call_once(|| cargo_build("mdlc-c", &[]));
}

fn run_python(package: &Path, args: &[&str]) -> std::process::Output {
    Command::new(python())
        .args(args)
        .current_dir(root())
        .env("PYTHONPATH", package)
        .env("MDLC_ROOT", root())
        .env("MDLC_EXE", env!("CARGO_BIN_EXE_mdlc"))
        .output()
        .expect("the project's Python runs (scripts/setup-python)")
}

#[test]
fn the_python_package_passes_its_tests_and_matches_trace_on_every_example() {
    let package = python_package();
    let out = run_python(package.path(), &["-m", "unittest", "-v", "bindings/python/tests/test_mdlc.py"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    // Every test ran (unittest prints `Ran N tests`).
    assert!(stderr.contains("Ran 5 tests") && stderr.contains("\nOK"), "{stderr}");
}

#[test]
fn the_c_library_passes_its_api_test() {
    c_library();
    let dir = tempfile_dir::Dir::new("mdlc-c-api");
    let api = c_program(dir.path(), "api", "bindings/c/tests/api.c");
    let out = Command::new(api).arg(root()).output().unwrap();
    assert!(out.status.success() && out.stdout == b"ok\n", "{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    // The header is the one cbindgen writes from the library's source (bindings/c/build.rs).
    let header = std::fs::read_to_string(root().join("bindings/c/include/mdlc.h")).unwrap();
    for f in ["mdlc_check", "mdlc_compile", "mdlc_compile_file", "mdlc_load", "mdlc_engine_new", "mdlc_engine_tick", "mdlc_last_error"] {
        assert!(header.contains(&format!("{f}(")), "mdlc.h declares {f}");
    }
}

#[test]
fn the_c_engine_gives_the_targets_of_trace_bit_for_bit_on_every_example() {
    c_library();
    let dir = tempfile_dir::Dir::new("mdlc-c-replay");
    let replay = c_program(dir.path(), "replay", "bindings/c/tests/replay.c");
    let examples: Vec<PathBuf> = files(&root().join("examples"), &["xml", "step"]);
    assert!(examples.len() > 20, "{examples:?}");
    for path in &examples {
        let trace = mdlc(&["trace", &path.to_string_lossy(), "--format", "json"], None);
        assert!(trace.status.success(), "{}", rel(path));
        let v: serde_json::Value = serde_json::from_slice(&trace.stdout).unwrap();
        let t = &v["trace"];
        let floats = |x: &serde_json::Value| x.as_array().unwrap().iter().map(|f| f.as_f64().unwrap()).collect::<Vec<f64>>();
        // The trace's own angles as the inputs, each written so that it reads back exactly.
        let mut input = String::new();
        for (time, angles) in t["time"].as_array().unwrap().iter().zip(t["actual"].as_array().unwrap()) {
            input.push_str(&format!("{:?}", time.as_f64().unwrap()));
            for a in floats(angles) {
                input.push_str(&format!(" {a:?}"));
            }
            input.push('\n');
        }
        let out = run_with_input(&replay, &[&path.to_string_lossy()], &input);
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), t["time"].as_array().unwrap().len(), "{}", rel(path));
        for (k, line) in lines.iter().enumerate() {
            let words: Vec<&str> = line.split(' ').collect();
            let n = words.len() / 3;
            let active: Vec<bool> = words[..n].iter().map(|w| *w == "1").collect();
            let targets: Vec<f64> = words[n..2 * n].iter().map(|w| w.parse().unwrap()).collect();
            let commands: Vec<f64> = words[2 * n..].iter().map(|w| w.parse().unwrap()).collect();
            let want_active: Vec<bool> = t["active"][k].as_array().unwrap().iter().map(|b| b.as_bool().unwrap()).collect();
            assert_eq!(active, want_active, "{} tick {k}", rel(path));
            // Bit for bit: compared as bits, so that -0 and 0 differ and NaN would fail.
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
            assert_eq!(bits(&targets), bits(&floats(&t["target"][k])), "{} tick {k}: targets", rel(path));
            assert_eq!(bits(&commands), bits(&floats(&t["command"][k])), "{} tick {k}: commands", rel(path));
        }
    }
}

/// Runs `exe` with `input` on its standard input; its standard output (it must succeed).
fn run_with_input(exe: &Path, args: &[&str], input: &str) -> String {
    use std::io::Write;
    let mut child = Command::new(exe)
        .args(args)
        .current_dir(root())
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let text = input.to_string();
    let writer = std::thread::spawn(move || stdin.write_all(text.as_bytes()));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    assert!(out.status.success(), "{}: {}", exe.display(), String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn the_c_agent_kicks_the_ball_on_a_server_mdlc_serve_started() {
    let _one = one_server_at_a_time();
    c_library();
    let dir = tempfile_dir::Dir::new("mdlc-c-agent");
    let agent = c_program(dir.path(), "agent", "examples/c/agent.c");
    let (mut serve, port, monitor) = serve_simspark();
    let out = Command::new(agent).args([&port, &monitor]).current_dir(root()).output().unwrap();
    // SAFETY: kill(2) on a child of this process that has not been reaped.
    unsafe { libc::kill(serve.id() as i32, libc::SIGINT) };
    assert_eq!(serve.wait().unwrap().code(), Some(0), "mdlc serve ended by Ctrl-C");
    kicked(&out);
}

/// An agent's output says it saw the ball 3 to 6 m away after the kick and stands.
fn kicked(out: &std::process::Output) {
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    // `ball seen D m away 4 s after the behavior ended`: the agent's own vision, from the robot
    // that kicked it; docs/behaviors.md measures this kick at 4.02 m on SimSpark.
    let seen: Option<f64> = stdout.split("ball seen ").nth(1).and_then(|r| r.split(' ').next()).and_then(|w| w.parse().ok());
    assert!(seen.is_some_and(|d| (3.0..6.0).contains(&d)), "{stdout}");
    assert!(stdout.contains("robot upright"), "{stdout}");
}

/// `mdlc serve simspark` started here; its line on standard output says where it listens.
fn serve_simspark() -> (std::process::Child, String, String) {
    simspark();
    let mut child = Command::new(env!("CARGO_BIN_EXE_mdlc"))
        .args(["serve", "simspark"])
        .current_dir(root())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::inherit())
        .spawn()
        .expect("mdlc serve starts");
    let mut line = String::new();
    std::io::BufRead::read_line(&mut std::io::BufReader::new(child.stdout.take().unwrap()), &mut line).unwrap();
    // `simspark (pid N, sync, as fast as it goes): agents HOST:PORT, monitors HOST:PORT`
    let port = |what: &str| line.split(what).nth(1).and_then(|r| r.split([',', '\n']).next()).map(|s| s.trim().to_string());
    match (port("agents "), port("monitors ")) {
        (Some(a), Some(m)) => (child, a, m),
        _ => {
            let _ = child.kill();
            panic!("mdlc serve said: {line:?}");
        }
    }
}

#[test]
fn the_python_agent_kicks_the_ball_on_a_server_mdlc_serve_started() {
    let _one = one_server_at_a_time();
    let package = python_package();
    let (mut serve, agent, monitor) = serve_simspark();
    let out = run_python(package.path(), &["examples/python/agent.py", "--agent", &agent, "--monitor", &monitor]);
    // Ctrl-C to the `mdlc serve` this test started, by its pid: it stops its server and exits 0.
    // SAFETY: kill(2) on a child of this process that has not been reaped.
    unsafe { libc::kill(serve.id() as i32, libc::SIGINT) };
    assert_eq!(serve.wait().unwrap().code(), Some(0), "mdlc serve ended by Ctrl-C");
    kicked(&out);
}

/// A directory removed when dropped.
mod tempfile_dir {
    use std::path::{Path, PathBuf};

    pub struct Dir(PathBuf);

    impl Dir {
        pub fn new(prefix: &str) -> Dir {
            let path = std::env::temp_dir().join(format!("{prefix}-{}-{:?}", std::process::id(), std::thread::current().id()));
            let _ = std::fs::remove_dir_all(&path);
            std::fs::create_dir_all(&path).unwrap();
            Dir(path)
        }

        pub fn path(&self) -> &Path {
            &self.0
        }
    }

    impl Drop for Dir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}
