//! What an episode runs each cycle ([`Drive`]): a behavior's engine, or an earlier episode's
//! commands sent again ([`Replay`]).

use crate::vm::{Commands, Engine, JointCommand, Sensors};

/// What an episode runs each cycle: a behavior's engine, or the commands of an earlier episode
/// sent again ([`Replay`]).
pub trait Drive {
    /// One cycle: reads the sensors, gives the commands.
    fn tick(&mut self, sensors: &Sensors) -> &Commands;
    /// The commands of the last tick.
    fn commands(&self) -> &Commands;
    /// The control law the last commands were made by.
    fn control(&self) -> crate::bc::Control;
    /// Whether the main behavior has begun (a preparation, if any, is over).
    fn main_begun(&self) -> bool;
    /// Whether there is nothing more to run.
    fn ended(&self) -> bool;
}

impl Drive for Engine {
    fn tick(&mut self, sensors: &Sensors) -> &Commands {
        Engine::tick(self, sensors)
    }
    fn commands(&self) -> &Commands {
        Engine::commands(self)
    }
    fn control(&self) -> crate::bc::Control {
        Engine::control(self)
    }
    fn main_begun(&self) -> bool {
        Engine::main_begun(self)
    }
    fn ended(&self) -> bool {
        Engine::ended(self)
    }
}

/// An episode's commands, cycle by cycle, sent again as they were, whatever the robot does: the
/// same inputs to another server (`mdlc compare`). After the last cycle every joint is inactive.
pub struct Replay {
    cycles: Vec<(Commands, crate::bc::Control)>,
    /// The cycle at which the main behavior began.
    main_from: usize,
    next: usize,
    idle: Commands,
}

impl Replay {
    /// `cycles`: each cycle's commands and the law that made them; the main behavior began at
    /// cycle `main_from`.
    pub fn new(cycles: Vec<(Commands, crate::bc::Control)>, main_from: usize) -> Replay {
        let n = cycles.first().map_or(0, |(c, _)| c.joints.len());
        let idle = Commands { joints: vec![JointCommand::default(); n], held: vec![0; n], finished: true, ..Commands::default() };
        Replay { cycles, main_from, next: 0, idle }
    }

    /// The cycle the last tick gave, if it was one of the record's.
    fn last(&self) -> Option<&(Commands, crate::bc::Control)> {
        self.next.checked_sub(1).and_then(|k| self.cycles.get(k))
    }
}

impl Drive for Replay {
    fn tick(&mut self, _: &Sensors) -> &Commands {
        self.next += 1;
        self.commands()
    }
    fn commands(&self) -> &Commands {
        self.last().map_or(&self.idle, |(c, _)| c)
    }
    fn control(&self) -> crate::bc::Control {
        self.last().map_or(crate::bc::Control::Pid, |&(_, law)| law)
    }
    fn main_begun(&self) -> bool {
        self.next > self.main_from
    }
    fn ended(&self) -> bool {
        self.next >= self.cycles.len()
    }
}
