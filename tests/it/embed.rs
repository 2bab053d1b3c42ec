//! The embeddings (bindings/, docs/embedding.md) built from this checkout and run: the Python
//! package's tests (bindings/python/tests), which hold its engine to `mdlc trace` on every
//! example, and examples/python/agent.py, a team's agent of its own, on a SimSpark that `mdlc
//! serve` started.

use crate::support::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The project's Python (scripts/setup-python makes it, with NumPy).
fn python() -> PathBuf {
    root().join(".venv/bin/python")
}

/// Builds the extension module of bindings/python as maturin does, and lays the package out in
/// a fresh directory: what `pip install ./bindings/python` installs, from this checkout.
fn python_package() -> tempfile_dir::Dir {
    let profile = if cfg!(debug_assertions) { "debug" } else { "release" };
    let mut build = Command::new(env!("CARGO"));
    build.args(["build", "--locked", "-p", "mdlc-python", "--features", "pyo3/extension-module"]).current_dir(root()).env("PYO3_PYTHON", python());
    if profile == "release" {
        build.arg("--release");
    }
    let status = build.status().expect("cargo runs");
    assert!(status.success(), "cargo build -p mdlc-python failed");
    let dir = tempfile_dir::Dir::new("mdlc-python");
    let package = dir.path().join("mdlc");
    std::fs::create_dir_all(&package).unwrap();
    for f in ["__init__.py", "__init__.pyi", "py.typed"] {
        std::fs::copy(root().join("bindings/python/python/mdlc").join(f), package.join(f)).unwrap();
    }
    let built = root().join("target").join(profile).join("lib_mdlc.so");
    std::fs::copy(&built, package.join("_mdlc.abi3.so")).unwrap_or_else(|e| panic!("{}: {e}", built.display()));
    dir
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
    let status = serve.wait().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(status.code(), Some(0), "mdlc serve ended by Ctrl-C");
    // `ball seen D m away 4 s after the behavior ended`: the agent's own vision, from the robot
    // that kicked it; docs/behaviors.md measures this kick at 4.02 m on SimSpark.
    let seen: Option<f64> = stdout.split("ball seen ").nth(1).and_then(|r| r.split(' ').next()).and_then(|w| w.parse().ok());
    assert!(seen.is_some_and(|d| (3.0..6.0).contains(&d)), "{stdout}");
    assert!(stdout.contains("robot upright"), "{stdout}");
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
