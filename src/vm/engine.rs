//! STUB: the engine (being written).

use super::{Commands, Config, Sensors};
use crate::bc::program::Verified;

pub struct Engine {
    _private: (),
}

impl Engine {
    /// An engine running `main`, after `prep` if given.
    pub fn new(main: Verified, prep: Option<Verified>, config: Config) -> Engine {
        let _ = (main, prep, config);
        todo!("engine")
    }

    /// One cycle: reads the sensors, advances the behavior, returns the commands.
    pub fn tick(&mut self, sensors: &Sensors) -> &Commands {
        let _ = sensors;
        todo!("engine")
    }
}
