//! The command line's shared groups: each option that several subcommands take is declared once
//! here (how a behavior is read, the behaviors run with it, the server, where the robot starts,
//! how many runs), flattened into each, so that it has the same name, range and help everywhere.

use super::{Behaviors, Error, Source};
use mdlc::lower::Given;
use mdlc::syntax::{ast::Dialect, Lang};

/// How to read behavior files (shared by every subcommand that reads them).
#[derive(clap::Args)]
pub struct Reading {
    /// Robot model: a built-in name (nao, nao0..nao4, t1, k1), a robot TOML file, or a custom
    /// rcssservermj model directory (robot.xml and robot.toml). Overrides the robot the file
    /// names (robot="t1" on the XML root, `# mdlc: robot(t1)` in a comment) [default: the
    /// file's robot, else nao].
    #[arg(long, value_name = "ROBOT")]
    pub robot: Option<String>,
    /// When to color diagnostics (auto: when standard error is a terminal and NO_COLOR is unset).
    #[arg(long, value_enum, default_value_t = super::check::Color::Auto)]
    pub color: super::check::Color,
    /// Force the language instead of detecting it (a `*.xml` file, or one starting with `<`, is
    /// XML, its root `type` says which; anything else is a step script).
    #[arg(long, value_enum)]
    pub lang: Option<Lang>,
    /// Force the slot dialect instead of detecting it from the root element.
    #[arg(long, value_enum)]
    pub dialect: Option<Dialect>,
    /// Give a parameter a value: `NAME=VALUE` for `$NAME`, `3=VALUE` or `p3=VALUE` for `p3`. A
    /// name the behavior does not have, or a value outside its declared range, is an error.
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = parse_param)]
    pub params: Vec<Given>,
    /// Hide the warnings with this code (in full, `mdl::check::speed_limit`, or its last part,
    /// `speed_limit`), or all of them (`warnings`). A file's `mdlc: warn(...)` or `deny(...)`
    /// overrides it. Errors cannot be allowed.
    #[arg(long, value_name = "CODE")]
    pub allow: Vec<String>,
    /// Show the warnings with this code (every instance of one that is summarised by default).
    #[arg(long, value_name = "CODE")]
    pub warn: Vec<String>,
    /// Make the warnings with this code errors, or all of them (`--deny warnings`). A file's
    /// `mdlc: allow(...)` or `warn(...)` overrides it.
    #[arg(long, value_name = "CODE")]
    pub deny: Vec<String>,
    /// The old spelling of `--deny warnings`.
    #[arg(long, hide = true)]
    pub deny_warnings: bool,
    /// Show every instance of a warning that is summarised once per file (clamped targets).
    #[arg(long)]
    pub verbose: bool,
}

impl Reading {
    /// The robot `--robot` names, if given.
    pub fn robot(&self) -> Result<Option<mdlc::robot::Robot>, Error> {
        self.robot.as_deref().map(super::load_robot).transpose()
    }

    pub fn options(&self) -> Result<mdlc::driver::Options, Error> {
        let mut deny = self.deny.clone();
        if self.deny_warnings {
            deny.push(mdlc::lint::WARNINGS.to_string());
        }
        let levels = mdlc::lint::Levels::from_args(&self.allow, &self.warn, &deny).map_err(|e| Error::Usage(e.to_string()))?;
        Ok(mdlc::driver::Options { lang: self.lang, dialect: self.dialect, params: self.params.clone(), levels, verbose: self.verbose, file_name: None })
    }
}

/// A behavior file and how to read it (shared by build, disasm, trace and run).
#[derive(clap::Args)]
pub struct Input {
    /// A behavior (`.xml`, `.step`, or a compiled `.mdlb`); `-` reads standard input.
    #[arg(value_name = "FILE")]
    pub file: String,
    #[command(flatten)]
    pub reading: Reading,
}

impl Input {
    pub fn source(&self) -> Result<Source, Error> {
        let robot = self.reading.robot()?;
        Source::read(&self.file, robot, self.reading.options()?, self.reading.color)
    }

    /// Another file read the same way, for the same robot.
    pub fn source_for(&self, file: &str, robot: mdlc::robot::Robot) -> Result<Source, Error> {
        Source::read(file, Some(robot), self.reading.options()?, self.reading.color)
    }
}

/// Which server, and how the agent takes part in it: the options `run` and `eval` share.
#[derive(clap::Args)]
pub struct On {
    /// The server: rcssservermj or simspark, which mdlc starts itself (SimSpark once
    /// scripts/setup-simspark has built it), or HOST:PORT, a server you run (its protocol is
    /// --protocol's). Default: the robot's own server (every built-in robot: rcssservermj).
    #[arg(long, value_name = "rcssservermj|simspark|HOST:PORT")]
    pub server: Option<String>,
    /// The protocol of the server at --server HOST:PORT: rcssmj (rcssservermj; every built-in
    /// robot) or simspark (SimSpark rcssserver3d; the NAOs). Without --server: the server mdlc
    /// starts (as --server rcssservermj or simspark).
    #[arg(long, value_enum)]
    pub protocol: Option<mdlc::robot::Protocol>,
    /// The monitor (trainer) port of the server at --server HOST:PORT: eval needs it to place
    /// the robot between runs and to measure them; run reads SimSpark's ground truth from it
    /// (the managed server's is used without --server).
    #[arg(long, value_name = "HOST:PORT")]
    pub monitor: Option<String>,
    /// Run the managed server in real time (20 ms per cycle) instead of as fast as it goes.
    #[arg(long)]
    pub realtime: bool,
    /// Team name to join with (one token: no spaces or parentheses). The first team to join
    /// plays on the left; a server takes at most two.
    #[arg(long, default_value = "mdlc")]
    pub team: String,
    /// Uniform number (rcssservermj 1..99, SimSpark 0..11, 0 lets SimSpark choose).
    #[arg(long, default_value_t = 1)]
    pub unum: u32,
    /// position: the server's PD tracks the target and its velocity; velocity: the agent's PID
    /// (eq. 5.8) output ω as the target velocity (kp = 0). Default: as the robot file says
    /// (the T1 and K1: position; the NAO: velocity, as SimSpark drives it). SimSpark takes
    /// velocities only.
    #[arg(long, value_enum)]
    pub control: Option<mdlc::agent::Control>,
    /// No perception for this many seconds means the server is gone.
    #[arg(long, value_name = "S", default_value = "10", value_parser = parse_seconds)]
    pub timeout: f64,
}

impl On {
    pub fn options(&self) -> mdlc::agent::Options {
        mdlc::agent::Options {
            team: self.team.clone(),
            unum: self.unum,
            beam: None,
            control: self.control,
            duration: None,
            timeout: std::time::Duration::from_secs_f64(self.timeout),
        }
    }

    /// The behavior, its `--prep` and its `--then`, for the file's robot on the server asked for.
    pub fn behaviors(&self, input: &Input, sequence: &Sequence) -> Result<Behaviors, Error> {
        let mut main = input.source()?;
        self.robot_for(&mut main)?;
        sequence.with(input, main)
    }

    /// A server mdlc starts, named by --server.
    pub fn managed(&self) -> Option<mdlc::server::Kind> {
        self.server.as_deref().and_then(mdlc::server::Kind::from_name)
    }

    /// --server HOST:PORT: a server you run.
    pub fn address(&self) -> Option<String> {
        self.server.clone().filter(|_| self.managed().is_none())
    }

    /// The file's robot on the server asked for (the robot's default server without
    /// --protocol or a --server that names one).
    pub fn robot_for(&self, source: &mut Source) -> Result<(), Error> {
        let given = self.protocol;
        let named = self.managed().map(mdlc::server::Kind::protocol);
        if let (Some(g), Some(n)) = (given, named) {
            if g != n {
                return Err(Error::Usage(format!(
                    "--server {} speaks the {} protocol, not --protocol {}: leave --protocol out",
                    self.server.as_deref().unwrap_or(""),
                    n.name(),
                    g.name()
                )));
            }
        }
        let Some(wanted) = named.or(given) else { return Ok(()) };
        source.robot =
            source.robot.on(wanted).map_err(|e| Error::Usage(format!("{e}: name another robot in the file or with --robot, or leave --protocol out")))?;
        Ok(())
    }
}

/// The behaviors run with the main one (`run`, `eval`, `optimize`, `compare`).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct Sequence {
    /// A behavior to run first (e.g. a stand that brings the robot to a walk's first pose, or a
    /// fall before a get-up).
    #[arg(long, value_name = "FILE")]
    pub prep: Option<String>,
    /// A behavior that takes over when the main one ends by itself, from where it left the
    /// robot, as a team's agent goes on to its next behavior (e.g. a stand after a get-up).
    #[arg(long, value_name = "FILE")]
    pub then: Option<String>,
}

impl Sequence {
    /// The files of `--prep` and `--then`.
    pub fn files(&self) -> impl Iterator<Item = &String> {
        self.prep.iter().chain(&self.then)
    }

    /// `main` with these, read as `input` is, for `main`'s robot.
    pub fn with(&self, input: &Input, main: Source) -> Result<Behaviors, Error> {
        let other = |f: &Option<String>| f.as_ref().map(|f| input.source_for(f, main.robot.clone())).transpose();
        let (prep, then) = (other(&self.prep)?, other(&self.then)?);
        Ok(Behaviors { main, prep, next: Vec::new(), then })
    }
}

/// Running a command again when its files change (`check`, `trace`, `run`, `eval`).
#[derive(clap::Args, Clone, Copy, Debug, Default)]
pub struct Watching {
    /// Re-run when FILE or a file it uses changes (--prep, --then, the files after FILE, a
    /// --robot file; a directory: the behavior files below it), clearing the terminal first.
    /// Errors in the files do not stop it; Ctrl-C stops.
    #[arg(long)]
    pub watch: bool,
}

impl Watching {
    /// Runs `command`; with `--watch`, again after each change of `files` or of the `--robot`
    /// file of `reading`, until Ctrl-C (`verb` says what it does again: `checking`).
    pub fn run<'a>(
        &self,
        verb: &'static str,
        files: impl IntoIterator<Item = &'a String>,
        reading: &Reading,
        mut command: impl FnMut() -> Result<(), Error>,
    ) -> Result<(), Error> {
        if !self.watch {
            return command();
        }
        super::watch::run(&super::watch::Plan::new(verb, files, reading.robot.as_deref())?, command)
    }
}

/// Where the robot starts, before kick-off (`run`: a beam) or placed by the monitor (`eval`).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct At {
    /// Where the robot starts: x, y in metres (world) and its heading in degrees [eval's
    /// default: -2 0 0; run: where the server puts it, unless given].
    #[arg(long, alias = "beam", num_args = 3, value_names = ["X", "Y", "YAW"], allow_negative_numbers = true)]
    pub at: Option<Vec<f64>>,
}

impl At {
    pub fn get(&self) -> Option<[f64; 3]> {
        self.at.as_ref().map(|a| [a[0], a[1], a[2]])
    }
}

/// A figure of a run's joints (`run`, `trace`).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct Figure {
    /// Draw target and measured angle per joint as an SVG figure (every joint that moves).
    #[arg(long, alias = "svg", value_name = "FILE.svg")]
    pub plot: Option<String>,
    /// Only these joints in the figure (and trace's table): names or aliases, comma-separated.
    #[arg(long, value_name = "NAME,NAME", value_delimiter = ',')]
    pub joints: Vec<String>,
}

/// How eval's runs start (`eval`, `compare`).
#[derive(clap::Args, Clone, Debug)]
pub struct Placement {
    #[command(flatten)]
    pub at: At,
    /// How each run starts [default: stand; for getup, face-down].
    #[arg(long, value_enum)]
    pub start: Option<mdlc::eval::Start>,
    /// The first run's seed; run k has seed + k - 1 (its start's yaw, ±2°, and how long the
    /// robot stands first, 0.5–0.7 s).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// How many runs, and how many servers at once (`eval`, `optimize`).
#[derive(clap::Args, Clone, Debug)]
pub struct Runs {
    /// How many runs [eval: 5; optimize: per candidate, 1].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=10000))]
    pub runs: Option<u32>,
    /// How many managed servers run at once (eval: runs; optimize: candidates) [default: the
    /// number of cores; 1 with --server HOST:PORT].
    #[arg(long, value_name = "N", value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=256))]
    pub jobs: Option<usize>,
}

pub fn parse_nonnegative_seconds(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && (0.0..=24.0 * 3600.0).contains(&v) => Ok(v),
        _ => Err(format!("`{s}` is not a time in seconds (a number ≥ 0, at most a day)")),
    }
}

pub fn parse_seconds(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 24.0 * 3600.0 => Ok(v),
        _ => Err(format!("`{s}` is not a duration in seconds (a positive number, at most a day)")),
    }
}

pub fn parse_share(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v > 0.0 && v <= 1.0 => Ok(v),
        _ => Err(format!("`{s}` is not a share of a range (a number in (0, 1])")),
    }
}

pub fn parse_param(s: &str) -> Result<Given, String> {
    let (name, text) = s.split_once('=').ok_or_else(|| format!("`{s}` is not NAME=VALUE"))?;
    let text = text.trim();
    // A Unicode minus (−, pasted from a document) is read as the ASCII one it stands for.
    let value: f64 = text.replace('\u{2212}', "-").parse().map_err(|_| format!("`{text}` is not a number"))?;
    if value.is_infinite() && !text.to_ascii_lowercase().contains("inf") {
        return Err(format!("`{text}` is too large: beyond ±1.8e308, the largest number there is"));
    }
    if !value.is_finite() {
        return Err(format!("`{text}` is not a finite number"));
    }
    let name = name.trim();
    if name.is_empty() {
        return Err("the parameter name is empty".into());
    }
    Ok(Given { name: name.to_string(), value })
}

/// The page that replays a run in 3D (`run`, `eval`, `trace`).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct Viewing {
    /// Write the page that replays the run: the robot in 3D, its joints' targets and angles,
    /// falls and phases, one HTML file that opens in any browser without a network (`mdlc view`
    /// makes it from a `--record FILE.json`; docs/viewer.md).
    #[arg(long, value_name = "FILE.html")]
    pub view: Option<String>,
}
