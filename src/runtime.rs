//! What runs a behavior takes and gives each cycle, whichever runs it: the engine (`vm`) and the
//! reference interpreter (`ir::reference`) that judges it share these types, so that neither
//! depends on the other. Semantics: docs/semantics.md.

/// The cycle length of both servers, in seconds.
pub const CYCLE: f64 = 0.02;

/// The rounding allowed when a time is compared against a time limit, in seconds: a limit L is
/// reached at the first tick where `(t + T) + TIME_EPS ≥ L`, computed in that order
/// (docs/semantics.md, "Time limits").
pub const TIME_EPS: f64 = 1e-6;

/// What the engine reads each tick. The caller owns and refills it; `joints` is indexed by joint
/// id (degrees, raw convention), `sensors` in `Program::sensors` order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sensors {
    /// Server time, seconds.
    pub time: f64,
    pub joints: Vec<f64>,
    pub sensors: Vec<f64>,
}

/// One joint's output for this tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointCommand {
    /// Whether the behavior commands this joint now.
    pub active: bool,
    /// Target angle, degrees, within the joint's range.
    pub target: f64,
    /// The target's analytic velocity, °/s (0 while the target is clamped).
    pub velocity: f64,
    /// The PID's velocity command ω, °/s, within ± the joint's maximum speed.
    pub command: f64,
}

/// What the engine answers each tick.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Commands {
    /// By joint id.
    pub joints: Vec<JointCommand>,
    /// Index of the phase run at this tick (into the running program's phases).
    pub phase: usize,
    /// True when the running behavior has finished (or the duration limit was reached).
    pub finished: bool,
    /// Per joint: ticks at which a computed value was NaN or infinite and the last good value
    /// was held instead.
    pub held: Vec<u32>,
    /// The step sequence run at this tick ended by its timeout, without converging.
    pub timed_out: bool,
    /// Which behavior ran at this tick, in the order they run: the preparation (if any) first,
    /// then the main one, then those that follow it; their count once all have ended.
    pub stage: usize,
}

/// A step sequence that ended by its timeout (Table 6.1) instead of converging: what a runtime
/// reports, since the behavior then goes on with joints short of their targets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timeout {
    /// Whose sequence it is: the preparation's (`--prep`), the main behavior's or one that
    /// follows it (`--then`, the files after the first of `mdlc run`).
    pub role: Role,
    /// Which behavior it is in, in the order they run ([`Commands::stage`]).
    pub stage: usize,
    /// Its phase, an index into the program's phases: in a step script, the sequence on the
    /// `phase + 1`-th sequence line (waits count).
    pub phase: usize,
    /// The time from the sequence's start to the end of its last tick (s), the first time.
    pub after: f64,
    /// The joint furthest from its (sub-)target at that last tick, and how far (°); `None` when
    /// every joint was within its tolerance (of a sub-target before the last).
    pub worst: Option<(u16, f64)>,
    /// How many times the sequence timed out (it runs once per repetition).
    pub times: u32,
}

/// The behaviors of a run, in the order they run (docs/semantics.md, "Life cycle").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Runs first, once (`--prep`: e.g. a stand that brings the robot to a walk's first pose).
    Prep,
    /// The behavior run, measured and repeated (`--repeat`).
    Main,
    /// Takes over when the behavior before it ends (by itself, or after
    /// [`Config::switch_after`]), from where it left the robot, as the next behavior of a
    /// team's agent does (`--then`: e.g. a stand after a get-up; a kick after a walk).
    Then,
}

/// How a behavior is run.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// How many times the main behavior runs; `None`: once for slot and step behaviors, until
    /// stopped for periodic ones.
    pub repeat: Option<u32>,
    /// Stop (and report finished) after this many seconds of behavior time.
    pub duration: Option<f64>,
    /// Overrides every program's step timeout (`Program::step_timeout`: the seconds after
    /// which a step sequence that has not converged ends anyway, Table 6.1).
    pub step_timeout: Option<f64>,
    /// Where a phase starts each joint from (θi).
    pub start: Start,
    /// A behavior that another follows (the main one, and each but the last that follow it)
    /// hands over after this many seconds of its own time, if it has not ended by then: how a
    /// walk, which never ends by itself, goes on to a kick.
    pub switch_after: Option<f64>,
}

/// θi, where a phase's interpolation starts a joint (docs/semantics.md, "Start angles").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Start {
    /// The angle measured at the phase's first tick (the thesis; right when the agent's PID
    /// drives the joint, as on SimSpark).
    #[default]
    Measured,
    /// The joint's last target, where it has one (else the measured angle): right when the
    /// server tracks targets itself (rcssservermj position control), whose lag would otherwise
    /// make every phase's target jump back towards where the joint lags.
    Target,
}

impl Default for Config {
    fn default() -> Config {
        Config { repeat: None, duration: None, step_timeout: None, start: Start::Measured, switch_after: None }
    }
}
