//! The `mdlc` command line. Argument parsing only; each subcommand lives in `cli/`.

#![cfg_attr(not(test), deny(clippy::unwrap_used))]

mod cli;

use clap::{Parser, Subcommand};
use cli::args::{parse_nonnegative_seconds, parse_seconds, At, Figure, Input, On, Placement, Reading, Runs, Sequence};
use cli::report;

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
        /// Output format: rustc-like text with source snippets, or one JSON object per
        /// diagnostic per line (schema: docs/diagnostics.md).
        #[arg(long, value_enum, default_value_t = cli::Format::Human)]
        format: cli::Format,
        #[command(flatten)]
        watch: cli::args::Watching,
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
    /// starting from the zero pose; sensors read zero. Each phase starts a joint from its
    /// measured (here: the plant's) angle, as on SimSpark; `mdlc run` on rcssservermj starts it
    /// from its last target (docs/semantics.md). Without --duration the run stops when the
    /// behavior finishes (at most 10 s). No server is needed. A `.mdlb` runs for the robot it
    /// was built for. Without --record and --plot it prints a table on standard output: per
    /// commanded joint the range of its target, the fastest its target moves (which the joint,
    /// limited to its maximum speed, may not follow) and its last value.
    ///
    /// Examples:
    ///   mdlc trace kick.xml
    ///   mdlc trace kick.xml --plot kick.svg --joints RKnee,RAnkle1
    ///   mdlc trace walk.xml --duration 3 --record walk.csv --plot walk.svg
    ///   mdlc trace kick.xml --format json > kick.json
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
        /// Write every tick as CSV (`.csv`: time, and per active joint target, actual angle,
        /// command), or the record `mdlc view` shows (`.json`; the torso held upright at its
        /// standing height, since the ideal plant has joints only).
        #[arg(long, alias = "csv", value_name = "FILE")]
        record: Option<String>,
        #[command(flatten)]
        viewing: cli::args::Viewing,
        #[command(flatten)]
        figure: Figure,
        /// What standard output gets: the table, or every tick as one JSON object with the
        /// exact values (`joints`, and `trace`: `time`, and per tick `active`, `target`, `actual`, `command`).
        #[arg(long, value_enum, default_value_t = cli::Format::Human)]
        format: cli::Format,
        #[command(flatten)]
        watch: cli::args::Watching,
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
    ///   mdlc run examples/nao/pfs_forward_walk.xml --server simspark --at -10 0 0
    ///   mdlc run examples/nao/kick.xml --ball --at 24 0 0
    ///   mdlc run examples/nao/pfs_forward_walk.xml examples/nao/kick.xml --switch-after 3
    ///   mdlc run walk.xml --robot nao --server 127.0.0.1:3100 --protocol simspark --monitor 127.0.0.1:3200
    #[command(verbatim_doc_comment)]
    Run {
        #[command(flatten)]
        input: Input,
        /// More behaviors, run in order after the first, from where the one before left the
        /// robot: each starts when the one before it ends, or after --switch-after S (a walk,
        /// which never ends by itself, then a kick). The summary says what each did.
        #[arg(value_name = "FILE")]
        next: Vec<String>,
        /// Seconds each behavior that another follows runs before the next takes over, if it
        /// has not ended by then.
        #[arg(long, value_name = "S", value_parser = parse_seconds)]
        switch_after: Option<f64>,
        /// Place a ball, FORWARD LEFT metres in the robot's frame at its start (nothing given:
        /// where a kick wants it, at the right foot), and say how far it went and whether it
        /// went into a goal; after the behaviors end the run follows the ball until it stops.
        /// The robot is placed standing at --at (default -2 0 0) through the monitor port, as
        /// eval places it: anywhere on the field (a beam keeps to the own half).
        #[arg(long, num_args = 0..=2, value_names = ["FORWARD", "LEFT"], allow_negative_numbers = true)]
        ball: Option<Vec<f64>>,
        #[command(flatten)]
        on: On,
        #[command(flatten)]
        sequence: Sequence,
        /// How many times to run the behavior, at least 1 (a gait: how many cycles).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
        repeat: Option<u32>,
        /// Seconds of behavior time to run, from the main behavior's start; after it ends the
        /// robot holds its pose (or --then runs).
        #[arg(long, value_name = "S", value_parser = parse_seconds)]
        duration: Option<f64>,
        #[command(flatten)]
        at: At,
        /// Write every cycle: time, per joint target, angle and command, gyro, acc, torso pose,
        /// foot forces (`.csv` or `.jsonl`); or the record `mdlc view` shows (`.json`: the
        /// joints, the torso's and the ball's ground truth, falls and phases).
        #[arg(long, value_name = "FILE")]
        record: Option<String>,
        #[command(flatten)]
        viewing: cli::args::Viewing,
        #[command(flatten)]
        figure: Figure,
        /// How to print the summary on standard output: lines, or one JSON object.
        #[arg(long, value_enum, default_value_t = cli::Format::Human)]
        format: cli::Format,
        #[command(flatten)]
        watch: cli::args::Watching,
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
        metric: mdlc::eval::Metric,
        #[command(flatten)]
        runs: Runs,
        #[command(flatten)]
        on: On,
        #[command(flatten)]
        sequence: Sequence,
        /// Seconds of behavior time per run (default: walk, side, turn 12; kick 8; catch 5;
        /// getup 15), from the main behavior's start. After it ends the robot holds its pose
        /// (or --then runs).
        #[arg(long, value_name = "S", value_parser = parse_seconds)]
        duration: Option<f64>,
        /// Gaits are measured from this many seconds into the behavior (default 2).
        #[arg(long, value_name = "S", value_parser = parse_nonnegative_seconds, allow_negative_numbers = true)]
        from: Option<f64>,
        #[command(flatten)]
        placement: Placement,
        /// Where the ball starts for a kick, in the robot's frame at its start: metres forward
        /// and to the left of the torso centre (default: before the NAO's right foot, 0.24 -0.055
        /// on rcssservermj, whose ball has a 0.11 m radius; 0.17 -0.055 on SimSpark).
        #[arg(long, num_args = 2, value_names = ["FORWARD", "LEFT"], allow_negative_numbers = true)]
        ball: Option<Vec<f64>>,
        /// Parameter values as one JSON object, `{"kp": 4.5, "kd": 0.2}` (as --param gives
        /// them one by one; what a cluster's evaluation of `mdlc optimize` is given).
        #[arg(long = "params", value_name = "JSON")]
        params_json: Option<String>,
        /// How to print the result: a table, or one JSON object (fields in docs/eval.md).
        #[arg(long, value_enum, default_value_t = cli::Format::Human)]
        format: cli::Format,
        /// Draw every run: the path in the ground plane and the measure over time (SVG).
        #[arg(long, value_name = "FILE.svg")]
        plot: Option<String>,
        /// Write each run's record, which `mdlc view` shows, into this directory (made if
        /// missing): run-01.json, run-02.json, …; the summary names the worst run's.
        #[arg(long, value_name = "DIR")]
        record: Option<String>,
        /// Write the page that replays the worst run (as `mdlc view` makes it).
        #[arg(long, value_name = "FILE.html")]
        view: Option<String>,
        #[command(flatten)]
        watch: cli::args::Watching,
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
    #[command(
        verbatim_doc_comment,
        override_usage = "mdlc optimize <FILE> --metric <METRIC> --algorithm <ALGORITHM> [OPTIONS]\n       mdlc optimize --resume <DIR> [OPTIONS]"
    )]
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
    ///   mdlc serve rcssservermj --realtime
    #[command(verbatim_doc_comment, visible_alias = "serve")]
    Server {
        /// Which server.
        #[arg(value_enum)]
        kind: mdlc::server::Kind,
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
        #[arg(long, value_enum, default_value_t = mdlc::server::Kind::Simspark)]
        from: mdlc::server::Kind,
        #[command(flatten)]
        sequence: Sequence,
        /// Seconds of behavior time.
        #[arg(long, value_name = "S", default_value = "6", value_parser = parse_seconds)]
        duration: f64,
        #[command(flatten)]
        placement: Placement,
        /// The length of each window of the comparison, s.
        #[arg(long, value_name = "S", default_value = "0.5", value_parser = parse_seconds)]
        window: f64,
        /// How to print the result: a table, or one JSON object.
        #[arg(long, value_enum, default_value_t = cli::Format::Human)]
        format: cli::Format,
    },
    /// Show a robot model: joint ids, names, ranges, speeds and the sensors expressions may read.
    ///
    /// Examples:
    ///   mdlc robot t1
    ///   mdlc robot nao4 --format json | jq '.joints[].names[0]'
    ///   mdlc robot nao --entities > nao.ent
    #[command(verbatim_doc_comment)]
    Robot {
        /// A built-in name (nao, nao0..nao4, t1, k1) or a robot TOML file.
        #[arg(default_value = mdlc::target::DEFAULT)]
        robot: String,
        /// Output format: a table, or one JSON object.
        #[arg(long, value_enum, default_value_t = cli::Format::Human)]
        format: cli::Format,
        /// Print the joints as XML entities instead (a DTD that behavior files may name,
        /// `<!DOCTYPE behavior SYSTEM "nao.ent">`, for XML tools without mdlc; docs/schema/nao.ent).
        #[arg(long, conflicts_with = "format")]
        entities: bool,
    },
    /// Write the page that replays a recorded run: the robot in 3D, posed by forward kinematics
    /// of its model from the recorded joint angles and torso pose, on the field with the ball
    /// and its path; play, pause, speed, a scrubber, an orbiting or following camera; the
    /// chosen joints' targets and angles beside it; markers at falls, behaviors and phases.
    ///
    /// The page is one HTML file that needs no network and no server: open it in a browser.
    /// Records come from `mdlc run --record FILE.json`, `mdlc eval --record DIR` (one per run)
    /// and `mdlc trace --record FILE.json` (the ideal plant); `--view FILE.html` on those
    /// writes the page at once. docs/viewer.md describes both.
    ///
    /// Exit status: 0 written, 2 a file that is not a record or cannot be written.
    ///
    /// Examples:
    ///   mdlc run examples/nao/kick.xml --ball 0.17 -0.055 --record kick.json
    ///   mdlc view kick.json -o kick.html
    ///   mdlc run examples/nao/kick.xml --ball --view kick.html
    ///   mdlc eval examples/nao/pfs_forward_walk.xml --metric walk --runs 4 --record walk-runs
    #[command(verbatim_doc_comment)]
    View {
        /// A record (`.json`) that run, eval or trace wrote.
        #[arg(value_name = "RECORD")]
        record: String,
        /// Where to write the page [default: RECORD with .html in place of .json].
        #[arg(short, long, value_name = "FILE.html")]
        output: Option<String>,
    },
    /// Explain a diagnostic code: what it means, an example and how to fix it (from
    /// docs/diagnostics.md).
    ///
    /// The code may be given whole (`mdl::check::joint_limit`), without `mdl::`, or by its last
    /// part when only one code has it (`joint_limit`).
    ///
    /// Without a code, every code with its severity and what it is about.
    ///
    /// Examples:
    ///   mdlc explain mdl::check::joint_limit
    ///   mdlc explain unknown_joint
    ///   mdlc explain
    #[command(verbatim_doc_comment)]
    Explain {
        /// The diagnostic code, as printed in brackets or on the first line of a diagnostic
        /// (none: list them all).
        code: Option<String>,
    },
    /// Serve an editor: the language server of every language mdlc reads, over standard input
    /// and output (the Language Server Protocol).
    ///
    /// Each open file is checked as `mdlc check` checks it, as you type: its diagnostics with
    /// their codes, places and help; hover on a joint (its id, range, speed and mirror), a sensor,
    /// a parameter, a function or a diagnostic code; completion of joint entities (`&LAnk`),
    /// joint names, sensors, functions, parameters, elements and attributes; go to a
    /// parameter's `<param>`; quick fixes from the diagnostics' suggestions; the outline (slots,
    /// sequences, Fourier joints). An editor starts it itself: docs/editors.md sets up VS Code,
    /// Neovim and Helix.
    ///
    /// The robot is each file's own (robot="t1", else the NAO); --robot, or the editor's
    /// `initializationOptions` `{"robot": "t1"}`, checks every file against one.
    ///
    /// Exit status: 0 the editor shut it down, 2 bad usage, 3 the connection failed.
    ///
    /// Examples:
    ///   mdlc lsp
    ///   mdlc lsp --robot t1
    #[command(verbatim_doc_comment)]
    Lsp {
        /// Check every file against this robot: a built-in name (nao, nao0..nao4, t1, k1), a
        /// robot TOML file, or a model directory.
        #[arg(long)]
        robot: Option<String>,
    },
}

/// `mdlc compare`: the behaviors for the robot on the server the commands come from; both runs
/// drive the NAO by velocities.
fn compare_command(input: &Input, from: mdlc::server::Kind, sequence: &Sequence) -> Result<cli::Behaviors, cli::Error> {
    let mut main = input.source()?;
    main.robot = main.robot.on(from.protocol()).map_err(|e| cli::Error::Usage(format!("{e}: `mdlc compare` runs the robot on both servers")))?;
    sequence.with(input, main)
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = run(cli.command) {
        // The one place an error is said, unless the command has said it already.
        if !e.already_said() {
            report(&e.to_string());
        }
        std::process::exit(e.code());
    }
}

fn run(command: Command) -> Result<(), cli::Error> {
    match command {
        Command::Check { files, reading, format, watch } => watch.run("checking", &files, &reading, || {
            let (robot, options) = (reading.robot()?, reading.options()?);
            cli::check::run(cli::check::Args { files: files.clone(), robot, options, format, color: reading.color })
        }),
        Command::Run { input, next, switch_after, ball, on, sequence, repeat, duration, at, record, viewing, figure, format, watch } => {
            let files = [&input.file].into_iter().chain(&next).chain(sequence.files());
            watch.run("running", files, &input.reading, || {
                let mut behaviors = on.behaviors(&input, &sequence)?;
                behaviors.next = next.iter().map(|f| input.source_for(f, behaviors.main.robot.clone())).collect::<Result<_, _>>()?;
                let mut options = on.options();
                options.beam = at.get().map(|[x, y, theta]| mdlc::net::Beam { x, y, theta });
                options.duration = duration;
                let (plot, joints) = (figure.plot.clone(), figure.joints.clone());
                let args = cli::run::Args {
                    server: on.address(),
                    monitor: on.monitor.clone(),
                    realtime: on.realtime,
                    repeat,
                    duration,
                    options,
                    record: record.clone(),
                    view: viewing.view.clone(),
                    plot,
                    format,
                    joints,
                    switch_after,
                    ball: ball.clone(),
                };
                cli::run::run(&behaviors, args)
            })
        }
        Command::Eval { mut input, metric, runs, on, sequence, duration, from, placement, ball, params_json, format, plot, record, view, watch } => {
            if let Some(json) = params_json {
                let given = cli::eval::params_json(&json, &input.reading.params).map_err(cli::Error::Usage)?;
                input.reading.params.extend(given);
            }
            watch.run("evaluating", [&input.file].into_iter().chain(sequence.files()), &input.reading, || {
                let behaviors = on.behaviors(&input, &sequence)?;
                let args = cli::eval::Args {
                    metric,
                    runs: runs.runs.unwrap_or(mdlc::eval::plan::RUNS),
                    jobs: runs.jobs,
                    server: on.address(),
                    monitor: on.monitor.clone(),
                    realtime: on.realtime,
                    options: on.options(),
                    duration,
                    from,
                    start: placement.start,
                    at: placement.at.get().unwrap_or(mdlc::eval::plan::AT),
                    ball: ball.as_ref().map(|b| [b[0], b[1]]),
                    seed: placement.seed,
                    format,
                    plot: plot.clone(),
                    record: record.clone(),
                    view: view.clone(),
                };
                cli::eval::run(&behaviors, args)
            })
        }
        Command::Optimize(args) => cli::optimize::run(args),
        Command::Server { kind, realtime } => cli::run::serve(kind, realtime),
        Command::Compare { input, from, sequence, duration, placement, window, format } => {
            let behaviors = compare_command(&input, from, &sequence)?;
            let settings = cli::compare::Settings {
                start: placement.start.unwrap_or(mdlc::eval::Start::Stand),
                at: placement.at.get().unwrap_or(mdlc::eval::plan::AT),
                seed: placement.seed,
                window,
                format,
            };
            let options = mdlc::agent::Options { control: Some(mdlc::agent::Control::Velocity), ..mdlc::agent::Options::default() };
            cli::compare::run(&behaviors, from, options, duration, settings)
        }
        Command::Mirror { file, reading, output } => cli::mirror::run(&(Input { file, reading }).source()?, output.as_deref()),
        Command::Build { file, reading, output, strip } => cli::build::run(&(Input { file, reading }).source()?, output.as_deref(), strip),
        Command::Disasm { input } => cli::disasm::run(&input.source()?),
        Command::Trace { input, duration, repeat, record, viewing, figure, format, watch } => {
            let args = cli::trace::Args { duration, repeat, record, view: viewing.view, svg: figure.plot, joints: figure.joints, format };
            watch.run("tracing", [&input.file], &input.reading, || cli::trace::run(&input.source()?, &args))
        }
        Command::View { record, output } => cli::view::run(&record, output.as_deref()),
        Command::Explain { code } => cli::explain::run(code.as_deref()),
        Command::Lsp { robot } => cli::lsp::run(robot.as_deref().map(cli::load_robot).transpose()?),
        Command::Robot { robot, format, entities } => cli::robot::run(&cli::load_robot(&robot)?, format, entities),
    }
}
