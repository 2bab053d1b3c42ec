//! A compiled motion: pools, code, the phase table, the joint table and an optional span table.
//! Everything the engine needs is here; it runs without the robot model or the source.

use super::op::{Op, Reg};
pub use crate::ir::Control;
pub use crate::ir::Repeat;
use crate::span::Span;
use std::ops::Range;

/// What fills an input register (`r1 ..= rI`) before a block runs.
#[derive(Clone, Debug, PartialEq)]
pub enum Input {
    /// A robot sensor by its name in expressions (`gyro.x`); the engine is given sensor values
    /// in `Program::sensors` order.
    Sensor(u16),
    /// The measured angle of a joint (°), by joint id.
    Joint(u16),
    /// The measured angle of a joint when the current phase started (°): θi.
    StartAngle(u16),
    /// A parameter's value, by index into `Program::params`.
    Param(u16),
}

#[derive(Clone, Debug, PartialEq)]
pub struct JointInfo {
    pub name: String,
    /// Range in degrees, raw convention.
    pub min: f64,
    pub max: f64,
    /// Degrees per second.
    pub max_speed: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhaseKind {
    /// A key pose reached over `duration` by `SineInterp` or `LinearInterp` moves. Joints the
    /// slot does not move hold their last target when `hold` is set (seed), and are inactive
    /// otherwise (FCP).
    Slot { hold: bool },
    /// A step-script sequence of `Step` moves with `substeps` sub-targets; ends when every
    /// joint converged on the last sub-target, or after `Program::step_timeout` seconds.
    Steps,
    /// Waits `duration` cycles, holding every target.
    Wait,
    /// Fourier oscillators; one gait cycle lasts `duration` seconds.
    Periodic,
}

/// One phase: an init block run once when the phase starts (durations, counts), and a tick block
/// run every cycle of the phase (targets, interpolation, PID via `Emit`/`Step`).
#[derive(Clone, Debug, PartialEq)]
pub struct Phase {
    pub kind: PhaseKind,
    /// Indices into `Program::code`.
    pub init: Range<u32>,
    pub tick: Range<u32>,
    /// Written by the init block: the slot's duration (s), the periodic cycle (s), or the wait's
    /// cycle count. Unread in a steps phase, which ends by convergence or the step timeout.
    pub duration: Reg,
    /// Written by the init block (steps only): the number of sub-steps N.
    pub substeps: Option<Reg>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// The robot this was compiled for (`Robot::name`), checked by the runtime.
    pub robot: String,
    /// By joint id.
    pub joints: Vec<JointInfo>,
    /// The sensor names `Input::Sensor` indexes, in the order the engine is given values.
    pub sensors: Vec<String>,
    /// Parameter names and values (a run may override them by name).
    pub params: Vec<(String, f64)>,
    /// The robot's default PID gains (kp, ki, kd), used where a move gives none; the compiler
    /// puts them in the constant pool, so this is for display and for runtimes.
    pub default_gains: [f64; 3],
    /// The joint control law (header flag `FLAG_FCP_STEP` when FCP's).
    pub control: Control,
    /// Seconds after which a steps phase that has not converged ends anyway (the file's
    /// `timeout`, 2 s by default).
    pub step_timeout: f64,
    /// How many times the program runs when the run does not say (the file's `repeat`
    /// directive).
    pub repeat: Option<Repeat>,
    pub inputs: Vec<Input>,
    pub consts: Vec<f64>,
    /// Total registers: 1 + inputs + consts + temporaries.
    pub registers: u16,
    pub code: Vec<Op>,
    pub phases: Vec<Phase>,
    /// Where each instruction came from, sorted by pc (empty when stripped): the source table.
    pub spans: Vec<(u32, Span)>,
}

/// The joint table of `robot`, by joint id, as programs for it carry it.
pub fn joint_table(robot: &crate::robot::Robot) -> Vec<JointInfo> {
    robot.joints.iter().map(|j| JointInfo { name: j.name.clone(), min: j.min, max: j.max, max_speed: j.max_speed }).collect()
}

/// The digest a `.mdlb` file records of the robot it was built for: 64-bit FNV-1a over every
/// joint's name, a 0xff byte and its min, max and max speed (`f64` bits, little-endian), then a
/// 0xfe byte, then every sensor's name and a 0xff byte. Two robots with the same digest give a
/// program the same joints and sensors.
pub fn digest(joints: &[JointInfo], sensors: &[String]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for j in joints {
        eat(j.name.as_bytes());
        eat(&[0xff]);
        for x in [j.min, j.max, j.max_speed] {
            eat(&x.to_bits().to_le_bytes());
        }
    }
    eat(&[0xfe]);
    for s in sensors {
        eat(s.as_bytes());
        eat(&[0xff]);
    }
    h
}

impl Program {
    /// The digest of its joint table and sensors ([`digest`]).
    pub fn digest(&self) -> u64 {
        digest(&self.joints, &self.sensors)
    }

    /// The first input register.
    pub const TIME: Reg = 0;

    pub fn input_reg(&self, i: usize) -> Reg {
        1 + i as Reg
    }

    pub fn const_reg(&self, i: usize) -> Reg {
        (1 + self.inputs.len() + i) as Reg
    }

    /// The first temporary register.
    pub fn first_temp(&self) -> usize {
        1 + self.inputs.len() + self.consts.len()
    }
}

/// A program the loader's verifier has accepted: only `bc::load::verify` makes one, and the
/// engine takes only this (its interpreter relies on what the verifier checked, docs/bytecode.md).
#[derive(Clone, Debug, PartialEq)]
pub struct Verified(Program);

impl Verified {
    /// For `bc::load::verify` alone, once it has checked `program`.
    pub(super) fn checked(program: Program) -> Verified {
        Verified(program)
    }

    pub fn program(&self) -> &Program {
        &self.0
    }

    /// The program, to run: the engine keeps it with its translated code.
    pub fn into_program(self) -> Program {
        self.0
    }
}
