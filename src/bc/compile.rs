//! Motion IR → bytecode. The program runs as docs/semantics.md says; this module decides only
//! where each value is computed and in which register.
//!
//! # Phases
//! Every IR phase becomes one [`Phase`] with two straight-line blocks:
//! - the **init block** runs once, at the phase's first tick. It evaluates what the phase fixes
//!   when it starts: the slot duration δ (s), the periodic cycle (`<delta>` if given, else the
//!   longest period of its terms), the wait's cycle count and the number of sub-steps. In these,
//!   `t` is 0 (the phase's local time at its first tick) and sensors and measured angles are read
//!   once. The init block also computes every value of the tick block that reads only constants,
//!   parameters and θi, which do not change during a phase: `2*pi/$T` of a walk is computed once
//!   per phase, not once per tick.
//! - the **tick block** runs every cycle:
//!
//! | IR | tick block |
//! |---|---|
//! | slot move, sine (seed) | `SineInterp` from θi (`Input::StartAngle`) to the target, then `Emit` with the move's gains |
//! | slot move, linear (FCP) | `LinearInterp` from θi to the target, then `Emit` |
//! | step target | `Step` from θi to the target, with its tolerance and the sequence's gain `g` (default: the robot's kp) |
//! | wait | nothing: kind `Wait`, its duration register holds the cycle count |
//! | oscillator | `pos = vel = 0`, one `FourierTerm` per term with ω = 2π/T in its own register, then `Emit` with the joint's gains |
//! | walk (ODW) | φ_gait = φ₀ + Ψ·(s/T) and the controls `mov`ed into 9 consecutive temporaries, the leg dimensions into 4 (init block), one `Odw` per leg into 6, then an `Emit` per leg joint; a periodic phase of cycle 2π·T/Ψ |
//!
//! Gains not written are the robot's defaults, as constants. A steps phase has no duration of its
//! own (it ends by convergence or the engine's timeout), so its duration register holds 0, unread.
//!
//! # Expressions
//! Lowered bottom-up: `t` is `r0` (the look-ahead time s of docs/semantics.md), each sensor,
//! measured angle, θi and parameter read gets one input register, each constant one pool entry
//! (deduplicated by bit pattern, so `0` and `-0` are two). A node whose operands are all constants
//! is folded, computed here with the functions the VM uses. Any other node is hash-consed per block
//! on its operation and operands, so a value many joints use is computed once per block.
//!
//! # Registers
//! `r0`, the inputs, the constants, then the temporaries (layout in `bc::op`). Temporaries are
//! numbered per phase from the first temporary: a phase's registers are dead when it ends, so
//! phases reuse them; within a phase each value keeps its own register, and those the init block
//! writes stay live for the tick block. While compiling, operands are virtual registers (the
//! layout is known only once every input and constant has been seen), renumbered at the end.

use super::op::{odw_leg, Op, Reg, ODW_ARGS, ODW_OUT};
use super::program::{Input, JointInfo, Phase, PhaseKind, Program};
use crate::ir::{self, apply_binary, BinOp, Expr, ExprKind, Func, Gains, Interp, Motion};
use crate::robot::Robot;
use crate::span::Span;
use std::collections::HashMap;
use std::f64::consts::TAU;

/// Why a motion did not compile. The first six are motions the checker would have refused (a
/// bug in the caller: the motion was not checked, or not against this robot); the last two are
/// the bytecode's limits, which a checked motion can reach by its size alone.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompileError {
    /// The motion was resolved against another robot.
    #[error("the motion was resolved against robot `{motion}`, not `{robot}`")]
    WrongRobot { motion: String, robot: String },
    /// A sensor index that is not one of the robot's sensors.
    #[error("sensor index {index} is not a sensor of `{robot}`")]
    UnknownSensor { index: u32, robot: String },
    /// A joint id that is not one of the robot's joints.
    #[error("joint id {id} is not a joint of `{robot}`")]
    UnknownJoint { id: u32, robot: String },
    /// A parameter index that is not one of the motion's parameters.
    #[error("parameter index {index} is not a parameter of the motion")]
    UnknownParam { index: u32 },
    /// A parameter read with no value (its name as the IR printer writes it).
    #[error("parameter `{name}` has no value")]
    ParamWithoutValue { name: String },
    /// A function called with another number of arguments than it takes.
    #[error("`{func}` takes {arity} arguments, given {given}")]
    Arity { func: &'static str, arity: usize, given: usize },
    /// A function the bytecode has no instruction for (`args`: the operand count looked for).
    #[error("{}", no_instruction(.func, *.args))]
    NoInstruction { func: &'static str, args: Option<usize> },
    /// An index (`what`: register, constant, input, …) beyond the bytecode's 16 bits.
    #[error("{what} index {index} does not fit the bytecode's 16-bit registers and indices")]
    TooManyIndices { what: &'static str, index: u64 },
    /// More instructions than a 32-bit pc addresses.
    #[error("the program has more than {} instructions", u32::MAX)]
    TooManyInstructions,
}

/// [`CompileError::NoInstruction`]'s message: what kind of instruction is missing, or for what.
fn no_instruction(func: &str, args: Option<usize>) -> String {
    match args {
        Some(1) => "no one-argument instruction".to_string(),
        Some(2) => "no two-argument instruction".to_string(),
        _ => format!("`{func}` has no instruction"),
    }
}

impl CompileError {
    /// Whether the error is one of the bytecode's limits, not a motion the checker refuses.
    pub fn is_limit(&self) -> bool {
        matches!(self, CompileError::TooManyIndices { .. } | CompileError::TooManyInstructions)
    }
}

/// Compiles a motion that checked without errors against `robot`. An `Err` means the motion is
/// not one the checker passes (a wrong robot, an unresolved index, a parameter with no value) or
/// the program would need more than 65 535 registers.
pub fn compile(m: &Motion, robot: &Robot) -> Result<Program, CompileError> {
    if m.robot != robot.name {
        return Err(CompileError::WrongRobot { motion: m.robot.clone(), robot: robot.name.clone() });
    }
    let mut c = Compiler::new(m, robot);
    for phase in &m.phases {
        c.phase(phase)?;
    }
    c.finish()
}

/// Compiles one expression on its own, for tools and benchmarks that run the interpreter on a
/// single formula: a program of one periodic phase, no joints commanded, whose init block
/// computes what depends only on parameters and whose tick block computes the rest. Returns the
/// program and the register that holds the value after both blocks ran; `t` is `r0`.
pub fn compile_expression(e: &Expr, params: &[ir::Param], robot: &Robot) -> Result<(Program, Reg), CompileError> {
    let m = Motion {
        robot: robot.name.clone(),
        params: params.to_vec(),
        phases: Vec::new(),
        limits: ir::LimitPolicy::Reject,
        control: ir::Control::Pid,
        step_timeout: ir::DEFAULT_STEP_TIMEOUT,
        repeat: None,
        span: e.span,
    };
    let mut c = Compiler::new(&m, robot);
    let value = c.expr(e, Ctx::Tick)?;
    let one = c.reg(constant(1.0))?;
    c.reg(value)?;
    let (init, tick) = (std::mem::take(&mut c.init), std::mem::take(&mut c.tick));
    let (init, tick) = (c.append(init)?, c.append(tick)?);
    c.max_temps = c.temps.len();
    c.phases.push(Phase { kind: PhaseKind::Periodic, init, tick, duration: one, substeps: None });
    index(1 + c.inputs.len() + c.consts.len() + c.max_temps, "register")?;
    let result = c.physical(value);
    Ok((c.finish()?, result))
}

/// Where a value is while compiling.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Val {
    Time,
    /// Index into `Program::inputs`.
    Input(u16),
    /// A constant, by bit pattern; it enters the pool only when an instruction or a phase uses
    /// it, so the intermediate values of folding leave no trace.
    Const(u64),
    /// The phase's n-th temporary.
    Temp(u16),
}

/// How long a value stays the same.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Level {
    Const,
    /// Fixed for the phase: computed in the init block.
    Phase,
    /// May change every tick.
    Tick,
}

/// Which block an expression is evaluated in: `Init` for what the phase fixes at its start,
/// `Tick` for what it computes every cycle (whose phase-level parts still go to the init block).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ctx {
    Init,
    Tick,
}

/// One operation on values; the key of hash-consing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Node {
    Mov(Val),
    Neg(Val),
    Bin(BinOp, Val, Val),
    /// A one-argument function.
    Call1(Func, Val),
    /// A two-argument function.
    Call2(Func, Val, Val),
    Clamp(Val, Val, Val),
}

impl Node {
    fn operands(self) -> Vec<Val> {
        match self {
            Node::Mov(a) | Node::Neg(a) | Node::Call1(_, a) => vec![a],
            Node::Bin(_, a, b) | Node::Call2(_, a, b) => vec![a, b],
            Node::Clamp(x, lo, hi) => vec![x, lo, hi],
        }
    }
}

#[derive(Default)]
struct Block {
    ops: Vec<(Op, Span)>,
    known: HashMap<Node, Val>,
}

struct Compiler<'a> {
    m: &'a Motion,
    robot: &'a Robot,
    inputs: Vec<Input>,
    consts: Vec<f64>,
    const_index: HashMap<u64, u16>,
    /// Virtual register → value; `vregs` is the inverse.
    vals: Vec<Val>,
    vregs: HashMap<Val, Reg>,
    /// The phase being compiled: its blocks and the level of each of its temporaries.
    init: Block,
    tick: Block,
    temps: Vec<Level>,
    max_temps: usize,
    /// Finished phases, in virtual registers.
    code: Vec<Op>,
    spans: Vec<(u32, Span)>,
    phases: Vec<Phase>,
}

impl<'a> Compiler<'a> {
    fn new(m: &'a Motion, robot: &'a Robot) -> Compiler<'a> {
        Compiler {
            m,
            robot,
            inputs: Vec::new(),
            consts: Vec::new(),
            const_index: HashMap::new(),
            vals: Vec::new(),
            vregs: HashMap::new(),
            init: Block::default(),
            tick: Block::default(),
            temps: Vec::new(),
            max_temps: 0,
            code: Vec::new(),
            spans: Vec::new(),
            phases: Vec::new(),
        }
    }

    fn phase(&mut self, phase: &ir::Phase) -> Result<(), CompileError> {
        let (kind, duration, substeps) = match phase {
            ir::Phase::Slot(s) => self.slot(s)?,
            ir::Phase::Steps(ir::Steps::Moves { targets, gain, substeps, .. }) => self.steps(targets, gain, substeps)?,
            ir::Phase::Steps(ir::Steps::Wait { cycles, .. }) => (PhaseKind::Wait, self.once(cycles)?, None),
            ir::Phase::Periodic(p) => self.periodic(p)?,
            ir::Phase::Walk(w) => self.walk(w)?,
        };
        let duration = self.reg(duration)?;
        let substeps = substeps.map(|n| self.reg(n)).transpose()?;
        let (init, tick) = (std::mem::take(&mut self.init), std::mem::take(&mut self.tick));
        let (init, tick) = (self.append(init)?, self.append(tick)?);
        self.max_temps = self.max_temps.max(self.temps.len());
        self.temps.clear();
        self.phases.push(Phase { kind, init, tick, duration, substeps });
        Ok(())
    }

    fn slot(&mut self, s: &ir::Slot) -> Result<(PhaseKind, Val, Option<Val>), CompileError> {
        let duration = self.once(&s.duration)?;
        let dur = self.reg(duration)?;
        for mv in &s.moves {
            let joint = self.joint(mv.joint)?;
            let from = self.input(Input::StartAngle(joint))?;
            let to = self.expr(&mv.target, Ctx::Tick)?;
            let (pos, vel) = (self.temp(Level::Tick)?, self.temp(Level::Tick)?);
            let (p, v, from, to) = (self.reg(pos)?, self.reg(vel)?, self.reg(from)?, self.reg(to)?);
            let op = match s.interp {
                Interp::Sine => {
                    let phasei = self.expr(&mv.phasei, Ctx::Tick)?;
                    let phasef = self.expr(&mv.phasef, Ctx::Tick)?;
                    let (phasei, phasef) = (self.reg(phasei)?, self.reg(phasef)?);
                    Op::SineInterp { pos: p, vel: v, from, to, phasei, phasef, duration: dur }
                }
                Interp::Linear => Op::LinearInterp { pos: p, vel: v, from, to, duration: dur },
            };
            self.tick.ops.push((op, mv.span));
            self.emit(joint, pos, vel, &mv.gains, mv.span)?;
        }
        Ok((PhaseKind::Slot { hold: s.interp == Interp::Sine }, duration, None))
    }

    fn steps(&mut self, targets: &[ir::StepTarget], gain: &Option<Expr>, substeps: &Option<Expr>) -> Result<(PhaseKind, Val, Option<Val>), CompileError> {
        let substeps = match substeps {
            Some(n) => self.once(n)?,
            None => constant(1.0),
        };
        let gain = self.gain(gain, self.robot.default_gains.kp)?;
        for t in targets {
            let joint = self.joint(t.joint)?;
            let from = self.input(Input::StartAngle(joint))?;
            let to = self.expr(&t.angle, Ctx::Tick)?;
            let tol = self.expr(&t.tolerance, Ctx::Tick)?;
            let op = Op::Step { joint, from: self.reg(from)?, to: self.reg(to)?, tol: self.reg(tol)?, gain: self.reg(gain)? };
            self.tick.ops.push((op, t.span));
        }
        // A steps phase has no duration (it ends by convergence or the timeout); the register is unread.
        Ok((PhaseKind::Steps, constant(0.0), Some(substeps)))
    }

    fn periodic(&mut self, p: &ir::Periodic) -> Result<(PhaseKind, Val, Option<Val>), CompileError> {
        let cycle = match &p.cycle {
            Some(c) => self.once(c)?,
            None => self.longest_period(p)?,
        };
        let zero = constant(0.0);
        for o in &p.oscillators {
            let joint = self.joint(o.joint)?;
            if o.terms.is_empty() {
                self.emit(joint, zero, zero, &o.gains, o.span)?;
                continue;
            }
            let (pos, vel) = (self.temp(Level::Tick)?, self.temp(Level::Tick)?);
            let (p, v, z) = (self.reg(pos)?, self.reg(vel)?, self.reg(zero)?);
            self.tick.ops.push((Op::Mov { dst: p, a: z }, o.span));
            self.tick.ops.push((Op::Mov { dst: v, a: z }, o.span));
            for t in &o.terms {
                let amp = self.expr(&t.amplitude, Ctx::Tick)?;
                let period = self.expr(&t.period, Ctx::Tick)?;
                let omega = self.node(Node::Bin(BinOp::Div, constant(TAU), period), t.period.span, Ctx::Tick)?;
                let phase = self.expr(&t.phase, Ctx::Tick)?;
                let offset = self.expr(&t.offset, Ctx::Tick)?;
                let op = Op::FourierTerm { pos: p, vel: v, amp: self.reg(amp)?, omega: self.reg(omega)?, phase: self.reg(phase)?, offset: self.reg(offset)? };
                self.tick.ops.push((op, t.span));
            }
            self.emit(joint, pos, vel, &o.gains, o.span)?;
        }
        Ok((PhaseKind::Periodic, cycle, None))
    }

    /// An omnidirectional walk: a periodic phase whose cycle is 2π·T/Ψ (Ψ at the start); each
    /// tick computes φ_gait = φ₀ + Ψ·(s/T) and the controls, copies them into consecutive
    /// temporaries with the leg dimensions (copied once, in the init block), and per leg runs
    /// `odw` into six temporaries and emits its joints (velocity 0).
    fn walk(&mut self, w: &ir::Walk) -> Result<(PhaseKind, Val, Option<Val>), CompileError> {
        let span = w.span;
        let psi0 = self.once(&w.psi)?;
        let cycle = self.node(Node::Bin(BinOp::Div, constant(TAU * crate::runtime::CYCLE), psi0), w.psi.span, Ctx::Init)?;
        let psi = self.expr(&w.psi, Ctx::Tick)?;
        let phase = self.expr(&w.phase, Ctx::Tick)?;
        let cycles = self.node(Node::Bin(BinOp::Div, Val::Time, constant(crate::runtime::CYCLE)), span, Ctx::Tick)?;
        let turned = self.node(Node::Bin(BinOp::Mul, psi, cycles), span, Ctx::Tick)?;
        let phi = self.node(Node::Bin(BinOp::Add, phase, turned), span, Ctx::Tick)?;
        let mut values = vec![phi];
        for (name, e) in w.controls() {
            if name != "psi" {
                values.push(self.expr(e, Ctx::Tick)?);
            }
        }
        debug_assert_eq!(values.len(), ODW_ARGS as usize);
        let args = self.gather(&values, Level::Tick, span)?;
        let mut geoms = Vec::new();
        for leg in &w.legs {
            let g = leg.geometry;
            let dims = [g.thigh, g.thigh_tilt, g.shank, g.shank_tilt].map(constant);
            geoms.push(self.gather(&dims, Level::Phase, span)?);
        }
        let zero = constant(0.0);
        for (k, side) in crate::ir::odw::Side::BOTH.into_iter().enumerate() {
            let out = self.temp(Level::Tick)?;
            for _ in 1..ODW_OUT {
                self.temp(Level::Tick)?;
            }
            let leg = odw_leg(side, side == w.lead);
            let op = Op::Odw { leg, out: self.reg(out)?, args: self.reg(args)?, geom: self.reg(geoms[k])? };
            self.tick.ops.push((op, span));
            let Val::Temp(first) = out else { unreachable!("a temporary") };
            for (i, &joint) in w.legs[k].joints.iter().enumerate() {
                let joint = self.joint(joint)?;
                self.emit(joint, Val::Temp(first + i as u16), zero, &w.gains, span)?;
            }
        }
        Ok((PhaseKind::Periodic, cycle, None))
    }

    /// `values` copied into new consecutive temporaries of `level` (tick or init block); the
    /// first of them.
    fn gather(&mut self, values: &[Val], level: Level, span: Span) -> Result<Val, CompileError> {
        let temps = values.iter().map(|_| self.temp(level)).collect::<Result<Vec<_>, _>>()?;
        for (&t, &v) in temps.iter().zip(values) {
            let op = Op::Mov { dst: self.reg(t)?, a: self.reg(v)? };
            let block = if level == Level::Tick { &mut self.tick } else { &mut self.init };
            block.ops.push((op, span));
        }
        Ok(temps[0])
    }

    /// The longest period of all terms, evaluated at the phase's start (each distinct period
    /// once); 0 s when there is no term.
    fn longest_period(&mut self, p: &ir::Periodic) -> Result<Val, CompileError> {
        let mut seen = Vec::new();
        let mut longest = None;
        for t in p.oscillators.iter().flat_map(|o| &o.terms) {
            let period = self.once(&t.period)?;
            if seen.contains(&period) {
                continue;
            }
            seen.push(period);
            longest = Some(match longest {
                None => period,
                Some(l) => self.node(Node::Call2(Func::Max, l, period), t.period.span, Ctx::Init)?,
            });
        }
        Ok(longest.unwrap_or(constant(0.0)))
    }

    fn emit(&mut self, joint: u16, pos: Val, vel: Val, gains: &Gains, span: Span) -> Result<(), CompileError> {
        let d = self.robot.default_gains;
        let kp = self.gain(&gains.kp, d.kp)?;
        let ki = self.gain(&gains.ki, d.ki)?;
        let kd = self.gain(&gains.kd, d.kd)?;
        let op = Op::Emit { joint, pos: self.reg(pos)?, vel: self.reg(vel)?, kp: self.reg(kp)?, ki: self.reg(ki)?, kd: self.reg(kd)? };
        self.tick.ops.push((op, span));
        Ok(())
    }

    fn gain(&mut self, written: &Option<Expr>, default: f64) -> Result<Val, CompileError> {
        match written {
            Some(e) => self.expr(e, Ctx::Tick),
            None => Ok(constant(default)),
        }
    }

    /// An expression the phase evaluates once, at its start, frozen in a register of the init
    /// block (a sensor read directly is copied, so later ticks do not change it).
    fn once(&mut self, e: &Expr) -> Result<Val, CompileError> {
        let v = self.expr(e, Ctx::Init)?;
        if self.level(v) == Level::Tick {
            return self.node(Node::Mov(v), e.span, Ctx::Init);
        }
        Ok(v)
    }

    fn expr(&mut self, e: &Expr, ctx: Ctx) -> Result<Val, CompileError> {
        match &e.kind {
            ExprKind::Const(v) => Ok(constant(*v)),
            ExprKind::Time => match ctx {
                Ctx::Init => Ok(constant(0.0)),
                Ctx::Tick => Ok(Val::Time),
            },
            ExprKind::Sensor(i) => match self.robot.sensors.get(*i as usize) {
                Some(_) => self.input(Input::Sensor(index(*i, "sensor")?)),
                None => Err(CompileError::UnknownSensor { index: *i, robot: self.robot.name.clone() }),
            },
            ExprKind::JointAngle(j) => {
                let joint = self.joint(*j)?;
                self.input(Input::Joint(joint))
            }
            ExprKind::Param(i) => match self.m.params.get(*i as usize) {
                Some(p) if p.value.is_some() => self.input(Input::Param(index(*i, "parameter")?)),
                Some(p) => Err(CompileError::ParamWithoutValue { name: crate::ir::pretty::param_name(&p.name) }),
                None => Err(CompileError::UnknownParam { index: *i }),
            },
            ExprKind::Neg(a) => {
                let a = self.expr(a, ctx)?;
                self.node(Node::Neg(a), e.span, ctx)
            }
            ExprKind::Binary(op, a, b) => {
                let (a, b) = (self.expr(a, ctx)?, self.expr(b, ctx)?);
                // x^2 is x·x: the correctly rounded square, as rustc and LLVM also compute it.
                if *op == BinOp::Pow && b == constant(2.0) {
                    return self.node(Node::Bin(BinOp::Mul, a, a), e.span, ctx);
                }
                self.node(Node::Bin(*op, a, b), e.span, ctx)
            }
            ExprKind::Call(f, args) => {
                if args.len() != f.arity() {
                    return Err(CompileError::Arity { func: f.name(), arity: f.arity(), given: args.len() });
                }
                let args = args.iter().map(|a| self.expr(a, ctx)).collect::<Result<Vec<_>, _>>()?;
                let node = match (f, args.as_slice()) {
                    (Func::Clamp, &[x, lo, hi]) => Node::Clamp(x, lo, hi),
                    (_, &[a]) => Node::Call1(*f, a),
                    (_, &[a, b]) => Node::Call2(*f, a, b),
                    _ => return Err(CompileError::NoInstruction { func: f.name(), args: None }),
                };
                self.node(node, e.span, ctx)
            }
        }
    }

    /// The value of `n`: folded if its operands are constants, else the register of the block
    /// that already computes it, else a new instruction in the block its level and `ctx` say.
    fn node(&mut self, n: Node, span: Span, ctx: Ctx) -> Result<Val, CompileError> {
        let level = n.operands().into_iter().map(|v| self.level(v)).max().unwrap_or(Level::Const);
        if level == Level::Const {
            return Ok(constant(fold(n)));
        }
        let in_init = ctx == Ctx::Init || level == Level::Phase;
        if let Some(&v) = self.block(in_init).known.get(&n) {
            return Ok(v);
        }
        let dst = self.temp(if in_init { Level::Phase } else { Level::Tick })?;
        let op = self.op(n, dst)?;
        let block = self.block(in_init);
        block.ops.push((op, span));
        block.known.insert(n, dst);
        Ok(dst)
    }

    fn op(&mut self, n: Node, dst: Val) -> Result<Op, CompileError> {
        let dst = self.reg(dst)?;
        Ok(match n {
            Node::Mov(a) => Op::Mov { dst, a: self.reg(a)? },
            Node::Neg(a) => Op::Neg { dst, a: self.reg(a)? },
            Node::Bin(op, a, b) => {
                let (a, b) = (self.reg(a)?, self.reg(b)?);
                match op {
                    BinOp::Add => Op::Add { dst, a, b },
                    BinOp::Sub => Op::Sub { dst, a, b },
                    BinOp::Mul => Op::Mul { dst, a, b },
                    BinOp::Div => Op::Div { dst, a, b },
                    BinOp::Pow => Op::Pow { dst, a, b },
                }
            }
            Node::Call1(f, a) => Op::Call1 { f, dst, a: self.reg(a)? },
            Node::Call2(f, a, b) => Op::Call2 { f, dst, a: self.reg(a)?, b: self.reg(b)? },
            Node::Clamp(x, lo, hi) => Op::Clamp { dst, x: self.reg(x)?, lo: self.reg(lo)?, hi: self.reg(hi)? },
        })
    }

    fn block(&mut self, init: bool) -> &mut Block {
        if init {
            &mut self.init
        } else {
            &mut self.tick
        }
    }

    fn level(&self, v: Val) -> Level {
        match v {
            Val::Time => Level::Tick,
            Val::Input(i) => match self.inputs[i as usize] {
                Input::Sensor(_) | Input::Joint(_) => Level::Tick,
                Input::StartAngle(_) | Input::Param(_) => Level::Phase,
            },
            Val::Const(_) => Level::Const,
            Val::Temp(k) => self.temps[k as usize],
        }
    }

    fn joint(&self, id: u32) -> Result<u16, CompileError> {
        match self.robot.joint(id) {
            Some(_) => index(id, "joint"),
            None => Err(CompileError::UnknownJoint { id, robot: self.robot.name.clone() }),
        }
    }

    fn input(&mut self, input: Input) -> Result<Val, CompileError> {
        let i = match self.inputs.iter().position(|x| *x == input) {
            Some(i) => i,
            None => {
                self.inputs.push(input);
                self.inputs.len() - 1
            }
        };
        Ok(Val::Input(index(i, "input")?))
    }

    fn temp(&mut self, level: Level) -> Result<Val, CompileError> {
        let k = index(self.temps.len(), "temporary")?;
        self.temps.push(level);
        Ok(Val::Temp(k))
    }

    /// The virtual register of `v`.
    fn reg(&mut self, v: Val) -> Result<Reg, CompileError> {
        if let Some(&r) = self.vregs.get(&v) {
            return Ok(r);
        }
        if let Val::Const(bits) = v {
            index(self.consts.len(), "constant")?;
            self.const_index.insert(bits, self.consts.len() as u16);
            self.consts.push(f64::from_bits(bits));
        }
        let r = index(self.vals.len(), "register")?;
        self.vals.push(v);
        self.vregs.insert(v, r);
        Ok(r)
    }

    /// Moves a finished block into the program's code, returning its pc range.
    fn append(&mut self, block: Block) -> Result<std::ops::Range<u32>, CompileError> {
        let start = self.code.len();
        for (op, span) in block.ops {
            self.spans.push((pc(self.code.len())?, span));
            self.code.push(op);
        }
        Ok(pc(start)?..pc(self.code.len())?)
    }

    /// The register `v` lands in once the layout is fixed (every value `reg` has seen; the
    /// register count was checked to fit by then).
    fn physical(&self, v: Val) -> Reg {
        let first_temp = 1 + self.inputs.len() + self.consts.len();
        match v {
            Val::Time => 0,
            Val::Input(i) => 1 + i,
            Val::Const(bits) => (1 + self.inputs.len()) as Reg + self.const_index[&bits],
            Val::Temp(k) => first_temp as Reg + k,
        }
    }

    /// Lays out the registers and renumbers every operand.
    fn finish(self) -> Result<Program, CompileError> {
        let first_temp = 1 + self.inputs.len() + self.consts.len();
        let registers = index(first_temp + self.max_temps, "register")?;
        let phys: Vec<Reg> = self.vals.iter().map(|&v| self.physical(v)).collect();
        let at = |r: Reg| phys[r as usize];
        let code = self.code.into_iter().map(|op| map_regs(op, at)).collect();
        let phases = self.phases.into_iter().map(|p| Phase { duration: at(p.duration), substeps: p.substeps.map(at), ..p }).collect();
        let g = self.robot.default_gains;
        Ok(Program {
            robot: self.robot.name.clone(),
            joints: self.robot.joints.iter().map(|j| JointInfo { name: j.name.clone(), min: j.min, max: j.max, max_speed: j.max_speed }).collect(),
            sensors: self.robot.sensors.iter().map(|s| s.name.clone()).collect(),
            // A parameter used without a value was refused in `expr`; an unused one is never read.
            params: self.m.params.iter().map(|p| (p.name.clone(), p.value.unwrap_or(0.0))).collect(),
            default_gains: [g.kp, g.ki, g.kd],
            control: self.m.control,
            step_timeout: self.m.step_timeout,
            repeat: self.m.repeat,
            inputs: self.inputs,
            consts: self.consts,
            registers,
            code,
            phases,
            spans: self.spans,
        })
    }
}

fn constant(v: f64) -> Val {
    Val::Const(v.to_bits())
}

/// The value of a node whose operands are all constants, computed with the VM's functions.
fn fold(n: Node) -> f64 {
    let c = |v: Val| match v {
        Val::Const(bits) => f64::from_bits(bits),
        _ => f64::NAN, // never: only constant nodes are folded
    };
    match n {
        Node::Mov(a) => c(a),
        Node::Neg(a) => -c(a),
        Node::Bin(op, a, b) => apply_binary(op, c(a), c(b)),
        Node::Call1(f, a) => f.apply1(c(a)),
        Node::Call2(f, a, b) => f.apply2(c(a), c(b)),
        Node::Clamp(x, lo, hi) => crate::math::clamp(c(x), c(lo), c(hi)),
    }
}

/// `i` as a 16-bit index, or why not.
fn index(i: impl TryInto<u16> + TryInto<u64> + Copy, what: &'static str) -> Result<u16, CompileError> {
    i.try_into().map_err(|_| CompileError::TooManyIndices { what, index: TryInto::<u64>::try_into(i).unwrap_or(u64::MAX) })
}

fn pc(i: usize) -> Result<u32, CompileError> {
    u32::try_from(i).map_err(|_| CompileError::TooManyInstructions)
}

/// `op` with every register operand replaced by `f(register)`.
fn map_regs(op: Op, f: impl Fn(Reg) -> Reg) -> Op {
    match op {
        Op::Mov { dst, a } => Op::Mov { dst: f(dst), a: f(a) },
        Op::Neg { dst, a } => Op::Neg { dst: f(dst), a: f(a) },
        Op::Add { dst, a, b } => Op::Add { dst: f(dst), a: f(a), b: f(b) },
        Op::Sub { dst, a, b } => Op::Sub { dst: f(dst), a: f(a), b: f(b) },
        Op::Mul { dst, a, b } => Op::Mul { dst: f(dst), a: f(a), b: f(b) },
        Op::Div { dst, a, b } => Op::Div { dst: f(dst), a: f(a), b: f(b) },
        Op::Pow { dst, a, b } => Op::Pow { dst: f(dst), a: f(a), b: f(b) },
        Op::Call1 { f: g, dst, a } => Op::Call1 { f: g, dst: f(dst), a: f(a) },
        Op::Call2 { f: g, dst, a, b } => Op::Call2 { f: g, dst: f(dst), a: f(a), b: f(b) },
        Op::Clamp { dst, x, lo, hi } => Op::Clamp { dst: f(dst), x: f(x), lo: f(lo), hi: f(hi) },
        Op::FourierTerm { pos, vel, amp, omega, phase, offset } => {
            Op::FourierTerm { pos: f(pos), vel: f(vel), amp: f(amp), omega: f(omega), phase: f(phase), offset: f(offset) }
        }
        Op::SineInterp { pos, vel, from, to, phasei, phasef, duration } => {
            Op::SineInterp { pos: f(pos), vel: f(vel), from: f(from), to: f(to), phasei: f(phasei), phasef: f(phasef), duration: f(duration) }
        }
        Op::LinearInterp { pos, vel, from, to, duration } => Op::LinearInterp { pos: f(pos), vel: f(vel), from: f(from), to: f(to), duration: f(duration) },
        Op::Emit { joint, pos, vel, kp, ki, kd } => Op::Emit { joint, pos: f(pos), vel: f(vel), kp: f(kp), ki: f(ki), kd: f(kd) },
        Op::Step { joint, from, to, tol, gain } => Op::Step { joint, from: f(from), to: f(to), tol: f(tol), gain: f(gain) },
        // Each block is consecutive temporaries: its first register locates it.
        Op::Odw { leg, out, args, geom } => Op::Odw { leg, out: f(out), args: f(args), geom: f(geom) },
    }
}
