//! The engine as a team's own agent runs it: a behavior read from source or bytecode, its
//! diagnostics, and a runner the agent ticks each cycle with the joint angles and sensor values
//! it already has. The Python package (bindings/python) and the C library (bindings/c) are thin
//! layers over this module; docs/embedding.md.

use crate::bc::{self, Verified};
use crate::diag::{self, Record, Severity};
use crate::driver::{self, Options};
use crate::lower::Given;
use crate::robot::Robot;
use crate::vm::{Commands, Config, Engine, Programs, Sensors};

/// Why a behavior could not be made, or a tick not run.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The source has errors: every diagnostic, warnings too (the first error says what).
    #[error("{}", first_error(.0))]
    Diagnostics(Vec<Record>),
    /// Not a valid `.mdlb` file, or not for this robot.
    #[error("{0}")]
    Bytecode(String),
    /// A robot that is neither built in nor a readable robot file.
    #[error("{0}")]
    Robot(String),
    /// A call the engine cannot answer (arrays of the wrong length, behaviors for two robots).
    #[error("{0}")]
    Usage(String),
}

fn first_error(records: &[Record]) -> String {
    match records.iter().find(|r| r.severity == Severity::Error) {
        Some(r) => format!("{}:{}:{}: {} [{}]", r.file, r.line, r.column, r.message, r.code),
        None => "the file has errors".to_string(),
    }
}

/// A robot by its built-in name (`nao`, `t1`, …) or the path of a robot file.
pub fn robot(spec: &str) -> Result<Robot, Error> {
    if let Some(r) = Robot::builtin(spec) {
        return Ok(r);
    }
    Robot::load(std::path::Path::new(spec))
        .map_err(|e| Error::Robot(format!("`{spec}` is neither a built-in robot ({}) nor a robot file: {e}", Robot::builtin_names().join(", "))))
}

/// What a source is checked and compiled with: its name (for diagnostics and for telling XML
/// from a step script), the robot (`None`: the one the file names, else the NAO) and parameter
/// values by name.
#[derive(Clone, Debug, Default)]
pub struct Input<'a> {
    pub name: Option<&'a str>,
    pub robot: Option<&'a Robot>,
    pub params: Vec<Given>,
}

impl Input<'_> {
    fn options(&self) -> Options {
        Options { params: self.params.clone(), ..Options::default() }.for_file(self.name.unwrap_or("-"))
    }

    fn shown(&self) -> &str {
        self.name.unwrap_or("<text>")
    }
}

/// The diagnostics of a source, as `mdlc check --format json` gives them.
pub fn check(bytes: &[u8], input: &Input) -> Vec<Record> {
    let (checked, _) = driver::check_for(bytes, input.robot, &input.options());
    checked.diags.iter().map(|d| diag::record(input.shown(), &checked.src, d)).collect()
}

/// A verified behavior and the robot it is for.
#[derive(Clone, Debug)]
pub struct Behavior {
    verified: Verified,
    robot: Robot,
}

impl Behavior {
    /// Checks and compiles a source (`.mdlb` bytes are loaded instead).
    pub fn compile(bytes: &[u8], input: &Input) -> Result<Behavior, Error> {
        if is_bytecode(bytes) {
            return Behavior::load(bytes, input.robot);
        }
        let opts = input.options();
        // The robot (given, else the file's) and the parameters, without analysing the file; a
        // parameter the file does not declare or use is refused, as `mdlc run --param` does.
        let preview = driver::preview(bytes, input.robot, &opts);
        if let Some(params) = &preview.params {
            if let Some(e) = input.params.iter().find_map(|g| crate::lower::check_given(g, params).err()) {
                return Err(Error::Usage(e.to_string()));
            }
        }
        let robot = preview.robot.into_owned();
        match driver::build(bytes, &robot, &opts) {
            Ok(verified) => Ok(Behavior { verified, robot }),
            Err(driver::BuildError::Diagnostics(diags)) => {
                let src = String::from_utf8_lossy(bytes);
                Err(Error::Diagnostics(diags.iter().map(|d| diag::record(input.shown(), &src, d)).collect()))
            }
            Err(e) => Err(Error::Usage(e.to_string())),
        }
    }

    /// Loads and verifies a `.mdlb` file, for `robot` or else the built-in robot it was built for.
    pub fn load(bytes: &[u8], robot: Option<&Robot>) -> Result<Behavior, Error> {
        let header = bc::load::header(bytes).map_err(|e| Error::Bytecode(format!("not a valid bytecode file: {e}")))?;
        let robot = match robot {
            Some(r) if r.name != header.robot => {
                return Err(Error::Bytecode(format!("built for robot `{}`, not `{}`: build it again for that robot", header.robot, r.name)))
            }
            Some(r) => r.clone(),
            None => Robot::builtin(&header.robot)
                .ok_or_else(|| Error::Bytecode(format!("built for robot `{}`, which is not built in: give its robot file", header.robot)))?,
        };
        let verified = bc::load::load(bytes, &robot).map_err(|e| Error::Bytecode(format!("not a valid bytecode file: {e}")))?;
        Ok(Behavior { verified, robot })
    }

    /// The `.mdlb` file of this behavior (`strip`: without its source table).
    pub fn to_bytes(&self, strip: bool) -> Vec<u8> {
        bc::encode::encode(self.verified.program(), strip)
    }

    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The joints by id: the order of every joint array the runner takes and gives.
    pub fn joints(&self) -> impl ExactSizeIterator<Item = &str> {
        self.verified.program().joints.iter().map(|j| j.name.as_str())
    }

    /// The sensors in the order the runner takes their values.
    pub fn sensors(&self) -> &[String] {
        &self.verified.program().sensors
    }

    /// The parameters and the values compiled in.
    pub fn params(&self) -> &[(String, f64)] {
        &self.verified.program().params
    }
}

/// Whether `bytes` are a `.mdlb` file (by its magic bytes).
pub fn is_bytecode(bytes: &[u8]) -> bool {
    bytes.starts_with(b"MDLB")
}

/// The engine of a run as an agent drives it: the behaviors in turn (`prep`, `main`, `then`,
/// as `mdlc run`), ticked once per server cycle. A tick allocates nothing.
pub struct Runner {
    programs: Programs,
    config: Config,
    engine: Engine,
    input: Sensors,
    joints: Vec<String>,
}

impl Runner {
    /// A runner of `main`, after `prep` and followed by `then` when given; all for one robot.
    pub fn new(main: &Behavior, prep: Option<&Behavior>, then: Option<&Behavior>, config: Config) -> Result<Runner, Error> {
        for other in [prep, then].into_iter().flatten() {
            if other.robot.name != main.robot.name {
                return Err(Error::Usage(format!("the behaviors are for two robots, `{}` and `{}`", main.robot.name, other.robot.name)));
            }
        }
        let programs =
            Programs { prep: prep.map(|b| b.verified.clone()), main: main.verified.clone(), then: then.into_iter().map(|b| b.verified.clone()).collect() };
        let engine = programs.clone().engine(config.clone());
        let n = engine.commands().joints.len();
        let input = Sensors { time: 0.0, joints: vec![0.0; n], sensors: vec![0.0; main.sensors().len()] };
        let joints = main.joints().map(str::to_string).collect();
        Ok(Runner { programs, config, engine, input, joints })
    }

    /// The joints by id: the order of the angles `tick` takes and of the commands it gives.
    pub fn joints(&self) -> &[String] {
        &self.joints
    }

    /// The sensors in the order `tick` takes their values.
    pub fn sensors(&self) -> &[String] {
        self.programs.main.program().sensors.as_slice()
    }

    /// One cycle: the server time (s), every joint's measured angle (degrees, by joint id) and
    /// every sensor's value (in [`Runner::sensors`] order; empty: all 0). Returns each joint's
    /// target and, through its PID, its velocity command.
    pub fn tick(&mut self, time: f64, joints: &[f64], sensors: &[f64]) -> Result<&Commands, Error> {
        if joints.len() != self.input.joints.len() {
            return Err(Error::Usage(format!("{} joint angles given; the robot has {} joints (`joints` names them)", joints.len(), self.input.joints.len())));
        }
        if !sensors.is_empty() && sensors.len() != self.input.sensors.len() {
            return Err(Error::Usage(format!(
                "{} sensor values given; the robot has {} sensors (`sensors` names them)",
                sensors.len(),
                self.input.sensors.len()
            )));
        }
        self.input.time = time;
        self.input.joints.copy_from_slice(joints);
        if !sensors.is_empty() {
            self.input.sensors.copy_from_slice(sensors);
        }
        Ok(self.engine.tick(&self.input))
    }

    /// The commands of the last tick.
    pub fn commands(&self) -> &Commands {
        self.engine.commands()
    }

    /// Whether the run is over (the engine then holds every joint it commanded).
    pub fn done(&self) -> bool {
        self.engine.ended()
    }

    /// Whether the main behavior has begun (the preparation is over).
    pub fn main_begun(&self) -> bool {
        self.engine.main_begun()
    }

    /// From the start again, as a new runner of the same behaviors.
    pub fn restart(&mut self) {
        self.engine = self.programs.clone().engine(self.config.clone());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::offline::Plant;

    const SLOT: &str = r#"<behavior type="slot"><slot delta="400"><move id="8" angle="-40"/></slot></behavior>"#;

    fn limits(robot: &Robot) -> Vec<(f64, f64, f64)> {
        robot.joints.iter().map(|j| (j.min, j.max, j.max_speed)).collect()
    }

    #[test]
    fn a_compiled_behavior_runs_to_its_end_and_again_after_a_restart() {
        let b = Behavior::compile(SLOT.as_bytes(), &Input::default()).unwrap();
        assert_eq!(b.robot().name, "nao");
        let mut r = Runner::new(&b, None, None, Config::default()).unwrap();
        let mut plant = Plant::new(limits(b.robot()));
        let run = |r: &mut Runner, plant: &mut Plant| {
            let mut ticks = 0;
            while !r.done() && ticks < 100 {
                let c = r.tick(ticks as f64 * 0.02, &plant.angles, &[]).unwrap().clone();
                plant.step(&c);
                ticks += 1;
            }
            ticks
        };
        let first = run(&mut r, &mut plant);
        assert!((20..=25).contains(&first), "400 ms is 20 cycles: {first}");
        // The slot's target reached; the knee on its way there (the PID lags on this plant).
        assert_eq!(r.commands().joints[8].target, -40.0);
        assert!(plant.angles[8] < -15.0, "{}", plant.angles[8]);
        r.restart();
        assert!(!r.done());
        let mut plant = Plant::new(limits(b.robot()));
        assert_eq!(run(&mut r, &mut plant), first);
    }

    #[test]
    fn bytes_round_trip_and_bad_input_is_an_error() {
        let b = Behavior::compile(SLOT.as_bytes(), &Input::default()).unwrap();
        let again = Behavior::load(&b.to_bytes(false), None).unwrap();
        assert_eq!(again.to_bytes(false), b.to_bytes(false));
        assert!(matches!(Behavior::load(b"MDLB garbage", None), Err(Error::Bytecode(_))));
        let t1 = Robot::builtin("t1").unwrap();
        assert!(matches!(Behavior::load(&b.to_bytes(true), Some(&t1)), Err(Error::Bytecode(m)) if m.contains("`nao`")));
        let bad = r#"<behavior type="slot"><slot delta="400"><move id="8" angle="-400"/></slot></behavior>"#;
        match Behavior::compile(bad.as_bytes(), &Input { name: Some("bad.xml"), ..Input::default() }) {
            Err(e @ Error::Diagnostics(_)) => assert!(e.to_string().starts_with("bad.xml:1:"), "{e}"),
            other => panic!("{other:?}"),
        }
        let mut r = Runner::new(&b, None, None, Config::default()).unwrap();
        assert!(matches!(r.tick(0.0, &[0.0; 3], &[]), Err(Error::Usage(_))));
        assert!(matches!(r.tick(0.0, &vec![0.0; r.joints().len()], &[1.0]), Err(Error::Usage(_))));
        assert!(matches!(robot("no-such-robot"), Err(Error::Robot(_))));
    }

    #[test]
    fn check_gives_what_check_format_json_prints() {
        let bad = r#"<behavior type="slot"><slot delta="400"><move id="8" angle="-400"/></slot></behavior>"#;
        let records = check(bad.as_bytes(), &Input { name: Some("k.xml"), ..Input::default() });
        assert_eq!(records.len(), 1);
        assert_eq!((records[0].code, records[0].line, records[0].file.as_str()), ("mdl::check::joint_limit", 1, "k.xml"));
        assert!(check(SLOT.as_bytes(), &Input::default()).is_empty());
    }
}
