//! A managed local rcssservermj (the MuJoCo soccer server, PyPI package `rcsssmj` 0.2.1) for
//! `mdlc run`: start it on free loopback ports in a scratch directory, wait until it can take an
//! agent, stop it by its pid. Protocol and operational facts: docs/protocols/rcssservermj.md
//! (§1 install and readiness, §6 modes, §7 what crashes it); what this module's tests measured:
//! docs/servers.md, "rcssservermj, as measured".
//!
//! # Finding the server
//!
//! [`locate_executable`] looks, in this order, at:
//! 1. the environment variable `MDLC_RCSSSERVERMJ` (a path to the `rcssservermj` executable;
//!    when it is set, nothing else is tried);
//! 2. `.venv/bin/rcssservermj` in the current directory and each of its ancestors (the project's
//!    virtual environment, made by `scripts/setup-python` in the repository root);
//! 3. `.venv/bin/rcssservermj` in the source tree this crate was built from.
//!
//! # Lifecycle
//!
//! [`ManagedServer::start`] picks two free loopback ports (agent `--aport`, monitor `--mport`),
//! creates a private scratch directory (the server writes `console.log` and `MUJOCO_LOG.TXT` into
//! its working directory), spawns `rcssservermj --no-render --host 127.0.0.1 --aport A --mport M`
//! plus the [`Pacing`] flags with stdout and stderr captured to `stdout.log` and `stderr.log`
//! there, and returns once stderr shows the readiness line `Running a parallel simulation update
//! loop.` and a further settle delay (0.3 s by default) has passed: an agent that becomes ready
//! before the first simulation step crashes the server (rcssservermj.md §7). If the server exits
//! first, or is not ready within the timeout, the error carries the tail of its logs. A port
//! taken between choosing it and the server binding it is retried with new ports.
//!
//! [`ManagedServer::stop`] (and `Drop`) sends SIGINT to the server's pid, which shuts it down
//! cleanly, waits a bounded time, then SIGKILLs it, and removes the scratch directory. Only the
//! process this value spawned is ever signalled, and only while it has not been reaped, so its
//! pid cannot have been reused.
//!
//! The server runs in its own process group, so a Ctrl-C at the terminal reaches only mdlc, which
//! can then stop the robot and the server in order (see [`install_interrupt_handler`]). On Linux
//! the server is also told to die (SIGKILL) when the thread that started it ends, so a killed
//! mdlc leaves no server behind: start the server from the thread that outlives it (the main
//! thread for `mdlc run`).

use std::fmt;
use std::fs::{self, File};
use std::io::{self, Read, Seek, SeekFrom};
use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4, TcpListener};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::thread;
use std::time::{Duration, Instant};

/// The environment variable that overrides where the `rcssservermj` executable is.
pub const EXECUTABLE_ENV: &str = "MDLC_RCSSSERVERMJ";

/// The executable's place relative to the repository root, made by `scripts/setup-python`.
pub const VENV_EXECUTABLE: &str = ".venv/bin/rcssservermj";

/// The stderr line the simulation thread prints when its loop runs (`--sequential` prints
/// `sequential` instead of `parallel`; both end so).
pub const READY_LINE: &str = "simulation update loop.";

/// How the server paces its cycles (rcssservermj.md §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pacing {
    /// `--no-realtime --sync`: as fast as possible, each 20 ms cycle waits for one message from
    /// every agent (5 s timeout, then the agent is dropped).
    Fast,
    /// `--realtime`: cycles paced to 20 ms of wall time, asynchronous (never waits for agents).
    RealTime,
}

impl Pacing {
    fn flags(self) -> &'static [&'static str] {
        match self {
            Pacing::Fast => &["--no-realtime", "--sync"],
            Pacing::RealTime => &["--realtime"],
        }
    }
}

/// How to start a [`ManagedServer`].
#[derive(Clone, Debug)]
pub struct ServerOptions {
    /// The `rcssservermj` executable; `None` uses [`locate_executable`].
    pub executable: Option<PathBuf>,
    pub pacing: Pacing,
    /// The longest wait for the readiness line after the spawn.
    pub ready_timeout: Duration,
    /// The wait after the readiness line before an agent may connect (rcssservermj.md §1: about
    /// 0.3 s).
    pub settle: Duration,
    /// How long [`ManagedServer::stop`] waits after SIGINT before it sends SIGKILL.
    pub stop_timeout: Duration,
    /// Keep the scratch directory (logs) after the server stops, for debugging.
    pub keep_workdir: bool,
}

impl Default for ServerOptions {
    fn default() -> ServerOptions {
        ServerOptions {
            executable: None,
            pacing: Pacing::Fast,
            ready_timeout: Duration::from_secs(30),
            settle: Duration::from_millis(300),
            stop_timeout: Duration::from_secs(5),
            keep_workdir: false,
        }
    }
}

/// Why the server could not be started, or what happened to it.
#[derive(Debug)]
pub enum ServerError {
    /// No executable was found; `looked` lists the paths tried.
    NotInstalled { looked: Vec<PathBuf> },
    /// An operating-system call failed.
    Io { what: String, source: io::Error },
    /// The server process ended: before it was ready (`while_starting`) or later.
    Exited { status: ExitStatus, while_starting: bool, log_tail: String },
    /// The readiness line did not appear within the timeout (the server was then stopped).
    NotReady { waited: Duration, log_tail: String },
}

impl fmt::Display for ServerError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ServerError::NotInstalled { looked } => {
                write!(
                    f,
                    "rcssservermj is not installed: run `scripts/setup-python` in the repository root, or set {EXECUTABLE_ENV} to the executable (looked at"
                )?;
                for (i, p) in looked.iter().enumerate() {
                    write!(f, "{} `{}`", if i == 0 { "" } else { "," }, p.display())?;
                }
                write!(f, ")")
            }
            ServerError::Io { what, source } => write!(f, "{what}: {source}"),
            ServerError::Exited { status, while_starting, log_tail } => {
                let when = if *while_starting { " before it was ready" } else { "" };
                write!(f, "rcssservermj exited{when} ({status})")?;
                write_tail(f, log_tail)
            }
            ServerError::NotReady { waited, log_tail } => {
                write!(f, "rcssservermj was not ready after {:.1} s (no `{READY_LINE}` line); stopped it", waited.as_secs_f64())?;
                write_tail(f, log_tail)
            }
        }
    }
}

fn write_tail(f: &mut fmt::Formatter<'_>, tail: &str) -> fmt::Result {
    if tail.trim().is_empty() {
        write!(f, "; its log is empty")
    } else {
        write!(f, "; the end of its log:\n{}", tail.trim_end())
    }
}

impl std::error::Error for ServerError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ServerError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

fn io_err(what: impl Into<String>) -> impl FnOnce(io::Error) -> ServerError {
    let what = what.into();
    move |source| ServerError::Io { what, source }
}

/// Finds the `rcssservermj` executable (the order is in the module docs).
pub fn locate_executable() -> Result<PathBuf, ServerError> {
    if let Some(path) = std::env::var_os(EXECUTABLE_ENV) {
        let path = PathBuf::from(path);
        return if is_executable(&path) { Ok(path) } else { Err(ServerError::NotInstalled { looked: vec![path] }) };
    }
    let mut looked = Vec::new();
    if let Ok(cwd) = std::env::current_dir() {
        for dir in cwd.ancestors() {
            looked.push(dir.join(VENV_EXECUTABLE));
        }
    }
    looked.push(Path::new(env!("CARGO_MANIFEST_DIR")).join(VENV_EXECUTABLE));
    looked.dedup();
    match looked.iter().find(|p| is_executable(p)) {
        Some(found) => Ok(found.clone()),
        None => Err(ServerError::NotInstalled { looked }),
    }
}

fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    fs::metadata(path).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

/// A running rcssservermj that this process started; stopped when dropped.
#[derive(Debug)]
pub struct ManagedServer {
    child: Child,
    /// Set once the child has been reaped: its pid must not be signalled after that.
    status: Option<ExitStatus>,
    agent: SocketAddr,
    monitor: SocketAddr,
    workdir: PathBuf,
    keep_workdir: bool,
    stop_timeout: Duration,
    started: Instant,
}

/// How many times a start is tried when the chosen ports were taken meanwhile.
const PORT_ATTEMPTS: usize = 3;

impl ManagedServer {
    /// Starts a server and waits until an agent may connect (module docs).
    pub fn start(opts: &ServerOptions) -> Result<ManagedServer, ServerError> {
        let exe = match &opts.executable {
            Some(p) => p.clone(),
            None => locate_executable()?,
        };
        let mut attempt = 1;
        loop {
            match ManagedServer::start_once(&exe, opts) {
                Err(ServerError::Exited { log_tail, .. }) if attempt < PORT_ATTEMPTS && log_tail.contains("Address already in use") => {
                    attempt += 1;
                }
                other => return other,
            }
        }
    }

    fn start_once(exe: &Path, opts: &ServerOptions) -> Result<ManagedServer, ServerError> {
        let (aport, mport) = free_port_pair()?;
        let workdir = make_workdir()?;
        let spawned = spawn(exe, opts.pacing, aport, mport, &workdir);
        let child = match spawned {
            Ok(child) => child,
            Err(e) => {
                let _ = fs::remove_dir_all(&workdir);
                return Err(e);
            }
        };
        let loopback = |port| SocketAddr::V4(SocketAddrV4::new(Ipv4Addr::LOCALHOST, port));
        let mut server = ManagedServer {
            child,
            status: None,
            agent: loopback(aport),
            monitor: loopback(mport),
            workdir,
            keep_workdir: opts.keep_workdir,
            stop_timeout: opts.stop_timeout,
            started: Instant::now(),
        };
        // On an error `server` is dropped, which stops it and removes the directory.
        server.wait_ready(opts.ready_timeout)?;
        thread::sleep(opts.settle);
        server.check_running()?;
        Ok(server)
    }

    fn wait_ready(&mut self, timeout: Duration) -> Result<(), ServerError> {
        let stderr_path = self.workdir.join("stderr.log");
        let mut seen = Vec::new();
        let mut offset = 0u64;
        loop {
            // Read what was appended since the last look.
            if let Ok(mut f) = File::open(&stderr_path) {
                if f.seek(SeekFrom::Start(offset)).is_ok() {
                    let n = f.read_to_end(&mut seen).unwrap_or(0);
                    offset += n as u64;
                }
            }
            if String::from_utf8_lossy(&seen).lines().any(|l| l.trim_end().ends_with(READY_LINE)) {
                return Ok(());
            }
            if let Some(status) = self.try_reap()? {
                return Err(ServerError::Exited { status, while_starting: true, log_tail: self.log_tail(20) });
            }
            if self.started.elapsed() >= timeout {
                let log_tail = self.log_tail(20);
                return Err(ServerError::NotReady { waited: self.started.elapsed(), log_tail });
            }
            thread::sleep(Duration::from_millis(20));
        }
    }

    /// Where agents connect (TCP, 127.0.0.1).
    pub fn agent_addr(&self) -> SocketAddr {
        self.agent
    }

    /// The monitor / trainer port (rcssservermj.md §11). A monitor that connects must keep
    /// reading, or the simulation stalls.
    pub fn monitor_addr(&self) -> SocketAddr {
        self.monitor
    }

    /// The server's process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The scratch directory: the server's working directory, with `stdout.log`, `stderr.log`,
    /// `console.log` (DEBUG level) and `MUJOCO_LOG.TXT`. Removed by [`ManagedServer::stop`]
    /// unless [`ServerOptions::keep_workdir`].
    pub fn workdir(&self) -> &Path {
        &self.workdir
    }

    /// The last `lines` lines of the server's stderr and stdout, for error messages.
    pub fn log_tail(&self, lines: usize) -> String {
        let mut out = String::new();
        for name in ["stderr.log", "stdout.log"] {
            let text = fs::read(self.workdir.join(name)).unwrap_or_default();
            let text = String::from_utf8_lossy(&text);
            let all: Vec<&str> = text.lines().collect();
            for line in &all[all.len().saturating_sub(lines)..] {
                out.push_str(line);
                out.push('\n');
            }
        }
        out
    }

    /// `Ok` while the server runs; the exit (with its log tail) once it has ended. The run loop
    /// calls this when the agent connection breaks, to tell a server crash from a network error.
    pub fn check_running(&mut self) -> Result<(), ServerError> {
        match self.try_reap()? {
            None => Ok(()),
            Some(status) => Err(ServerError::Exited { status, while_starting: false, log_tail: self.log_tail(20) }),
        }
    }

    fn try_reap(&mut self) -> Result<Option<ExitStatus>, ServerError> {
        if self.status.is_none() {
            self.status = self.child.try_wait().map_err(io_err("cannot wait for rcssservermj"))?;
        }
        Ok(self.status)
    }

    /// Stops the server: SIGINT to its pid, up to `stop_timeout` for it to exit, then SIGKILL;
    /// then removes the scratch directory. Returns how it ended (a clean SIGINT shutdown exits
    /// with status 0). Calling it again returns the same status.
    pub fn stop(&mut self) -> Result<ExitStatus, ServerError> {
        let status = self.stop_process()?;
        if !self.keep_workdir && self.workdir.exists() {
            fs::remove_dir_all(&self.workdir).map_err(io_err(format!("cannot remove `{}`", self.workdir.display())))?;
        }
        Ok(status)
    }

    fn stop_process(&mut self) -> Result<ExitStatus, ServerError> {
        if let Some(status) = self.try_reap()? {
            return Ok(status);
        }
        // Not reaped, so the pid is still our child's.
        let pid = libc::pid_t::try_from(self.child.id())
            .map_err(|_| ServerError::Io { what: "rcssservermj's pid is out of range".into(), source: io::Error::from(io::ErrorKind::InvalidData) })?;
        // SAFETY: kill(2) with a valid signal number has no memory-safety preconditions.
        unsafe { libc::kill(pid, libc::SIGINT) };
        let deadline = Instant::now() + self.stop_timeout;
        while Instant::now() < deadline {
            if let Some(status) = self.try_reap()? {
                return Ok(status);
            }
            thread::sleep(Duration::from_millis(20));
        }
        self.child.kill().map_err(io_err("cannot kill rcssservermj"))?;
        let status = self.child.wait().map_err(io_err("cannot wait for rcssservermj"))?;
        self.status = Some(status);
        Ok(status)
    }
}

impl Drop for ManagedServer {
    fn drop(&mut self) {
        let _ = self.stop();
    }
}

/// Two distinct free TCP ports on 127.0.0.1, found by binding port 0 twice (both held at once).
fn free_port_pair() -> Result<(u16, u16), ServerError> {
    let bind = || TcpListener::bind((Ipv4Addr::LOCALHOST, 0)).map_err(io_err("cannot bind a loopback port"));
    let a = bind()?;
    let m = bind()?;
    let port = |l: &TcpListener| l.local_addr().map(|a| a.port()).map_err(io_err("cannot read a bound port"));
    Ok((port(&a)?, port(&m)?))
}

/// A private directory under the system temp directory, removed when dropped: where mdlc writes
/// a built-in robot model for a server it did not start (`Server::init_model`).
#[derive(Debug)]
pub struct Scratch(PathBuf);

impl Scratch {
    pub fn new() -> Result<Scratch, ServerError> {
        make_workdir().map(Scratch)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

/// A new private directory under the system temp directory.
fn make_workdir() -> Result<PathBuf, ServerError> {
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    let base = std::env::temp_dir();
    loop {
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.subsec_nanos());
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = base.join(format!("mdlc-rcssservermj-{}-{n}-{nanos:08x}", std::process::id()));
        match fs::create_dir(&dir) {
            Ok(()) => return Ok(dir),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(io_err(format!("cannot create a directory in `{}`", base.display()))(e)),
        }
    }
}

fn spawn(exe: &Path, pacing: Pacing, aport: u16, mport: u16, dir: &Path) -> Result<Child, ServerError> {
    let log = |name: &str| File::create(dir.join(name)).map_err(io_err(format!("cannot create `{}`", dir.join(name).display())));
    let mut cmd = Command::new(exe);
    cmd.arg("--no-render")
        .args(pacing.flags())
        .args(["--host", "127.0.0.1", "--aport", &aport.to_string(), "--mport", &mport.to_string()])
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(log("stdout.log")?)
        .stderr(log("stderr.log")?)
        .process_group(0);
    #[cfg(target_os = "linux")]
    {
        let parent = std::process::id();
        // SAFETY: the closure runs in the forked child before exec and calls only prctl(2) and
        // getppid(2), which are async-signal-safe; it allocates nothing.
        unsafe {
            cmd.pre_exec(move || {
                if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL as libc::c_ulong, 0, 0, 0) != 0 {
                    return Err(io::Error::last_os_error());
                }
                // The parent may have died before the prctl took effect.
                if libc::getppid() as u32 != parent {
                    return Err(io::Error::from(io::ErrorKind::BrokenPipe));
                }
                Ok(())
            });
        }
    }
    cmd.spawn().map_err(io_err(format!("cannot start `{}`", exe.display())))
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_sigint(_: libc::c_int) {
    if INTERRUPTED.swap(true, Ordering::SeqCst) {
        // A second Ctrl-C: leave now. The server dies with us (parent-death signal).
        // SAFETY: _exit(2) is async-signal-safe.
        unsafe { libc::_exit(130) };
    }
}

/// Installs a SIGINT (Ctrl-C) handler for `mdlc run`: the first SIGINT only sets a flag, which
/// the run loop polls with [`interrupted`] once per cycle to stop the robot, then the server
/// ([`ManagedServer::stop`]), and exit; a second SIGINT exits at once with status 130. Without
/// the handler, Ctrl-C kills mdlc at once (and, on Linux, the server with it). Idempotent.
pub fn install_interrupt_handler() -> Result<(), ServerError> {
    // SAFETY: a zeroed sigaction is a valid "no flags, empty mask" value; the handler only
    // touches an atomic and calls _exit, both async-signal-safe.
    unsafe {
        let mut action: libc::sigaction = std::mem::zeroed();
        action.sa_sigaction = on_sigint as extern "C" fn(libc::c_int) as libc::sighandler_t;
        action.sa_flags = libc::SA_RESTART;
        libc::sigemptyset(&mut action.sa_mask);
        if libc::sigaction(libc::SIGINT, &action, std::ptr::null_mut()) != 0 {
            return Err(io_err("cannot install the SIGINT handler")(io::Error::last_os_error()));
        }
    }
    Ok(())
}

/// Whether a SIGINT arrived since [`install_interrupt_handler`] (always false without it).
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    /// A stand-in executable: a shell script in its own directory.
    fn fake_server(name: &str, body: &str) -> (PathBuf, PathBuf) {
        let dir = make_workdir().unwrap();
        let exe = dir.join(name);
        fs::write(&exe, format!("#!/bin/sh\n{body}\n")).unwrap();
        fs::set_permissions(&exe, fs::Permissions::from_mode(0o755)).unwrap();
        (dir, exe)
    }

    fn opts(exe: &Path) -> ServerOptions {
        ServerOptions { executable: Some(exe.to_path_buf()), ready_timeout: Duration::from_secs(5), ..ServerOptions::default() }
    }

    #[test]
    fn a_server_that_exits_early_reports_its_status_and_log() {
        let (dir, exe) = fake_server("early", "echo 'Traceback: boom' >&2; exit 3");
        let err = ManagedServer::start(&opts(&exe)).unwrap_err();
        let text = err.to_string();
        assert!(matches!(err, ServerError::Exited { while_starting: true, .. }), "{text}");
        assert!(text.contains("exit status: 3") && text.contains("Traceback: boom"), "{text}");
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_server_that_never_gets_ready_is_stopped_after_the_timeout() {
        // Prints its arguments, then waits; SIGINT ends `sleep` and so the script.
        let (dir, exe) = fake_server("silent", "echo \"args: $*\" >&2; pwd >&2; exec sleep 30");
        let started = Instant::now();
        let o = ServerOptions { ready_timeout: Duration::from_millis(600), ..opts(&exe) };
        let err = ManagedServer::start(&o).unwrap_err();
        assert!(started.elapsed() < Duration::from_secs(5), "took {:?}", started.elapsed());
        let text = err.to_string();
        assert!(matches!(err, ServerError::NotReady { .. }), "{text}");
        assert!(text.contains("args: --no-render --no-realtime --sync --host 127.0.0.1 --aport "), "{text}");
        assert!(text.contains("mdlc-rcssservermj-"), "runs in its scratch directory: {text}");
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_ready_server_gets_distinct_ports_and_is_stopped_by_sigint() {
        let body = "echo \"$*\" > args.txt; trap 'echo got-int > int.txt; exit 0' INT\n\
                    echo '[INFO] Running a parallel simulation update loop.' >&2\n\
                    while :; do sleep 0.05; done";
        let (dir, exe) = fake_server("ready", body);
        let o = ServerOptions { pacing: Pacing::RealTime, keep_workdir: true, ..opts(&exe) };
        let mut server = ManagedServer::start(&o).unwrap();
        assert_ne!(server.agent_addr().port(), server.monitor_addr().port());
        assert!(server.agent_addr().ip().is_loopback());
        server.check_running().unwrap();
        let args = fs::read_to_string(server.workdir().join("args.txt")).unwrap();
        let expected = format!("--no-render --realtime --host 127.0.0.1 --aport {} --mport {}", server.agent_addr().port(), server.monitor_addr().port());
        assert_eq!(args.trim(), expected);
        let status = server.stop().unwrap();
        assert!(status.success(), "{status}");
        assert_eq!(fs::read_to_string(server.workdir().join("int.txt")).unwrap().trim(), "got-int");
        fs::remove_dir_all(server.workdir()).unwrap();
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_server_that_ignores_sigint_is_killed_after_the_stop_timeout() {
        let body = "trap '' INT; echo '[INFO] Running a sequential simulation update loop.' >&2\n\
                    while :; do sleep 0.05; done";
        let (dir, exe) = fake_server("stubborn", body);
        let o = ServerOptions { stop_timeout: Duration::from_millis(300), settle: Duration::ZERO, ..opts(&exe) };
        let mut server = ManagedServer::start(&o).unwrap();
        let workdir = server.workdir().to_path_buf();
        assert!(workdir.is_dir());
        let status = server.stop().unwrap();
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(status.signal(), Some(libc::SIGKILL), "{status}");
        assert!(!workdir.exists(), "the scratch directory is removed");
        drop(server);
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_missing_executable_says_how_to_install_it() {
        let err = ServerError::NotInstalled { looked: vec![PathBuf::from(VENV_EXECUTABLE)] };
        let text = err.to_string();
        assert!(text.contains("scripts/setup-python") && text.contains(EXECUTABLE_ENV), "{text}");
    }
}
