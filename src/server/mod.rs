//! A managed local server for `mdlc run`, `eval` and `optimize`: rcssservermj (the MuJoCo soccer
//! server, PyPI package `rcsssmj` 0.2.1) or SimSpark (rcssserver3d 0.7.3, built from
//! third_party/simspark/ by `scripts/setup-simspark`; [`simspark`]). Start it on free loopback
//! ports in a scratch directory, wait until it can take an agent, stop it by its pid. Protocol
//! and operational facts: docs/protocols/rcssservermj.md (§1 install and readiness, §6 modes, §7
//! what crashes it), docs/protocols/simspark.md; what this module's tests measured:
//! docs/servers.md, "rcssservermj, as measured" and "The managed SimSpark".
//!
//! # Finding the server
//!
//! SimSpark: [`simspark::locate`]. rcssservermj: [`locate_executable`] looks, in this order, at:
//! 1. the environment variable `MDLC_RCSSSERVERMJ` (a path to the `rcssservermj` executable;
//!    when it is set, nothing else is tried);
//! 2. `.venv/bin/rcssservermj` in the current directory and each of its ancestors (the project's
//!    virtual environment, made by `scripts/setup-python` in the repository root);
//! 3. `.venv/bin/rcssservermj` in the source tree this crate was built from.
//!
//! # Lifecycle
//!
//! [`ManagedServer::start`] picks two free loopback ports (agent, monitor), creates a private
//! scratch directory, spawns the server there with stdout and stderr captured to `stdout.log`
//! and `stderr.log`, and returns once it is ready:
//! - rcssservermj: `rcssservermj --no-render --host 127.0.0.1 --aport A --mport M` plus the
//!   [`Pacing`] flags (it writes `console.log` and `MUJOCO_LOG.TXT` there); ready when stderr
//!   shows `Running a parallel simulation update loop.` and a further settle delay (0.3 s by
//!   default) has passed: an agent that becomes ready before the first simulation step crashes
//!   the server (rcssservermj.md §7).
//! - SimSpark: `rcssserver3d --agent-port A --server-port M` and the edited scripts of
//!   [`simspark::configure`], with the scratch directory as HOME; ready when both
//!   ports listen (the process's own sockets, read from /proc: its log says nothing then). It binds every interface (it has no option to bind
//!   loopback only); mdlc connects to it on 127.0.0.1.
//!
//! If the server exits first, or is not ready within the timeout, the error carries the tail of
//! its logs. A port taken between choosing it and the server binding it is retried with new
//! ports.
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

use std::fs::{self, File};
use std::io::{self, Read, Seek, SeekFrom};
use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4, TcpListener};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::thread;
use std::time::{Duration, Instant};

pub mod simspark;

/// Which server a [`ManagedServer`] runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// rcssservermj, the MuJoCo server (every built-in robot; the default).
    #[default]
    #[value(help = "rcssservermj (MuJoCo): every built-in robot")]
    Rcssservermj,
    /// SimSpark's rcssserver3d, the NAO's server.
    #[value(help = "SimSpark rcssserver3d: the NAOs (built by scripts/setup-simspark)")]
    Simspark,
}

impl Kind {
    /// The name `--server` takes and messages use.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Rcssservermj => "rcssservermj",
            Kind::Simspark => "simspark",
        }
    }

    /// The server `--server` names (`rcssservermj`, `simspark`), if any.
    pub fn from_name(name: &str) -> Option<Kind> {
        [Kind::Rcssservermj, Kind::Simspark].into_iter().find(|k| k.name() == name)
    }

    /// The protocol its agent and monitor ports speak.
    pub fn protocol(self) -> crate::robot::Protocol {
        match self {
            Kind::Rcssservermj => crate::robot::Protocol::Rcssmj,
            Kind::Simspark => crate::robot::Protocol::Simspark,
        }
    }

    /// The server of a protocol.
    pub fn of(protocol: crate::robot::Protocol) -> Kind {
        match protocol {
            crate::robot::Protocol::Rcssmj => Kind::Rcssservermj,
            crate::robot::Protocol::Simspark => Kind::Simspark,
        }
    }

    /// The executable's name, for messages.
    fn program(self) -> &'static str {
        match self {
            Kind::Rcssservermj => "rcssservermj",
            Kind::Simspark => "rcssserver3d",
        }
    }
}

/// The environment variable that overrides where the `rcssservermj` executable is.
pub const EXECUTABLE_ENV: &str = "MDLC_RCSSSERVERMJ";

/// The executable's place relative to the repository root, made by `scripts/setup-python`.
pub const VENV_EXECUTABLE: &str = ".venv/bin/rcssservermj";

/// The stderr line the simulation thread prints when its loop runs (`--sequential` prints
/// `sequential` instead of `parallel`; both end so).
pub const READY_LINE: &str = "simulation update loop.";

/// SimSpark's log line when a port cannot be bound: the server runs on without that port.
pub const SIMSPARK_BIND_FAILED: &str = "failed to bind socket";

/// How the server paces its cycles (rcssservermj.md §6; SimSpark: spark.rb's `$agentSyncMode`,
/// rcssserver3d.rb's `$enableRealTimeMode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pacing {
    /// As fast as possible, each 20 ms cycle waiting for every agent: rcssservermj
    /// `--no-realtime --sync` (5 s timeout, then the agent is dropped); SimSpark sync mode
    /// without real-time pacing (each cycle waits for every agent's `(syn)`).
    Fast,
    /// Cycles paced to 20 ms of wall time, asynchronous (never waits for agents).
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
    pub kind: Kind,
    /// rcssservermj: the executable; SimSpark: the install prefix. `None` uses
    /// [`locate_executable`] or [`simspark::locate`].
    pub executable: Option<PathBuf>,
    pub pacing: Pacing,
    /// The longest wait for the readiness line after the spawn.
    pub ready_timeout: Duration,
    /// The wait after the readiness line before an agent may connect (rcssservermj.md §1: about
    /// 0.3 s; SimSpark needs none, but waiting does no harm).
    pub settle: Duration,
    /// How long [`ManagedServer::stop`] waits after SIGINT before it sends SIGKILL.
    pub stop_timeout: Duration,
    /// Keep the scratch directory (logs) after the server stops, for debugging.
    pub keep_workdir: bool,
}

impl Default for ServerOptions {
    fn default() -> ServerOptions {
        ServerOptions {
            kind: Kind::Rcssservermj,
            executable: None,
            pacing: Pacing::Fast,
            ready_timeout: Duration::from_secs(30),
            settle: Duration::from_millis(300),
            stop_timeout: Duration::from_secs(5),
            keep_workdir: false,
        }
    }
}

/// `robot` as the server at hand must be told about it: a built-in MJCF model is written where
/// the server can read it (the managed server's scratch directory, or `scratch`, made here, for a
/// server mdlc did not start) and named by that path.
pub fn robot_for(robot: &crate::robot::Robot, managed: Option<&ManagedServer>, scratch: &mut Option<Scratch>) -> Result<crate::robot::Robot, ServerError> {
    let mut out = robot.clone();
    if robot.server.mjcf.is_some() {
        let dir = match managed {
            Some(s) => s.workdir().to_path_buf(),
            None => scratch.insert(Scratch::new()?).path().to_path_buf(),
        };
        out.server.model = robot.server.init_model(&dir).map_err(|e| ServerError::Config(e.to_string()))?;
    }
    Ok(out)
}

/// Why the server could not be started, or what happened to it.
#[derive(Debug, thiserror::Error)]
pub enum ServerError {
    /// No executable was found; `looked` lists the paths tried.
    #[error("{}", not_installed(*.kind, .looked))]
    NotInstalled { kind: Kind, looked: Vec<PathBuf> },
    /// An operating-system call failed.
    #[error("{what}: {source}")]
    Io { what: String, source: io::Error },
    /// The installed server is not as expected (SimSpark's scripts, [`simspark::configure`]).
    #[error("{0}")]
    Config(String),
    /// The server process ended: before it was ready (`while_starting`) or later.
    #[error("{} exited{} ({status}){}", .kind.program(), if *.while_starting { " before it was ready" } else { "" }, log_end(.log_tail))]
    Exited { kind: Kind, status: ExitStatus, while_starting: bool, log_tail: String },
    /// The readiness line did not appear within the timeout (the server was then stopped).
    #[error("{} was not ready after {:.1} s ({}); stopped it{}", .kind.program(), .waited.as_secs_f64(), not_ready(*.kind), log_end(.log_tail))]
    NotReady { kind: Kind, waited: Duration, log_tail: String },
}

/// [`ServerError::NotInstalled`]'s message: how to install `kind`, and where it was looked for.
fn not_installed(kind: Kind, looked: &[PathBuf]) -> String {
    match kind {
        Kind::Rcssservermj => {
            let looked: Vec<String> = looked.iter().map(|p| format!(" `{}`", p.display())).collect();
            format!(
                "rcssservermj is not installed: run `scripts/setup-python` in the repository root, or set {EXECUTABLE_ENV} to the executable (looked at{})",
                looked.join(",")
            )
        }
        Kind::Simspark => {
            let looked = match looked.first() {
                Some(p) => format!("looked at `{}`", p.display()),
                None => "neither HOME nor XDG_CACHE_HOME is set".to_string(),
            };
            format!(
                "SimSpark is not built: run `scripts/setup-simspark` in the repository root (once per machine, about 5 minutes), or set {} to its install prefix ({looked})",
                simspark::PREFIX_ENV
            )
        }
    }
}

/// What [`ServerError::NotReady`] waited for.
fn not_ready(kind: Kind) -> String {
    match kind {
        Kind::Rcssservermj => format!("no `{READY_LINE}` line"),
        Kind::Simspark => "its agent and monitor ports did not listen".to_string(),
    }
}

/// The end of a server's log, as a message ends with it.
fn log_end(tail: &str) -> String {
    if tail.trim().is_empty() {
        "; its log is empty".to_string()
    } else {
        format!("; the end of its log:\n{}", tail.trim_end())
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
        return if is_executable(&path) { Ok(path) } else { Err(ServerError::NotInstalled { kind: Kind::Rcssservermj, looked: vec![path] }) };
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
        None => Err(ServerError::NotInstalled { kind: Kind::Rcssservermj, looked }),
    }
}

/// The MJCF file of one of rcssservermj's own robot models (`T1`, `K1`) where the installed
/// rcssservermj keeps it (`rcsssmj/resources/robots/<NAME>/robot.xml` in the Python environment
/// of its executable), if it is installed.
pub fn own_model(name: &str) -> Option<PathBuf> {
    let venv = locate_executable().ok()?.parent()?.parent()?.to_path_buf();
    let lib = fs::read_dir(venv.join("lib")).ok()?;
    let mut found: Vec<PathBuf> = lib
        .filter_map(|e| e.ok().map(|e| e.path().join("site-packages/rcsssmj/resources/robots").join(name).join("robot.xml")))
        .filter(|p| p.is_file())
        .collect();
    found.sort();
    found.pop()
}

/// Finds a server: rcssservermj's executable ([`locate_executable`]) or SimSpark's install
/// prefix ([`simspark::locate`]).
pub fn locate(kind: Kind) -> Result<PathBuf, ServerError> {
    match kind {
        Kind::Rcssservermj => locate_executable(),
        Kind::Simspark => simspark::locate().map(|i| i.prefix).map_err(|looked| ServerError::NotInstalled { kind, looked: looked.into_iter().collect() }),
    }
}

fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    fs::metadata(path).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

/// A running server that this process started; stopped when dropped.
#[derive(Debug)]
pub struct ManagedServer {
    kind: Kind,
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
        let found = match &opts.executable {
            Some(p) => p.clone(),
            None => locate(opts.kind)?,
        };
        let mut attempt = 1;
        loop {
            match ManagedServer::start_once(&found, opts) {
                Err(ServerError::Exited { log_tail, .. }) if attempt < PORT_ATTEMPTS && port_taken(&log_tail) => {
                    attempt += 1;
                }
                other => return other,
            }
        }
    }

    fn start_once(found: &Path, opts: &ServerOptions) -> Result<ManagedServer, ServerError> {
        let (aport, mport) = free_port_pair()?;
        let workdir = make_workdir()?;
        let spawned = match opts.kind {
            Kind::Rcssservermj => {
                let args = ["--no-render"].into_iter().chain(opts.pacing.flags().iter().copied()).map(String::from);
                let ports = ["--host".to_string(), "127.0.0.1".into(), "--aport".into(), aport.to_string(), "--mport".into(), mport.to_string()];
                spawn(found, args.chain(ports).collect(), &[], &workdir)
            }
            Kind::Simspark => {
                let install = simspark::Install { prefix: found.to_path_buf() };
                simspark::configure(&install, opts.pacing, &workdir).map_err(ServerError::Config).and_then(|rest| {
                    let mut args = vec!["--agent-port".to_string(), aport.to_string(), "--server-port".into(), mport.to_string()];
                    args.extend(rest);
                    let home = workdir.to_string_lossy().into_owned();
                    spawn(&install.executable(), args, &[("LD_LIBRARY_PATH", install.library_path()), ("HOME", home)], &workdir)
                })
            }
        };
        let child = match spawned {
            Ok(child) => child,
            Err(e) => {
                let _ = fs::remove_dir_all(&workdir);
                return Err(e);
            }
        };
        let loopback = |port| SocketAddr::V4(SocketAddrV4::new(Ipv4Addr::LOCALHOST, port));
        let mut server = ManagedServer {
            kind: opts.kind,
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
        let mut logs = [Tail::new(self.workdir.join("stderr.log")), Tail::new(self.workdir.join("stdout.log"))];
        loop {
            for log in &mut logs {
                log.read();
            }
            let lines = || logs.iter().flat_map(|l| l.text.lines());
            let ready = match self.kind {
                Kind::Rcssservermj => lines().any(|l| l.trim_end().ends_with(READY_LINE)),
                Kind::Simspark => {
                    if lines().any(|l| l.contains(SIMSPARK_BIND_FAILED)) {
                        // It would run on without the port: stop it, and start again elsewhere.
                        let status = self.stop_process()?;
                        return Err(ServerError::Exited { kind: self.kind, status, while_starting: true, log_tail: self.log_tail(20) });
                    }
                    // Its log says nothing at the default level when the ports listen.
                    listening(self.child.id(), &[self.agent.port(), self.monitor.port()])
                }
            };
            if ready {
                return Ok(());
            }
            if let Some(status) = self.try_reap()? {
                return Err(ServerError::Exited { kind: self.kind, status, while_starting: true, log_tail: self.log_tail(20) });
            }
            if self.started.elapsed() >= timeout {
                let log_tail = self.log_tail(20);
                return Err(ServerError::NotReady { kind: self.kind, waited: self.started.elapsed(), log_tail });
            }
            thread::sleep(Duration::from_millis(20));
        }
    }

    /// Which server this is.
    pub fn kind(&self) -> Kind {
        self.kind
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
            Some(status) => Err(ServerError::Exited { kind: self.kind, status, while_starting: false, log_tail: self.log_tail(20) }),
        }
    }

    fn try_reap(&mut self) -> Result<Option<ExitStatus>, ServerError> {
        if self.status.is_none() {
            self.status = self.child.try_wait().map_err(io_err(format!("cannot wait for {}", self.kind.program())))?;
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
        let pid = libc::pid_t::try_from(self.child.id()).map_err(|_| ServerError::Io {
            what: format!("{}'s pid is out of range", self.kind.program()),
            source: io::Error::from(io::ErrorKind::InvalidData),
        })?;
        // SAFETY: kill(2) with a valid signal number has no memory-safety preconditions.
        unsafe { libc::kill(pid, libc::SIGINT) };
        let deadline = Instant::now() + self.stop_timeout;
        while Instant::now() < deadline {
            if let Some(status) = self.try_reap()? {
                return Ok(status);
            }
            thread::sleep(Duration::from_millis(20));
        }
        self.child.kill().map_err(io_err(format!("cannot kill {}", self.kind.program())))?;
        let status = self.child.wait().map_err(io_err(format!("cannot wait for {}", self.kind.program())))?;
        self.status = Some(status);
        Ok(status)
    }
}

impl Drop for ManagedServer {
    fn drop(&mut self) {
        let _ = self.stop();
    }
}

/// Whether a server's log says a port was taken (rcssservermj exits; SimSpark is stopped).
fn port_taken(log: &str) -> bool {
    log.contains("Address already in use") || log.contains(SIMSPARK_BIND_FAILED)
}

/// Whether process `pid` holds a listening TCP socket on each of `ports` (Linux: the LISTEN
/// entries of `/proc/net/tcp` whose inodes are among the process's open files).
fn listening(pid: u32, ports: &[u16]) -> bool {
    let Ok(table) = fs::read_to_string("/proc/net/tcp") else { return false };
    let mut inodes = Vec::new();
    for line in table.lines().skip(1) {
        let f: Vec<&str> = line.split_whitespace().collect();
        let (Some(local), Some(&"0A"), Some(inode)) = (f.get(1), f.get(3), f.get(9)) else { continue };
        let port = local.rsplit(':').next().and_then(|p| u16::from_str_radix(p, 16).ok());
        if let Some(p) = port.filter(|p| ports.contains(p)) {
            inodes.push((p, format!("socket:[{inode}]")));
        }
    }
    let Ok(fds) = fs::read_dir(format!("/proc/{pid}/fd")) else { return false };
    let open: Vec<String> = fds.filter_map(|e| fs::read_link(e.ok()?.path()).ok()).map(|l| l.to_string_lossy().into_owned()).collect();
    ports.iter().all(|&p| inodes.iter().any(|(port, inode)| *port == p && open.contains(inode)))
}

/// A log file read as it grows.
struct Tail {
    path: PathBuf,
    offset: u64,
    text: String,
}

impl Tail {
    fn new(path: PathBuf) -> Tail {
        Tail { path, offset: 0, text: String::new() }
    }

    /// Appends what was written since the last look (whole lines only).
    fn read(&mut self) {
        let Ok(mut f) = File::open(&self.path) else { return };
        let mut buf = Vec::new();
        if f.seek(SeekFrom::Start(self.offset)).is_ok() && f.read_to_end(&mut buf).is_ok() {
            let whole = buf.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            self.offset += whole as u64;
            self.text.push_str(&String::from_utf8_lossy(&buf[..whole]));
        }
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
        let dir = base.join(format!("mdlc-server-{}-{n}-{nanos:08x}", std::process::id()));
        match fs::create_dir(&dir) {
            Ok(()) => return Ok(dir),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(io_err(format!("cannot create a directory in `{}`", base.display()))(e)),
        }
    }
}

fn spawn(exe: &Path, args: Vec<String>, env: &[(&str, String)], dir: &Path) -> Result<Child, ServerError> {
    let log = |name: &str| File::create(dir.join(name)).map_err(io_err(format!("cannot create `{}`", dir.join(name).display())));
    let mut cmd = Command::new(exe);
    cmd.args(args)
        .envs(env.iter().map(|(k, v)| (k, v)))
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

/// The exit status of a process stopped by Ctrl-C (128 + SIGINT, as shells report it).
pub const EXIT_INTERRUPTED: i32 = 130;

extern "C" fn on_sigint(_: libc::c_int) {
    if INTERRUPTED.swap(true, Ordering::SeqCst) {
        // A second Ctrl-C: leave now. The server dies with us (parent-death signal).
        // SAFETY: _exit(2) is async-signal-safe.
        unsafe { libc::_exit(EXIT_INTERRUPTED) };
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
        assert!(text.contains("mdlc-server-"), "runs in its scratch directory: {text}");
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
        let err = ServerError::NotInstalled { kind: Kind::Rcssservermj, looked: vec![PathBuf::from(VENV_EXECUTABLE)] };
        let text = err.to_string();
        assert!(text.contains("scripts/setup-python") && text.contains(EXECUTABLE_ENV), "{text}");
    }
}
