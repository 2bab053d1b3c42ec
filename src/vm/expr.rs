//! One ArithExpression compiled to bytecode and run by the engine's interpreter on its own: the
//! measure of the interpreter against native code (benches/vm.rs) and a way for tools to
//! evaluate a formula as the engine would. `driver::expression` makes one from text.

use super::engine::{exec, translate, Cx};
use super::fuse::Inst;
use crate::bc::op::Reg;
use crate::bc::program::{Input, Verified};

/// A compiled expression with its register file.
pub struct Expression {
    program: crate::bc::program::Program,
    /// Both blocks, init then tick, as the interpreter runs them.
    code: Vec<Inst>,
    regs: Vec<f64>,
    result: usize,
}

impl Expression {
    /// The expression a verified program of one periodic phase computes into register `result`
    /// (`bc::compile::compile_expression`'s shape: its init block, then its tick block);
    /// `None` if `result` is not one of its registers.
    pub fn from_verified(program: Verified, result: Reg) -> Option<Expression> {
        let program = program.program().clone();
        if result >= program.registers {
            return None;
        }
        let mut regs = vec![0.0; program.registers as usize];
        let first = program.const_reg(0) as usize;
        regs[first..first + program.consts.len()].copy_from_slice(&program.consts);
        let (blocks, ranges) = translate(&program);
        debug_assert_eq!(ranges.len(), 1);
        Some(Expression { program, code: blocks, regs, result: usize::from(result) })
    }

    /// The value at time `t` (s) with sensor values by the robot's sensor index and parameter
    /// values in order of first use; anything missing, and joint angles, read NaN.
    pub fn eval(&mut self, t: f64, sensors: &[f64], params: &[f64]) -> f64 {
        let get = |xs: &[f64], i: u16| xs.get(i as usize).copied().unwrap_or(f64::NAN);
        self.regs[0] = t;
        for (r, input) in self.regs[1..].iter_mut().zip(&self.program.inputs) {
            *r = match *input {
                Input::Sensor(i) => get(sensors, i),
                Input::Param(i) => get(params, i),
                Input::Joint(_) | Input::StartAngle(_) => f64::NAN,
            };
        }
        let mut cx = Cx { joints: &mut [], measured: &[], fraction: 1.0, within: true, worst: None };
        // The one phase's init block, then its tick block: they are the whole code, in order.
        // SAFETY: `self.code` is the translation of a verified program and `self.regs` its
        // register file, sized to its register count in `from_verified`.
        unsafe { exec(&self.code, &mut self.regs, &mut cx) };
        self.regs[self.result]
    }
}
