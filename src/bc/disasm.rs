//! The text form of a program, for snapshots and `mdlc disasm`: a header (robot, register
//! layout, parameters, inputs, constants), then each phase with its init and tick blocks, one
//! instruction per line:
//!
//! ```text
//!   12: fourier r40, r41 += amp r2=$A1 omega r39 phase r3=$phi1 offset r14=$alpha1  # 23:29 <sine amplitude="$A1" ...
//! ```
//!
//! Registers are written `r7`; inputs, constants and `r0` carry what they hold (`r3=gyro.x`,
//! `r12=0.4`, `r0=s`); joints are named. With the source text, each line ends with
//! `# line:col` of the IR node it came from and the start of that node's text. Programs that
//! did not pass the verifier print too (an out-of-range index is printed bare).

use super::op::{block, Func, Kind, Op, Reg};
use super::program::{Control, Input, PhaseKind, Program};
use crate::ir::pretty::{num, param_name};
use crate::span::Span;
use std::fmt::Write;

/// How much of a node's source text a line shows.
const SNIPPET: usize = 40;

pub fn disasm(p: &Program, src: Option<&str>) -> String {
    let d = Disasm { p };
    let mut out = String::new();
    let first_temp = p.first_temp();
    let _ = writeln!(out, "program for robot {}", p.robot);
    let range = |what: &str, start: usize, n: usize| match n {
        0 => format!("no {what}"),
        1 => format!("r{start} {what}"),
        _ => format!("r{start}-r{} {what}", start + n - 1),
    };
    let _ = writeln!(
        out,
        "registers {}: r0 = s (the look-ahead time, s), {}, {}, {}",
        p.registers,
        range("inputs", 1, p.inputs.len()),
        range("constants", 1 + p.inputs.len(), p.consts.len()),
        range("temporaries", first_temp, (p.registers as usize).saturating_sub(first_temp))
    );
    let [kp, ki, kd] = p.default_gains;
    match p.control {
        Control::Pid => {
            let _ = writeln!(out, "control PID, default gains kp {}, ki {}, kd {}", num(kp), num(ki), num(kd));
        }
        Control::FcpStep => {
            let _ = writeln!(out, "control FCP step rule (no gains)");
        }
    }
    match p.repeat {
        Some(crate::ir::Repeat::Forever) => {
            let _ = writeln!(out, "repeat until stopped");
        }
        Some(crate::ir::Repeat::Times(n)) => {
            let _ = writeln!(out, "repeat {n} times");
        }
        None => {}
    }
    for (name, value) in &p.params {
        let _ = writeln!(out, "param {} = {}", param_name(name), num(*value));
    }
    for i in 0..p.inputs.len() {
        let _ = writeln!(out, "input {}", d.reg(p.input_reg(i)));
    }
    for i in 0..p.consts.len() {
        let _ = writeln!(out, "const {}", d.reg(p.const_reg(i)));
    }
    for (i, phase) in p.phases.iter().enumerate() {
        let what = match phase.kind {
            PhaseKind::Slot { hold: true } => format!("slot, unmoved joints hold, duration {} s", d.reg(phase.duration)),
            PhaseKind::Slot { hold: false } => format!("slot, unmoved joints inactive, duration {} s", d.reg(phase.duration)),
            PhaseKind::Steps => {
                let n = phase.substeps.map_or_else(|| "?".to_string(), |r| d.reg(r));
                format!("steps, sub-steps {n}, until every joint is within its tolerance or the timeout ({} s)", num(p.step_timeout))
            }
            PhaseKind::Wait => format!("wait, {} cycles", d.reg(phase.duration)),
            PhaseKind::Periodic => format!("periodic, cycle {} s", d.reg(phase.duration)),
        };
        let _ = writeln!(out, "\nphase {i}: {what}");
        for (name, range) in [("init", &phase.init), ("tick", &phase.tick)] {
            if range.is_empty() {
                let _ = writeln!(out, "  {name}: (empty)");
                continue;
            }
            let _ = writeln!(out, "  {name}:");
            for pc in range.clone() {
                let Some(op) = p.code.get(pc as usize) else {
                    let _ = writeln!(out, "  {pc:4}: (outside the code)");
                    continue;
                };
                let _ = write!(out, "  {pc:4}: {}", d.op(op));
                if let (Some(src), Some(span)) = (src, d.span(pc)) {
                    let (line, col) = crate::diag::line_col(src, span.start);
                    let _ = write!(out, "  # {line}:{col} {}", snippet(src, span));
                }
                out.push('\n');
            }
        }
    }
    out
}

struct Disasm<'a> {
    p: &'a Program,
}

impl Disasm<'_> {
    /// A register with what it holds, if it is not a temporary.
    fn reg(&self, r: Reg) -> String {
        let p = self.p;
        let i = r as usize;
        if r == Program::TIME {
            return "r0=s".to_string();
        }
        if let Some(input) = p.inputs.get(i.wrapping_sub(1)) {
            return format!("r{r}={}", self.input(input));
        }
        if let Some(c) = p.consts.get(i.wrapping_sub(1 + p.inputs.len())) {
            return format!("r{r}={}", num(*c));
        }
        format!("r{r}")
    }

    fn input(&self, input: &Input) -> String {
        let p = self.p;
        match *input {
            Input::Sensor(s) => p.sensors.get(s as usize).cloned().unwrap_or_else(|| format!("sensor#{s}")),
            Input::Joint(j) => format!("joint.{}", self.joint(j)),
            Input::StartAngle(j) => format!("start.{}", self.joint(j)),
            Input::Param(i) => p.params.get(i as usize).map_or_else(|| format!("param#{i}"), |(name, _)| param_name(name)),
        }
    }

    fn joint(&self, j: u16) -> String {
        self.p.joints.get(j as usize).map_or_else(|| format!("joint#{j}"), |info| info.name.clone())
    }

    fn span(&self, pc: u32) -> Option<Span> {
        let spans = &self.p.spans;
        spans.binary_search_by_key(&pc, |(at, _)| *at).ok().map(|i| spans[i].1)
    }

    /// The instruction in its syntax of `bc::op::INSTRUCTIONS`, each operand by its kind.
    fn op(&self, op: &Op) -> String {
        let operands: Vec<_> = op.each_operand().collect();
        let mut out = String::new();
        let mut rest = op.info().syntax;
        while let Some(open) = rest.find('{') {
            out.push_str(&rest[..open]);
            let close = rest[open..].find('}').map_or(rest.len(), |c| open + c);
            let name = &rest[open + 1..close];
            if let Some(&(o, x)) = operands.iter().find(|(o, _)| o.name == name) {
                out.push_str(&self.operand(o.kind, x));
            }
            rest = rest.get(close + 1..).unwrap_or("");
        }
        out.push_str(rest);
        out
    }

    fn operand(&self, kind: Kind, x: u16) -> String {
        match kind {
            Kind::Read | Kind::Write | Kind::Update => self.reg(x),
            Kind::WriteBlock(n) => format!("r{}-r{}", x, x.saturating_add(n - 1)),
            Kind::ReadBlock(n) => block(x, n).map(|r| self.reg(r)).collect::<Vec<_>>().join(" "),
            Kind::Joint => self.joint(x),
            Kind::Func1 => Func::UNARY.get(x as usize).map_or("?", |f| f.name()).to_string(),
            Kind::Func2 => Func::BINARY.get(x as usize).map_or("?", |f| f.name()).to_string(),
            Kind::Leg => format!("{} {}", if x & 1 == 0 { "left" } else { "right" }, if x & 2 == 0 { "leading" } else { "trailing" }),
        }
    }
}

/// The start of a node's source text on one line, whitespace collapsed.
fn snippet(src: &str, span: Span) -> String {
    let text = src.get(span.range()).unwrap_or("");
    let words: Vec<&str> = text.split_whitespace().collect();
    let line = words.join(" ");
    if line.chars().count() <= SNIPPET {
        line
    } else {
        let cut: String = line.chars().take(SNIPPET - 1).collect();
        format!("{cut}…")
    }
}
