//! The verifier: every rule of docs/bytecode.md ("The verifier") checked on a program, however
//! it was made (loaded from a file or compiled); the only way to make a [`Verified`].

use super::LoadError;
use crate::bc::op::Op;
use crate::bc::program::{Input, PhaseKind, Program, Verified};

/// Checks every rule of docs/bytecode.md ("The verifier") on a program, however it was made.
pub fn verify(p: Program) -> Result<Verified, LoadError> {
    check(&p)?;
    Ok(Verified::checked(p))
}

fn finite(what: impl FnOnce() -> String, value: f64) -> Result<(), LoadError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(LoadError::NonFinite { what: what(), value })
    }
}

fn check(p: &Program) -> Result<(), LoadError> {
    check_numbers(p)?;
    check_code(p)?;
    check_phases(p)?;
    check_spans(p)
}

/// Rules 23–27: the joint table, the gains, parameters, constants and the step timeout.
fn check_numbers(p: &Program) -> Result<(), LoadError> {
    for j in &p.joints {
        finite(|| format!("the minimum of joint `{}`", j.name), j.min)?;
        finite(|| format!("the maximum of joint `{}`", j.name), j.max)?;
        finite(|| format!("the maximum speed of joint `{}`", j.name), j.max_speed)?;
        if j.min > j.max {
            return Err(LoadError::JointRange { joint: j.name.clone(), min: j.min, max: j.max });
        }
        if j.max_speed <= 0.0 {
            return Err(LoadError::MaxSpeed { joint: j.name.clone(), max_speed: j.max_speed });
        }
    }
    for (g, name) in p.default_gains.iter().zip(["kp", "ki", "kd"]) {
        finite(|| format!("the default gain {name}"), *g)?;
    }
    if !(p.step_timeout > 0.0 && p.step_timeout.is_finite()) {
        return Err(LoadError::StepTimeout { value: p.step_timeout });
    }
    for (name, v) in &p.params {
        finite(|| format!("parameter `{name}`"), *v)?;
    }
    for (i, c) in p.consts.iter().enumerate() {
        finite(|| format!("constant {i}"), *c)?;
    }
    Ok(())
}

/// Rules 28–32, 43 and 44: the register layout, the inputs and every instruction's operands.
fn check_code(p: &Program) -> Result<(), LoadError> {
    let first_temp = p.first_temp();
    if (p.registers as usize) < first_temp {
        return Err(LoadError::TooFewRegisters { registers: p.registers, needed: first_temp });
    }
    for (input, x) in p.inputs.iter().enumerate() {
        let (kind, index, count) = match *x {
            Input::Sensor(i) => ("sensor", i, p.sensors.len()),
            Input::Joint(i) => ("joint", i, p.joints.len()),
            Input::StartAngle(i) => ("the start angle of joint", i, p.joints.len()),
            Input::Param(i) => ("parameter", i, p.params.len()),
        };
        if index as usize >= count {
            return Err(LoadError::InputIndex { input, kind, index, count });
        }
    }

    for (pc, op) in p.code.iter().enumerate() {
        if let Some(reg) = op.reads().chain(op.writes()).find(|&r| r >= p.registers) {
            return Err(LoadError::RegisterOutOfRange { pc, reg, registers: p.registers });
        }
        if let Some(reg) = op.writes().find(|&r| (r as usize) < first_temp) {
            return Err(LoadError::WritesReserved { pc, reg, first_temp });
        }
        if let Some(joint) = op.joint().filter(|&j| j as usize >= p.joints.len()) {
            return Err(LoadError::JointIndex { pc, joint, joints: p.joints.len() });
        }
        let called = match *op {
            Op::Odw { leg, .. } if leg > 3 => return Err(LoadError::OdwLeg { pc, leg }),
            Op::Call1 { f, .. } => Some((f, 1)),
            Op::Call2 { f, .. } => Some((f, 2)),
            _ => None,
        };
        if let Some((f, given)) = called.filter(|&(f, given)| f.arity() != given) {
            return Err(LoadError::FunctionArity { pc, function: f.name(), given, arity: f.arity() });
        }
    }

    Ok(())
}

/// Rules 33–39: the phase table and the data flow of each phase's blocks.
fn check_phases(p: &Program) -> Result<(), LoadError> {
    let first_temp = p.first_temp();
    let mut blocks = Vec::new();
    for (phase, ph) in p.phases.iter().enumerate() {
        for (block, r) in [("init", &ph.init), ("tick", &ph.tick)] {
            if r.start > r.end || r.end as usize > p.code.len() {
                return Err(LoadError::PhaseRange { phase, block, start: r.start, end: r.end, code: p.code.len() });
            }
            if r.start < r.end {
                blocks.push((r.start, r.end, phase, block));
            }
        }
        for (what, reg) in [("duration", Some(ph.duration)), ("sub-step count", ph.substeps)] {
            if let Some(reg) = reg.filter(|&r| r >= p.registers) {
                return Err(LoadError::PhaseRegister { phase, what, reg, registers: p.registers });
            }
        }
        if (ph.kind == PhaseKind::Steps) != ph.substeps.is_some() {
            return Err(LoadError::Substeps { phase, kind: ph.kind });
        }
    }
    blocks.sort();
    for w in blocks.windows(2) {
        let ((_, end, phase, block), (start, _, other_phase, other_block)) = (w[0], w[1]);
        if start < end {
            return Err(LoadError::PhaseOverlap { phase: other_phase, block: other_block, other_phase: phase, other_block: block });
        }
    }

    let mut written = vec![false; p.registers as usize];
    for (phase, ph) in p.phases.iter().enumerate() {
        written.iter_mut().for_each(|w| *w = false);
        flow(p, phase, "init", ph.init.clone(), &mut written)?;
        for (what, reg) in [("duration", Some(ph.duration)), ("sub-step count", ph.substeps)] {
            if let Some(reg) = reg.filter(|&r| r as usize >= first_temp && !written[r as usize]) {
                return Err(LoadError::PhaseRegisterUnwritten { phase, what, reg });
            }
        }
        flow(p, phase, "tick", ph.tick.clone(), &mut written)?;
    }

    Ok(())
}

/// Rules 40–42: the source table.
fn check_spans(p: &Program) -> Result<(), LoadError> {
    for (index, &(pc, span)) in p.spans.iter().enumerate() {
        if pc as usize >= p.code.len() {
            return Err(LoadError::SpanPc { index, pc, code: p.code.len() });
        }
        if index > 0 && pc <= p.spans[index - 1].0 {
            return Err(LoadError::SpanOrder { index, pc, previous: p.spans[index - 1].0 });
        }
        if span.start > span.end {
            return Err(LoadError::SpanReversed { index, start: span.start, end: span.end });
        }
    }
    Ok(())
}

/// Checks one block's reads of temporaries against `written` (what ran before it in the phase)
/// and records its writes there; also where `Emit` and `Step` may appear.
fn flow(p: &Program, phase: usize, block: &'static str, code: std::ops::Range<u32>, written: &mut [bool]) -> Result<(), LoadError> {
    let first_temp = p.first_temp();
    for pc in code.start as usize..code.end as usize {
        let op = &p.code[pc];
        let message = match op {
            Op::Emit { .. } | Op::Step { .. } if block == "init" => Some("an init block computes durations and counts; it commands no joint"),
            Op::Step { .. } if p.phases[phase].kind != PhaseKind::Steps => Some("`step` belongs in step phases only"),
            _ => None,
        };
        if let Some(message) = message {
            return Err(LoadError::Misplaced { pc, phase, message });
        }
        if let Some(reg) = op.reads().find(|&r| r as usize >= first_temp && !written[r as usize]) {
            return Err(LoadError::Uninitialized { pc, reg, phase, block });
        }
        for w in op.writes() {
            written[w as usize] = true;
        }
    }
    Ok(())
}
