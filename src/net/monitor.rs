//! A client of a server's monitor (trainer) port: ground truth in, placements out.
//!
//! [`MonitorClient::connect`] opens the port and starts a reader thread that reads every frame as
//! it arrives, because neither server tolerates a monitor that lags: rcssservermj sends from its
//! simulation thread with a blocking `send` and stalls once the socket buffers fill
//! (rcssservermj.md §7), SimSpark batches. Each frame goes through a [`SceneTracker`]; the latest
//! [`Scene`] and a short history of time-stamped ball and torso positions sit behind a lock.
//!
//! Trainer commands ([`Trainer`]) are validated, then sent as one frame each. On SimSpark the
//! client sends `(reqfullstate)` once after the first frame (the header's scene predates the
//! robots), and again when a diff does not fit the learnt structure. Timing facts the caller
//! must respect: rcssservermj applies a command in `post_step`, so the next perception still
//! shows the old pose and the one after it the new one (§6); SimSpark in sync mode processes
//! trainer commands only while the agents keep sending `(syn)` (simspark.md §7), so a harness
//! keeps its agents cycling while it waits for a placement to show.
//!
//! Errors: a closed connection, an oversized or truncated frame, or more than
//! [`MonitorOptions::max_bad_frames`] malformed frames in a row end the reader thread; every
//! later method call returns that error. A single malformed frame is skipped and counted
//! ([`MonitorClient::frame_errors`]). Dropping the client stops and joins the thread.

use super::frame::{FrameError, FrameReader, FrameWriter, DEFAULT_MAX_FRAME};
use super::perception::Side;
use super::scene::{FrameKind, Scene, SceneError, SceneTracker};
use super::trainer::{RobotId, Trainer, TrainerError};
use crate::robot::Protocol;
use std::collections::VecDeque;
use std::io;
use std::net::{Shutdown, SocketAddr, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How a [`MonitorClient`] connects and what it keeps.
#[derive(Clone, Debug)]
pub struct MonitorOptions {
    /// Frames longer than this end the stream (a full rcssservermj scene with one T1 is about
    /// 10 kB, SimSpark's with one NAO about 11 kB).
    pub max_frame: usize,
    /// How many samples [`MonitorClient::history`] keeps (one per frame with a scene: 25 per
    /// second of simulation on both servers).
    pub history: usize,
    pub connect_timeout: Duration,
    /// Malformed frames in a row after which the stream counts as broken.
    pub max_bad_frames: u32,
}

impl Default for MonitorOptions {
    fn default() -> MonitorOptions {
        MonitorOptions { max_frame: DEFAULT_MAX_FRAME, history: 500, connect_timeout: Duration::from_secs(5), max_bad_frames: 25 }
    }
}

/// What went wrong with the monitor connection or a command.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MonitorError {
    /// Connecting or another socket operation failed.
    #[error("monitor socket: {0}")]
    Io(String),
    /// The server closed the connection.
    #[error("the server closed the monitor connection")]
    Closed,
    /// The stream broke: an oversized or truncated frame, or too many malformed frames in a row
    /// (the last one's error is given).
    #[error("the monitor stream is broken: {0}")]
    BadStream(String),
    /// A trainer command with invalid arguments (nothing was sent).
    #[error("trainer command refused: {0}")]
    Trainer(#[from] TrainerError),
    /// [`MonitorClient::wait_for`] timed out.
    #[error("timed out waiting for the monitor stream")]
    Timeout,
}

fn frame_error(e: FrameError) -> MonitorError {
    match e {
        FrameError::Closed => MonitorError::Closed,
        FrameError::Io(e) => MonitorError::Io(e.to_string()),
        e => MonitorError::BadStream(e.to_string()),
    }
}

/// One robot's torso at a sample: position and the world directions of its forward, left and
/// up axes (as [`super::scene::RobotPose`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorsoSample {
    pub side: Option<Side>,
    pub unum: u32,
    pub pos: [f64; 3],
    pub forward: [f64; 3],
    pub left: [f64; 3],
    pub up: [f64; 3],
}

/// The ground truth of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// The frame's number in the stream (every frame counts, malformed ones too), from 0.
    pub frame: u64,
    /// rcssservermj's simulation time (SimSpark's monitor stream has none: frames come every
    /// 0.04 s of simulation, so time them by `frame`).
    pub sim_time: Option<f64>,
    /// The game clock and the play mode's name, as of this frame.
    pub play_time: Option<f64>,
    pub play_mode: Option<String>,
    /// When the reader thread had the frame.
    pub received: Instant,
    pub ball: Option<[f64; 3]>,
    pub torsos: Vec<TorsoSample>,
}

#[derive(Debug)]
struct State {
    scene: Scene,
    history: VecDeque<Sample>,
    /// Frames read, good or not.
    frames: u64,
    frame_errors: u64,
    last_frame_error: Option<SceneError>,
    /// Set when the reader thread has ended; returned by every later call.
    fatal: Option<MonitorError>,
}

#[derive(Debug)]
struct Shared {
    state: Mutex<State>,
    changed: Condvar,
    stop: AtomicBool,
    writer: Mutex<(FrameWriter<TcpStream>, Trainer)>,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn send(&self, build: impl FnOnce(&mut Trainer) -> Result<&[u8], TrainerError>) -> Result<(), MonitorError> {
        let mut w = self.writer.lock().unwrap_or_else(|p| p.into_inner());
        let (writer, trainer) = &mut *w;
        let bytes = build(trainer)?;
        writer.write_frame(bytes).map_err(frame_error)
    }
}

/// A connection to a monitor port. See the module documentation.
#[derive(Debug)]
pub struct MonitorClient {
    server: Protocol,
    shared: Arc<Shared>,
    socket: TcpStream,
    thread: Option<JoinHandle<()>>,
}

impl MonitorClient {
    /// Connects to the monitor port of a `server` at `addr` and starts reading.
    pub fn connect(addr: SocketAddr, server: Protocol, opts: &MonitorOptions) -> Result<MonitorClient, MonitorError> {
        let io = |e: io::Error| MonitorError::Io(e.to_string());
        let socket = TcpStream::connect_timeout(&addr, opts.connect_timeout).map_err(io)?;
        socket.set_nodelay(true).map_err(io)?;
        // Short read timeouts let the thread notice a stop; the frame reader resumes the frame.
        socket.set_read_timeout(Some(Duration::from_millis(100))).map_err(io)?;
        let reader = socket.try_clone().map_err(io)?;
        let writer = socket.try_clone().map_err(io)?;
        let shared = Arc::new(Shared {
            state: Mutex::new(State {
                scene: SceneTracker::new(server).scene().clone(),
                history: VecDeque::with_capacity(opts.history),
                frames: 0,
                frame_errors: 0,
                last_frame_error: None,
                fatal: None,
            }),
            changed: Condvar::new(),
            stop: AtomicBool::new(false),
            writer: Mutex::new((FrameWriter::new(writer), Trainer::new(server))),
        });
        let thread_shared = Arc::clone(&shared);
        let opts = opts.clone();
        let thread = std::thread::Builder::new().name("mdlc-monitor".into()).spawn(move || read_loop(reader, server, &thread_shared, &opts)).map_err(io)?;
        Ok(MonitorClient { server, shared, socket, thread: Some(thread) })
    }

    pub fn server(&self) -> Protocol {
        self.server
    }

    fn check(&self) -> Result<MutexGuard<'_, State>, MonitorError> {
        let st = self.shared.lock();
        match &st.fatal {
            Some(e) => Err(e.clone()),
            None => Ok(st),
        }
    }

    fn alive(&self) -> Result<(), MonitorError> {
        self.check().map(drop)
    }

    /// The state after the latest good frame.
    pub fn scene(&self) -> Result<Scene, MonitorError> {
        Ok(self.check()?.scene.clone())
    }

    /// Calls `f` on the latest state without copying it.
    pub fn with_scene<T>(&self, f: impl FnOnce(&Scene) -> T) -> Result<T, MonitorError> {
        Ok(f(&self.check()?.scene))
    }

    /// The kept samples, oldest first.
    pub fn history(&self) -> Result<Vec<Sample>, MonitorError> {
        Ok(self.check()?.history.iter().cloned().collect())
    }

    /// Frames read so far (good or not).
    pub fn frames(&self) -> Result<u64, MonitorError> {
        Ok(self.check()?.frames)
    }

    /// Malformed frames skipped so far, and the last one's error.
    pub fn frame_errors(&self) -> Result<(u64, Option<SceneError>), MonitorError> {
        let st = self.check()?;
        Ok((st.frame_errors, st.last_frame_error.clone()))
    }

    /// Waits until `done` holds for the latest state (checked at once and after every frame),
    /// then returns that state.
    pub fn wait_for(&self, timeout: Duration, mut done: impl FnMut(&Scene) -> bool) -> Result<Scene, MonitorError> {
        let deadline = Instant::now() + timeout;
        let mut st = self.check()?;
        loop {
            if let Some(e) = &st.fatal {
                return Err(e.clone());
            }
            if done(&st.scene) {
                return Ok(st.scene.clone());
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(MonitorError::Timeout);
            }
            st = self.shared.changed.wait_timeout(st, deadline - now).unwrap_or_else(|p| p.into_inner()).0;
        }
    }

    /// Places a robot's torso at `pos` (SimSpark keeps its orientation; rcssservermj sets yaw 0
    /// and zeroes the joints).
    pub fn place_robot_pos(&self, robot: RobotId, pos: [f64; 3]) -> Result<(), MonitorError> {
        self.alive()?;
        self.shared.send(|t| t.robot_pos(robot, pos))
    }

    /// Places a robot's torso at `pos`, upright, facing `yaw_deg` (0 = +x, 90 = +y).
    pub fn place_robot(&self, robot: RobotId, pos: [f64; 3], yaw_deg: f64) -> Result<(), MonitorError> {
        self.alive()?;
        self.shared.send(|t| t.robot_move(robot, pos, yaw_deg))
    }

    /// rcssservermj only: places a robot's torso at `pos` with the world orientation `quat`
    /// (w, x, y, z), e.g. lying for a get-up test.
    pub fn place_robot_3d(&self, robot: RobotId, pos: [f64; 3], quat: [f64; 4]) -> Result<(), MonitorError> {
        self.alive()?;
        self.shared.send(|t| t.robot_move3d(robot, pos, quat))
    }

    /// Places the ball, with a linear velocity when given.
    pub fn place_ball(&self, pos: [f64; 3], vel: Option<[f64; 3]>) -> Result<(), MonitorError> {
        self.alive()?;
        self.shared.send(|t| t.ball(pos, vel))
    }

    /// SimSpark only: asks for a full scene.
    pub fn request_full_state(&self) -> Result<(), MonitorError> {
        self.alive()?;
        self.shared.send(Trainer::request_full_state)
    }

    /// SimSpark only: play mode PlayOn.
    pub fn play_on(&self) -> Result<(), MonitorError> {
        self.alive()?;
        self.shared.send(Trainer::play_on)
    }

    /// SimSpark only: sets the game clock.
    pub fn set_game_time(&self, secs: f64) -> Result<(), MonitorError> {
        self.alive()?;
        self.shared.send(|t| t.game_time(secs))
    }

    /// Kick-off for a side (ends BeforeKickOff).
    pub fn kick_off(&self, side: Side) -> Result<(), MonitorError> {
        self.alive()?;
        self.shared.send(|t| t.kick_off(side))
    }
}

impl Drop for MonitorClient {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::SeqCst);
        let _ = self.socket.shutdown(Shutdown::Both);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn read_loop(socket: TcpStream, server: Protocol, shared: &Shared, opts: &MonitorOptions) {
    let mut reader = FrameReader::new(socket, opts.max_frame);
    let mut tracker = SceneTracker::new(server);
    let mut bad_in_a_row = 0u32;
    // Frame number of the last `(reqfullstate)` sent, to ask again only after a while.
    let mut asked_at: Option<u64> = None;
    let mut frame_no = 0u64;
    let fatal = loop {
        if shared.stop.load(Ordering::SeqCst) {
            break None;
        }
        let result = match reader.read_frame() {
            Ok(frame) => tracker.apply(frame),
            Err(e) if !e.is_fatal() => {
                if matches!(e, FrameError::Empty) {
                    // A zero-length frame: skipped, the stream is still in sync.
                    frame_no += 1;
                }
                continue;
            }
            Err(e) => {
                break if shared.stop.load(Ordering::SeqCst) { None } else { Some(frame_error(e)) };
            }
        };
        let this = frame_no;
        frame_no += 1;
        let received = Instant::now();
        let mut want_full = server == Protocol::Simspark && this == 0;
        {
            let mut st = shared.lock();
            st.frames = frame_no;
            match &result {
                Ok(kind) => {
                    bad_in_a_row = 0;
                    st.scene.clone_from(tracker.scene());
                    if *kind != FrameKind::StateOnly {
                        record(&mut st, this, received, opts.history);
                    }
                    if *kind == FrameKind::Full {
                        asked_at = None;
                    }
                }
                Err(e) => {
                    bad_in_a_row += 1;
                    st.frame_errors += 1;
                    st.last_frame_error = Some(e.clone());
                    // Ask again at most every 25 frames (one second of simulation).
                    if e.needs_full_scene() && server == Protocol::Simspark && asked_at.is_none_or(|a| this >= a + 25) {
                        want_full = true;
                    }
                }
            }
            if bad_in_a_row > opts.max_bad_frames {
                let last = st.last_frame_error.as_ref().map_or(String::new(), |e| e.to_string());
                drop(st);
                break Some(MonitorError::BadStream(format!("{bad_in_a_row} malformed frames in a row, the last: {last}")));
            }
        }
        shared.changed.notify_all();
        if want_full {
            asked_at = Some(this);
            if let Err(e) = shared.send(Trainer::request_full_state) {
                break Some(e);
            }
        }
    };
    let mut st = shared.lock();
    st.fatal = Some(fatal.unwrap_or(MonitorError::Closed));
    drop(st);
    shared.changed.notify_all();
}

/// Appends the scene's ball and torsos to the history, reusing the oldest sample's buffers once
/// the history is full.
fn record(st: &mut State, frame: u64, received: Instant, cap: usize) {
    if cap == 0 {
        return;
    }
    // The oldest sample's buffers are reused once the history is full; every field is set below.
    let reused = if st.history.len() >= cap { st.history.pop_front() } else { None };
    let mut sample = reused.unwrap_or_else(|| Sample { frame, sim_time: None, play_time: None, play_mode: None, received, ball: None, torsos: Vec::new() });
    sample.frame = frame;
    sample.sim_time = st.scene.sim_time;
    sample.play_time = st.scene.play_time;
    if sample.play_mode.as_deref() != st.scene.play_mode_name() {
        sample.play_mode = st.scene.play_mode_name().map(str::to_string);
    }
    sample.received = received;
    sample.ball = st.scene.ball;
    sample.torsos.clear();
    sample.torsos.extend(st.scene.robots.iter().map(|r| TorsoSample { side: r.side, unum: r.unum, pos: r.pos, forward: r.forward, left: r.left, up: r.up }));
    st.history.push_back(sample);
}
