//! The `mdlc` command line. Argument parsing only; each subcommand lives in `cli/`.

#![cfg_attr(not(test), deny(clippy::unwrap_used))]

mod cli;

use clap::{Parser, Subcommand};
use cli::exit;
use mdlc::lower::Given;
use mdlc::syntax::{ast::Dialect, Lang};

/// mdlc: check and compile robot motion description languages (step scripts, slot XML,
/// Fourier XML and the FCPCodebase slot dialect).
#[derive(Parser)]
#[command(name = "mdlc", version, propagate_version = true, after_help = AFTER_HELP)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

const AFTER_HELP: &str = "A behavior is for the robot it names (robot=\"t1\" on the XML root, or a comment line
`# mdlc: robot(t1)`), else for the NAO; --robot overrides it. To begin:
  mdlc check examples/                 # check every example
  mdlc run examples/t1/stand.xml       # run one on a local simulated T1
`mdlc <COMMAND> --help` explains each command.";

#[derive(Subcommand)]
enum Command {
    /// Check behavior files against their robot and report each problem with its place in the
    /// file, what is wrong and how to fix it.
    ///
    /// Each file is checked for the robot it names (robot="t1" on the XML root, or a comment
    /// line `# mdlc: robot(t1)`), else for the NAO; --robot overrides both. A directory is
    /// searched for behavior files (.xml, .step), in name order. `mdlc explain CODE` tells
    /// more about a diagnostic.
    ///
    /// Exit status: 0 no errors (warnings allowed), 1 errors (or warnings with
    /// --deny warnings), 2 bad usage or an unreadable file.
    ///
    /// Examples:
    ///   mdlc check kick.xml
    ///   mdlc check examples/                  # every behavior file below examples/
    ///   mdlc check --format json walk.xml | jq .message
    ///   mdlc check --param A1=57.2 --param 0=30 walk.xml script.step
    ///   mdlc check --deny warnings --allow joint_limit_clamped get_up.xml
    #[command(verbatim_doc_comment)]
    Check {
        /// Files or directories to check; `-` reads standard input.
        #[arg(required = true, value_name = "FILE")]
        files: Vec<String>,
        #[command(flatten)]
        reading: Reading,
        /// Output format.
        #[arg(long, value_enum, default_value_t = cli::check::Format::Human)]
        format: cli::check::Format,
    },
    /// Check a behavior and compile it to a bytecode file (`.mdlb`, docs/bytecode.md) for its
    /// robot.
    ///
    /// The file records the robot (by name and a digest of its joints and sensors, checked when
    /// it is loaded) and the values of the parameters (--param), so `mdlc run`, `trace` and
    /// `disasm` take it without its source. It also maps each instruction to its place in the
    /// source, for `mdlc disasm`; --strip leaves that table out. A file with errors is not
    /// compiled.
    ///
    /// Exit status: 0 written, 1 the behavior has errors, 2 bad usage or a file that cannot be
    /// read or written.
    ///
    /// Examples:
    ///   mdlc build kick.xml                 # writes kick.mdlb
    ///   mdlc build walk.xml -o walk.mdlb --param A1=50
    ///   mdlc build kick.xml --strip         # smallest: no source table
    #[command(verbatim_doc_comment)]
    Build {
        /// The behavior to compile (`.xml`, `.step`); `-` reads standard input (then give -o).
        #[arg(value_name = "FILE")]
        file: String,
        #[command(flatten)]
        reading: Reading,
        /// Where to write the bytecode (default: FILE with the extension `.mdlb`).
        #[arg(short, long, value_name = "FILE")]
        output: Option<String>,
        /// Leave out the source table (pc → place in the source) that `mdlc disasm` shows.
        #[arg(long)]
        strip: bool,
    },
    /// Write a behavior mirrored, left for right: the same file with the other side's joints
    /// and the re-signed angles of the robot's mirror table (docs/language.md, "Left and
    /// right"); comments, layout and parameters stay. What `mirror="true"` runs, as text.
    ///
    /// Exit status: 0 written, 1 the behavior has errors, 2 bad usage, a robot without a mirror
    /// table, a file that already runs mirrored, or a file that cannot be read or written.
    ///
    /// Examples:
    ///   mdlc mirror examples/nao/side_walk_left.xml -o side_walk_right.xml
    ///   mdlc mirror tests/data/fcpcodebase/common/Dive_Left.xml     # FCP's Dive_Right, move for move
    #[command(verbatim_doc_comment)]
    Mirror {
        /// The behavior to mirror (`.xml`, `.step`); `-` reads standard input.
        #[arg(value_name = "FILE")]
        file: String,
        #[command(flatten)]
        reading: Reading,
        /// Where to write it (default: standard output).
        #[arg(short, long, value_name = "FILE")]
        output: Option<String>,
    },
    /// Print the bytecode of a behavior, one instruction a line (docs/bytecode.md).
    ///
    /// From a source file: compiled for its robot, each instruction beside the source line it
    /// comes from. From a `.mdlb`: verified first, for the robot it was built for (a --robot
    /// that differs is refused).
    ///
    /// Examples:
    ///   mdlc disasm kick.xml
    ///   mdlc disasm kick.mdlb
    #[command(verbatim_doc_comment)]
    Disasm {
        #[command(flatten)]
        input: Input,
    },
    /// Run a behavior offline on an ideal joint plant and write its target and actual angles.
    ///
    /// Each joint turns at the engine's velocity command within its range and maximum speed,
    /// starting from the zero pose; sensors read zero. Without --duration the run stops when the
    /// behavior finishes (at most 10 s). No server is needed. A `.mdlb` runs for the robot it
    /// was built for. Without --csv and --svg it prints a table on standard output: per
    /// commanded joint the range of its target, its fastest change and its last value.
    ///
    /// Examples:
    ///   mdlc trace kick.xml
    ///   mdlc trace kick.xml --svg kick.svg --joints RKnee,RAnkle1
    ///   mdlc trace walk.xml --duration 3 --csv walk.csv --svg walk.svg
    #[command(verbatim_doc_comment)]
    Trace {
        #[command(flatten)]
        input: Input,
        /// Seconds of behavior time to run.
        #[arg(long, value_name = "S", value_parser = parse_seconds)]
        duration: Option<f64>,
        /// How many times to run the behavior, at least 1 (a periodic one repeats until --duration).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
        repeat: Option<u32>,
        /// Write every tick as CSV (time, and per active joint target, actual angle, command).
        #[arg(long, value_name = "FILE")]
        csv: Option<String>,
        /// Draw target and actual angle per joint as an SVG figure (every joint that moves).
        #[arg(long, value_name = "FILE")]
        svg: Option<String>,
        /// Only these joints in the figure and the table (names or aliases, comma-separated).
        #[arg(long, value_name = "NAME,NAME", value_delimiter = ',')]
        joints: Vec<String>,
    },
    /// Run a behavior on a robot in a physics simulation server and summarise what the robot did.
    ///
    /// The summary goes to standard output (--format json: one JSON object, its fields in
    /// docs/servers.md); on a terminal a progress line on standard error shows the run. Usage
    /// errors (such as a robot without the gains its control needs) are reported before the
    /// file's diagnostics, and a file with errors stops the run before any server starts.
    ///
    /// mdlc starts a local server itself: rcssservermj (from the project's Python environment,
    /// made by scripts/setup-python), or with --server simspark SimSpark rcssserver3d, the
    /// NAO's (built once by scripts/setup-simspark); it runs the behavior on it as fast as the
    /// server goes (not in real time; --realtime paces it) and stops it. With --server
    /// HOST:PORT it connects to a server you run (--protocol simspark for a SimSpark, whose
    /// --monitor port gives the summary ground truth). The robot is the one the file names
    /// (robot="t1"), else the NAO (on rcssservermj its MJCF model, robots/nao0, which mdlc
    /// hands to the server); --robot overrides it.
    ///
    /// Exit status: 0 done, 1 the behavior has errors, 2 bad usage, an output file that cannot be
    /// written, or a robot the server does not run, 3 the server could not be started or reached,
    /// or died; 130 stopped by Ctrl-C.
    ///
    /// Examples:
    ///   mdlc run examples/t1/stand.xml --duration 10
    ///   mdlc run examples/t1/wave.xml --control velocity --record wave.csv --plot wave.svg
    ///   mdlc run examples/k1/stand.xml --robot k1 --format json
    ///   mdlc run examples/nao/pfs_forward_walk.xml --duration 12
    ///   mdlc run examples/nao/pfs_forward_walk.xml --server simspark --beam -10 0 0
    ///   mdlc run walk.xml --robot nao --server 127.0.0.1:3100 --protocol simspark --monitor 127.0.0.1:3200
    #[command(verbatim_doc_comment)]
    Run {
        #[command(flatten)]
        input: Input,
        #[command(flatten)]
        on: On,
        /// A behavior to run first (e.g. a stand that brings the robot to the walk's first pose).
        #[arg(long, value_name = "FILE")]
        prep: Option<String>,
        /// A behavior that takes over when this one ends by itself, from where it left the
        /// robot, as a team's agent goes on to its next behavior (e.g. a stand after a get-up).
        #[arg(long, value_name = "FILE")]
        then: Option<String>,
        /// SimSpark: the monitor port of the server at --server, for ground truth (the torso's
        /// path, height and falls) in the summary; the managed SimSpark's is used without it.
        #[arg(long, value_name = "HOST:PORT")]
        monitor: Option<String>,
        /// How many times to run the behavior, at least 1 (a gait: how many cycles).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
        repeat: Option<u32>,
        /// Seconds of behavior time to run, from the main behavior's start; after it ends the
        /// robot holds its pose (or --then runs).
        #[arg(long, value_name = "S", value_parser = parse_seconds)]
        duration: Option<f64>,
        /// Place the robot before kick-off: x, y in metres, θ in degrees.
        #[arg(long, num_args = 3, value_names = ["X", "Y", "THETA"], allow_negative_numbers = true)]
        beam: Option<Vec<f64>>,
        /// Write every cycle: time, per joint target, angle and command, gyro, acc, torso pose,
        /// foot forces (`.csv` or `.jsonl`).
        #[arg(long, value_name = "FILE")]
        record: Option<String>,
        /// Draw target and measured angle per joint as an SVG figure (every joint that moves).
        #[arg(long, value_name = "FILE.svg")]
        plot: Option<String>,
        /// Only these joints in the --plot figure (names or aliases, comma-separated).
        #[arg(long, value_name = "NAME,NAME", value_delimiter = ',')]
        joints: Vec<String>,
        /// How to print the summary on standard output: lines, or one JSON object.
        #[arg(long, value_enum, default_value_t = cli::run::Format::Human)]
        format: cli::run::Format,
    },
    /// Measure what a behavior achieves: run it N times from a defined start and report the
    /// thesis's measures (§7.9) as mean ± sd, with every run's value.
    ///
    /// Metrics (docs/eval.md says how each is computed):
    ///   walk   forward velocity (eq. B.1), m/s, from --from s (default 2) to the end
    ///   side   lateral velocity (eq. B.1), m/s, positive to the robot's left
    ///   turn   angular velocity, deg/s, positive counter-clockwise
    ///   kick   distance the ball travels from the foot to where it stops, m
    ///   catch  time to fall (eq. 7.37), s
    ///   getup  time from lying (placed face down, or face up) to standing, s
    ///   fitness  the thesis's eq. 7.1 (lower is better): distance to a ball 4 m ahead (--ball)
    ///            plus the torso oscillation in rad/s, until the robot is within 0.2 m of it
    /// Every run also reports falls, the torso average oscillation (eq. B.2) and its start.
    ///
    /// mdlc starts --jobs local servers (default: one per core; rcssservermj, or SimSpark with
    /// --server simspark) and runs the runs on them in parallel; each server keeps one agent
    /// connection for its runs, and its monitor port places the robot (and the ball) before
    /// each. Runs differ by their seed: the start's yaw (±2°) and how long the robot stands
    /// first (0.5–0.7 s). Ground truth is rcssservermj's own torso pose and its monitor stream
    /// (the ball); on SimSpark the monitor's scene graph, and a run in which the server moved
    /// the robot or the ball by itself is refused (docs/eval.md). With --server HOST:PORT and
    /// --monitor HOST:PORT it runs on a server you run.
    ///
    /// Exit status: 0 measured, 1 the behavior has errors, 2 bad usage, 3 a server could not be
    /// started, reached or died; 130 stopped by Ctrl-C.
    ///
    /// Examples:
    ///   mdlc eval examples/nao/pfs_forward_walk.xml --metric walk --runs 10
    ///   mdlc eval examples/nao/pfs_forward_walk.xml --metric walk --param kp=4 --format json
    ///   mdlc eval examples/nao/turn_left.xml --metric turn --plot turn.svg
    ///   mdlc eval examples/nao/pfs_forward_walk.xml --metric walk --server simspark --param kp=3
    ///   mdlc eval walk.xml --metric walk --protocol simspark --server 127.0.0.1:3100 --monitor 127.0.0.1:3200
    #[command(verbatim_doc_comment)]
    Eval {
        #[command(flatten)]
        input: Input,
        /// What to measure.
        #[arg(long, value_enum)]
        metric: MetricArg,
        /// How many runs.
        #[arg(long, value_name = "N", default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=10000))]
        runs: u32,
        /// How many servers run at once (default: the number of cores); 1 with --server.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=64))]
        jobs: Option<u64>,
        #[command(flatten)]
        on: On,
        /// The server's monitor (trainer) port: needed with --server.
        #[arg(long, value_name = "HOST:PORT")]
        monitor: Option<String>,
        /// A behavior to run first in every run (e.g. a stand that brings the robot to the
        /// walk's first pose, or a fall before a get-up).
        #[arg(long, value_name = "FILE")]
        prep: Option<String>,
        /// A behavior that takes over when this one ends by itself, from where it left the
        /// robot (e.g. a stand after a get-up, which must then keep the robot up).
        #[arg(long, value_name = "FILE")]
        then: Option<String>,
        /// Seconds of behavior time per run (default: walk, side, turn 12; kick 8; catch 5;
        /// getup 15), from the main behavior's start. After it ends the robot holds its pose
        /// (or --then runs).
        #[arg(long, value_name = "S", value_parser = parse_seconds)]
        duration: Option<f64>,
        /// Gaits are measured from this many seconds into the behavior (default 2).
        #[arg(long, value_name = "S", value_parser = parse_nonnegative_seconds, allow_negative_numbers = true)]
        from: Option<f64>,
        /// How each run starts (default: stand; getup: face-down).
        #[arg(long, value_enum)]
        start: Option<cli::eval::Start>,
        /// Where the robot starts: x, y in metres (world) and its heading in degrees.
        #[arg(long, num_args = 3, value_names = ["X", "Y", "YAW"], allow_negative_numbers = true, default_values_t = [-2.0, 0.0, 0.0])]
        at: Vec<f64>,
        /// Where the ball starts for a kick, in the robot's frame at its start: metres forward
        /// and to the left of the torso centre (default: before the NAO's right foot, 0.24 -0.055
        /// on rcssservermj, whose ball has a 0.11 m radius; 0.17 -0.055 on SimSpark).
        #[arg(long, num_args = 2, value_names = ["FORWARD", "LEFT"], allow_negative_numbers = true)]
        ball: Option<Vec<f64>>,
        /// The first run's seed; run k has seed + k - 1.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Parameter values as one JSON object, `{"kp": 4.5, "kd": 0.2}` (as --param gives
        /// them one by one; what `mdlc optimize` sends each evaluation).
        #[arg(long = "params", value_name = "JSON")]
        params_json: Option<String>,
        /// How to print the result: a table, or one JSON object (fields in docs/eval.md).
        #[arg(long, value_enum, default_value_t = cli::eval::Format::Human)]
        format: cli::eval::Format,
        /// Draw every run: the path in the ground plane and the measure over time (SVG).
        #[arg(long, value_name = "FILE.svg")]
        plot: Option<String>,
    },
    /// Search the values of a behavior's parameters that do best by a measure of `mdlc eval`
    /// or the thesis's fitness (eq. 7.1), by hill climbing, a genetic algorithm or CMA-ES.
    ///
    /// The searched parameters are those the file declares with a range (<param name value min
    /// max>); --space FILE.toml narrows ranges, fixes values or chooses which. Each candidate is
    /// run --runs times (`mdlc eval --params`, on its own managed server, rcssservermj or
    /// --server simspark, --jobs at once) and
    /// scored by its worst run (or the mean, --aggregate mean); a fall costs --fall-penalty.
    /// Lower scores are better: a measure that is better high (walk, side, turn, kick, catch)
    /// is scored negated.
    ///
    /// Algorithms (settings of the thesis's Tables 7.3, 7.5, 7.10; docs/optimize.md):
    ///   hc     hill climbing: the current candidate and 20 neighbours (each parameter moved by
    ///          up to ±10 % of its range) per step
    ///   ga     genetic algorithm: population 100, elite 10, roulette, scattered crossover 0.8,
    ///          uniform mutation 0.5; 300 generations unless --budget or --time
    ///   cmaes  CMA-ES: 4 + 3 ln n candidates per generation, step size 0.3 of every range
    ///          (--sigma); its first candidate is the file's values
    ///
    /// The search directory (--dir, default FILE-STEM.optimize) holds evals.csv (every
    /// evaluation: parameters, each run's value, score), state.json, fitness.svg (best and mean
    /// per generation) and settings.json. Stop it with Ctrl-C; --resume DIR goes on where it
    /// stopped, evaluating nothing twice and losing nothing. --out writes the best values back
    /// into the behavior's text, with a comment saying how they were found.
    ///
    /// Exit status: 0 done (budget or time), 1 the behavior has errors, 2 bad usage or a bad
    /// file, space or directory, 3 an evaluation failed (a server could not be started or died
    /// three times), 130 stopped by Ctrl-C (continue with --resume).
    ///
    /// Examples:
    ///   mdlc optimize examples/nao/side_walk_left.xml --metric side --algorithm hc --budget 42
    ///   mdlc optimize walk.xml --metric fitness --algorithm ga --time 2h --runs 3 --out best.xml
    ///   mdlc optimize walk.xml --metric walk --algorithm cmaes --space walk-space.toml --budget 200
    ///   mdlc optimize walk.xml --metric walk --algorithm ga --init start --time 2h --runs 2
    ///   mdlc optimize --resume walk.optimize --out walk-best.xml
    ///   mdlc optimize walk.xml --metric walk --algorithm ga --cluster ray://127.0.0.1:10001 --jobs 8
    #[command(verbatim_doc_comment)]
    Optimize(cli::optimize::Args),
    /// Start a server as `run` and `eval` start theirs, for your own agents and monitors, until
    /// Ctrl-C (or until it exits).
    ///
    /// It prints one line on standard output: the server, its pid, and where agents and
    /// monitors connect (free loopback ports, sync mode, as fast as it goes unless
    /// --realtime). Give those to `mdlc run` and `mdlc eval` as --server HOST:PORT --monitor
    /// HOST:PORT (with --protocol simspark for SimSpark), or to any other client.
    ///
    /// Exit status: 0 stopped by Ctrl-C, 3 the server could not be started or exited.
    ///
    /// Examples:
    ///   mdlc server simspark
    ///   mdlc server rcssservermj --realtime
    #[command(verbatim_doc_comment)]
    Server {
        /// Which server.
        #[arg(value_enum)]
        kind: cli::optimize::ServerArg,
        /// Pace it in real time (20 ms per cycle, not waiting for agents).
        #[arg(long)]
        realtime: bool,
    },
    /// Compare the model with SimSpark on the same commands, window by window.
    ///
    /// Runs a behavior once on one server (from eval's start: placed, settled, its seed), then
    /// sends its commands again, cycle by cycle and whatever the robot does, on the other from
    /// the same start, and prints how far apart the two robots' joints (RMS over the commanded
    /// joints, the worst joint) and torsos (height, tilt from upright, distance moved) are.
    ///
    /// Both servers are managed (SimSpark built by scripts/setup-simspark); the NAO is driven
    /// by velocities on both (rcssservermj's velocity servo). docs/robots.md gives what was
    /// measured.
    ///
    /// Exit status: 0 compared, 1 the behavior has errors, 2 bad usage, 3 a server could not be
    /// started or died; 130 stopped by Ctrl-C.
    ///
    /// Examples:
    ///   mdlc compare examples/nao/pfs_forward_walk_simspark.xml --duration 6
    ///   mdlc compare examples/nao/kick.xml --from rcssservermj --window 0.2 --format json
    #[command(verbatim_doc_comment)]
    Compare {
        #[command(flatten)]
        input: Input,
        /// The server whose run's commands are sent again on the other.
        #[arg(long, value_enum, default_value_t = cli::optimize::ServerArg::Simspark)]
        from: cli::optimize::ServerArg,
        /// A behavior to run first (as `mdlc eval --prep`).
        #[arg(long, value_name = "FILE")]
        prep: Option<String>,
        /// A behavior that takes over when this one ends (as `mdlc eval --then`).
        #[arg(long, value_name = "FILE")]
        then: Option<String>,
        /// Seconds of behavior time.
        #[arg(long, value_name = "S", default_value = "6", value_parser = parse_seconds)]
        duration: f64,
        /// How the run starts.
        #[arg(long, value_enum, default_value_t = cli::eval::Start::Stand)]
        start: cli::eval::Start,
        /// Where the robot starts: x, y in metres (world) and its heading in degrees.
        #[arg(long, num_args = 3, value_names = ["X", "Y", "YAW"], allow_negative_numbers = true, default_values_t = [-2.0, 0.0, 0.0])]
        at: Vec<f64>,
        /// The run's seed (its start's yaw and standing time, as eval's).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The length of each window of the comparison, s.
        #[arg(long, value_name = "S", default_value = "0.5", value_parser = parse_seconds)]
        window: f64,
        /// How to print the result: a table, or one JSON object.
        #[arg(long, value_enum, default_value_t = cli::eval::Format::Human)]
        format: cli::eval::Format,
    },
    /// Show a robot model: joint ids, names, ranges, speeds and the sensors expressions may read.
    ///
    /// Examples:
    ///   mdlc robot t1
    ///   mdlc robot nao4 --format json | jq '.joints[].names[0]'
    #[command(verbatim_doc_comment)]
    Robot {
        /// A built-in name (nao, nao0..nao4, t1, k1) or a robot TOML file.
        #[arg(default_value = mdlc::target::DEFAULT)]
        robot: String,
        /// Output format: a table, or one JSON object.
        #[arg(long, value_enum, default_value_t = cli::robot::Format::Human)]
        format: cli::robot::Format,
    },
    /// Explain a diagnostic code: what it means, an example and how to fix it (from
    /// docs/diagnostics.md).
    ///
    /// The code may be given whole (`mdl::check::joint_limit`), without `mdl::`, or by its last
    /// part when only one code has it (`joint_limit`).
    ///
    /// Examples:
    ///   mdlc explain mdl::check::joint_limit
    ///   mdlc explain unknown_joint
    #[command(verbatim_doc_comment)]
    Explain {
        /// The diagnostic code, as printed in brackets or on the first line of a diagnostic.
        code: String,
    },
}

/// How to read behavior files (shared by every subcommand that reads them).
#[derive(clap::Args)]
struct Reading {
    /// Robot model: a built-in name (nao, nao0..nao4, t1, k1), a robot TOML file, or a custom
    /// rcssservermj model directory (robot.xml and robot.toml). Overrides the robot the file
    /// names (robot="t1" on the XML root, `# mdlc: robot(t1)` in a comment) [default: the
    /// file's robot, else nao].
    #[arg(long, value_name = "ROBOT")]
    robot: Option<String>,
    /// When to color diagnostics (auto: when standard error is a terminal and NO_COLOR is unset).
    #[arg(long, value_enum, default_value_t = cli::check::Color::Auto)]
    color: cli::check::Color,
    /// Force the language instead of detecting it (a `*.xml` file, or one starting with `<`, is
    /// XML, its root `type` says which; anything else is a step script).
    #[arg(long, value_enum)]
    lang: Option<LangArg>,
    /// Force the slot dialect instead of detecting it from the root element.
    #[arg(long, value_enum)]
    dialect: Option<DialectArg>,
    /// Give a parameter a value: `NAME=VALUE` for `$NAME`, `3=VALUE` or `p3=VALUE` for `p3`. A
    /// name the behavior does not have, or a value outside its declared range, is an error.
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = parse_param)]
    params: Vec<Given>,
    /// Hide the warnings with this code (in full, `mdl::check::speed_limit`, or its last part,
    /// `speed_limit`), or all of them (`warnings`). A file's `mdlc: warn(...)` or `deny(...)`
    /// overrides it. Errors cannot be allowed.
    #[arg(long, value_name = "CODE")]
    allow: Vec<String>,
    /// Show the warnings with this code (every instance of one that is summarised by default).
    #[arg(long, value_name = "CODE")]
    warn: Vec<String>,
    /// Make the warnings with this code errors, or all of them (`--deny warnings`). A file's
    /// `mdlc: allow(...)` or `warn(...)` overrides it.
    #[arg(long, value_name = "CODE")]
    deny: Vec<String>,
    /// The old spelling of `--deny warnings`.
    #[arg(long, hide = true)]
    deny_warnings: bool,
    /// Show every instance of a warning that is summarised once per file (clamped targets).
    #[arg(long)]
    verbose: bool,
}

impl Reading {
    /// The robot `--robot` names, if given.
    fn robot(&self) -> Result<Option<mdlc::robot::Robot>, i32> {
        self.robot.as_deref().map(cli::load_robot).transpose().map_err(|e| {
            report(&e);
            exit::USAGE
        })
    }

    fn options(&self) -> Result<mdlc::driver::Options, i32> {
        let mut deny = self.deny.clone();
        if self.deny_warnings {
            deny.push(mdlc::lint::WARNINGS.to_string());
        }
        let levels = mdlc::lint::Levels::from_args(&self.allow, &self.warn, &deny).map_err(|e| {
            report(&e.to_string());
            exit::USAGE
        })?;
        Ok(mdlc::driver::Options {
            lang: self.lang.map(LangArg::lang),
            dialect: self.dialect.map(DialectArg::dialect),
            params: self.params.clone(),
            levels,
            verbose: self.verbose,
            file_name: None,
        })
    }
}

/// A behavior file and how to read it (shared by build, disasm, trace and run).
#[derive(clap::Args)]
struct Input {
    /// A behavior (`.xml`, `.step`, or a compiled `.mdlb`); `-` reads standard input.
    #[arg(value_name = "FILE")]
    file: String,
    #[command(flatten)]
    reading: Reading,
}

impl Input {
    fn source(&self) -> Result<cli::Source, i32> {
        let robot = self.reading.robot()?;
        cli::Source::read(&self.file, robot, self.reading.options()?, self.reading.color)
    }

    /// Another file read the same way, for the same robot.
    fn source_for(&self, file: &str, robot: mdlc::robot::Robot) -> Result<cli::Source, i32> {
        cli::Source::read(file, Some(robot), self.reading.options()?, self.reading.color)
    }
}

/// Which server, and how the agent takes part in it: the options `run` and `eval` share.
#[derive(clap::Args)]
struct On {
    /// The server: rcssservermj or simspark, which mdlc starts itself (SimSpark once
    /// scripts/setup-simspark has built it), or HOST:PORT, a server you run (its protocol is
    /// --protocol's). Default: the robot's own server (every built-in robot: rcssservermj).
    #[arg(long, value_name = "rcssservermj|simspark|HOST:PORT")]
    server: Option<String>,
    /// The protocol of the server at --server HOST:PORT: rcssmj (rcssservermj; every built-in
    /// robot) or simspark (SimSpark rcssserver3d; the NAOs). Without --server: the server mdlc
    /// starts (as --server rcssservermj or simspark).
    #[arg(long, value_enum)]
    protocol: Option<ProtocolArg>,
    /// Run the managed server in real time (20 ms per cycle) instead of as fast as it goes.
    #[arg(long)]
    realtime: bool,
    /// Team name to join with (one token: no spaces or parentheses). The first team to join
    /// plays on the left; a server takes at most two.
    #[arg(long, default_value = "mdlc")]
    team: String,
    /// Uniform number (rcssservermj 1..99, SimSpark 0..11, 0 lets SimSpark choose).
    #[arg(long, default_value_t = 1)]
    unum: u32,
    /// position: the server's PD tracks the target and its velocity; velocity: the agent's PID
    /// (eq. 5.8) output ω as the target velocity (kp = 0). Default: as the robot file says
    /// (the T1 and K1: position; the NAO: velocity, as SimSpark drives it). SimSpark takes
    /// velocities only.
    #[arg(long, value_enum)]
    control: Option<ControlArg>,
    /// No perception for this many seconds means the server is gone.
    #[arg(long, value_name = "S", default_value = "10", value_parser = parse_seconds)]
    timeout: f64,
}

impl On {
    fn options(&self) -> mdlc::agent::Options {
        mdlc::agent::Options {
            team: self.team.clone(),
            unum: self.unum,
            beam: None,
            control: self.control.map(|c| match c {
                ControlArg::Position => mdlc::agent::Control::Position,
                ControlArg::Velocity => mdlc::agent::Control::Velocity,
            }),
            duration: None,
            timeout: std::time::Duration::from_secs_f64(self.timeout),
        }
    }

    /// The behavior, its `--prep` and its `--then`, for the file's robot on the server asked for.
    fn behaviors(&self, input: &Input, prep: Option<String>, then: Option<String>) -> Result<cli::Behaviors, i32> {
        let mut main = input.source()?;
        self.robot_for(&mut main)?;
        let other = |f: Option<String>| f.map(|f| input.source_for(&f, main.robot.clone())).transpose();
        let (prep, then) = (other(prep)?, other(then)?);
        Ok(cli::Behaviors { main, prep, then })
    }

    /// A server mdlc starts, named by --server.
    fn managed(&self) -> Option<mdlc::server::Kind> {
        self.server.as_deref().and_then(mdlc::server::Kind::from_name)
    }

    /// --server HOST:PORT: a server you run.
    fn address(&self) -> Option<String> {
        self.server.clone().filter(|_| self.managed().is_none())
    }

    /// The file's robot on the server asked for (the robot's default server without
    /// --protocol or a --server that names one).
    fn robot_for(&self, source: &mut cli::Source) -> Result<(), i32> {
        let given = self.protocol.map(|p| match p {
            ProtocolArg::Rcssmj => mdlc::robot::Protocol::Rcssmj,
            ProtocolArg::Simspark => mdlc::robot::Protocol::Simspark,
        });
        let named = self.managed().map(mdlc::server::Kind::protocol);
        if let (Some(g), Some(n)) = (given, named) {
            if g != n {
                cli::report(&format!(
                    "--server {} speaks the {} protocol, not --protocol {}: leave --protocol out",
                    self.server.as_deref().unwrap_or(""),
                    n.name(),
                    g.name()
                ));
                return Err(cli::exit::USAGE);
            }
        }
        let Some(wanted) = named.or(given) else { return Ok(()) };
        match source.robot.on(wanted) {
            Ok(r) => {
                source.robot = r;
                Ok(())
            }
            Err(e) => {
                cli::report(&format!("{e}: name another robot in the file or with --robot, or leave --protocol out"));
                Err(cli::exit::USAGE)
            }
        }
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub(crate) enum MetricArg {
    Walk,
    Side,
    Turn,
    Kick,
    Catch,
    Getup,
    Fitness,
}

impl MetricArg {
    pub(crate) fn metric(self) -> mdlc::eval::Metric {
        use mdlc::eval::Metric;
        match self {
            MetricArg::Walk => Metric::Walk,
            MetricArg::Side => Metric::Side,
            MetricArg::Turn => Metric::Turn,
            MetricArg::Kick => Metric::Kick,
            MetricArg::Catch => Metric::Catch,
            MetricArg::Getup => Metric::Getup,
            MetricArg::Fitness => Metric::Fitness,
        }
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ProtocolArg {
    /// rcssservermj (MuJoCo): every built-in robot
    Rcssmj,
    /// SimSpark rcssserver3d: the NAOs
    Simspark,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ControlArg {
    Position,
    Velocity,
}

#[allow(clippy::too_many_arguments)]
fn run_command(
    input: Input,
    on: On,
    beam: Option<Vec<f64>>,
    prep: Option<String>,
    then: Option<String>,
    monitor: Option<String>,
    repeat: Option<u32>,
    duration: Option<f64>,
    record: Option<String>,
    plot: Option<String>,
    joints: Vec<String>,
    format: cli::run::Format,
) -> i32 {
    let behaviors = match on.behaviors(&input, prep, then) {
        Ok(b) => b,
        Err(code) => return code,
    };
    let mut options = on.options();
    options.beam = beam.map(|b| mdlc::net::Beam { x: b[0], y: b[1], theta: b[2] });
    options.duration = duration;
    let args = cli::run::Args { server: on.address(), monitor, realtime: on.realtime, repeat, duration, options, record, plot, format, joints };
    cli::run::run(&behaviors, args)
}

/// `mdlc compare`: the behaviors for the robot on the server the commands come from; both runs
/// drive the NAO by velocities.
fn compare_command(input: Input, from: cli::optimize::ServerArg, [prep, then]: [Option<String>; 2], duration: f64, settings: cli::compare::Settings) -> i32 {
    let on = On {
        server: Some(from.kind().name().to_string()),
        protocol: None,
        realtime: false,
        team: "mdlc".to_string(),
        unum: 1,
        control: Some(ControlArg::Velocity),
        timeout: 10.0,
    };
    match on.behaviors(&input, prep, then) {
        Ok(behaviors) => cli::compare::run(&behaviors, from.kind(), on.options(), duration, settings),
        Err(code) => code,
    }
}

fn eval_command(input: Input, on: &On, [prep, then]: [Option<String>; 2], ball: Option<Vec<f64>>, mut args: cli::eval::Args) -> i32 {
    let behaviors = match on.behaviors(&input, prep, then) {
        Ok(b) => b,
        Err(code) => return code,
    };
    // Before the NAO's right foot; the balls differ (rcssservermj.md §6: 0.11 m radius; SimSpark
    // 0.042 m).
    let simspark = behaviors.main.robot.server.protocol == mdlc::robot::Protocol::Simspark;
    let default = if args.metric == mdlc::eval::Metric::Fitness {
        [mdlc::eval::FITNESS_BALL, 0.0]
    } else if simspark {
        [0.17, -0.055]
    } else {
        [0.24, -0.055]
    };
    args.ball = ball.map_or(default, |b| [b[0], b[1]]);
    cli::eval::run(&behaviors, args)
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum LangArg {
    /// step script (seed Appendix C.1)
    Step,
    /// slot XML with sine interpolation (seed C.2) or the FCP dialect
    Slot,
    /// Fourier XML (seed C.3)
    Fourier,
    /// omnidirectional walk XML (the CPG of thesis §6.4)
    Odw,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum DialectArg {
    /// the thesis's slot XML: delta in ms, sine interpolation
    Seed,
    /// FCPCodebase: delta in s, FCP joint ids, linear interpolation
    Fcp,
}

impl LangArg {
    fn lang(self) -> Lang {
        match self {
            LangArg::Step => Lang::Step,
            LangArg::Slot => Lang::Slot,
            LangArg::Fourier => Lang::Fourier,
            LangArg::Odw => Lang::Odw,
        }
    }
}

impl DialectArg {
    fn dialect(self) -> Dialect {
        match self {
            DialectArg::Seed => Dialect::Seed,
            DialectArg::Fcp => Dialect::Fcp,
        }
    }
}

pub(crate) fn parse_nonnegative_seconds(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && (0.0..=24.0 * 3600.0).contains(&v) => Ok(v),
        _ => Err(format!("`{s}` is not a time in seconds (a number ≥ 0, at most a day)")),
    }
}

pub(crate) fn parse_seconds(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 24.0 * 3600.0 => Ok(v),
        _ => Err(format!("`{s}` is not a duration in seconds (a positive number, at most a day)")),
    }
}

pub(crate) fn parse_share(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v > 0.0 && v <= 1.0 => Ok(v),
        _ => Err(format!("`{s}` is not a share of a range (a number in (0, 1])")),
    }
}

fn parse_param(s: &str) -> Result<Given, String> {
    let (name, value) = s.split_once('=').ok_or_else(|| format!("`{s}` is not NAME=VALUE"))?;
    let value: f64 = value.trim().parse().map_err(|_| format!("`{value}` is not a number"))?;
    if !value.is_finite() {
        return Err(format!("`{value}` is not a finite number"));
    }
    let name = name.trim();
    if name.is_empty() {
        return Err("the parameter name is empty".into());
    }
    Ok(Given { name: name.to_string(), value })
}

fn report(e: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "error: {e}");
}

fn main() {
    let cli = Cli::parse();
    let code = match cli.command {
        Command::Check { files, reading, format } => match reading.robot().and_then(|r| Ok((r, reading.options()?))) {
            Ok((robot, options)) => cli::check::run(cli::check::Args { files, robot, options, format, color: reading.color }),
            Err(code) => code,
        },
        Command::Run { input, on, prep, then, monitor, repeat, duration, beam, record, plot, joints, format } => {
            run_command(input, on, beam, prep, then, monitor, repeat, duration, record, plot, joints, format)
        }
        Command::Eval { mut input, metric, runs, jobs, on, monitor, prep, then, duration, from, start, at, ball, seed, params_json, format, plot } => {
            if let Some(json) = params_json {
                match cli::eval::params_json(&json, &input.reading.params) {
                    Ok(given) => input.reading.params.extend(given),
                    Err(e) => {
                        report(&e);
                        std::process::exit(exit::USAGE);
                    }
                }
            }
            let args = cli::eval::Args {
                metric: metric.metric(),
                runs,
                jobs: jobs.map(|j| j as usize),
                server: on.address(),
                monitor,
                realtime: on.realtime,
                options: on.options(),
                duration,
                from,
                start,
                at: [at[0], at[1], at[2]],
                ball: [0.0; 2],
                seed,
                format,
                plot,
            };
            eval_command(input, &on, [prep, then], ball, args)
        }
        Command::Optimize(args) => cli::optimize::run(args),
        Command::Server { kind, realtime } => cli::run::serve(kind.kind(), realtime),
        Command::Compare { input, from, prep, then, duration, start, at, seed, window, format } => {
            compare_command(input, from, [prep, then], duration, cli::compare::Settings { start, at: [at[0], at[1], at[2]], seed, window, format })
        }
        Command::Mirror { file, reading, output } => match (Input { file, reading }).source() {
            Ok(source) => cli::mirror::run(&source, output.as_deref()),
            Err(code) => code,
        },
        Command::Build { file, reading, output, strip } => match (Input { file, reading }).source() {
            Ok(source) => cli::build::run(&source, output.as_deref(), strip),
            Err(code) => code,
        },
        Command::Disasm { input } => match input.source() {
            Ok(source) => cli::disasm::run(&source),
            Err(code) => code,
        },
        Command::Trace { input, duration, repeat, csv, svg, joints } => match input.source() {
            Ok(source) => cli::trace::run(&source, &cli::trace::Args { duration, repeat, csv, svg, joints }),
            Err(code) => code,
        },
        Command::Explain { code } => cli::explain::run(&code),
        Command::Robot { robot, format } => match cli::load_robot(&robot) {
            Ok(r) => cli::robot::run(&r, format),
            Err(e) => {
                report(&e);
                exit::USAGE
            }
        },
    };
    std::process::exit(code);
}
