//! Superinstructions the engine makes when it loads a verified program: the file format and the
//! disassembly know only `bc::Op`; the interpreter runs [`Inst`], where two adjacent
//! instructions of a common shape are one (one dispatch instead of two): a product immediately
//! summed (`a·b + c`), and a function value immediately scaled (`k·sin(x)`, the shape of every
//! term of a Fourier sum written out). The result is bit for bit the one of the two
//! instructions: the first value is rounded and stored in its register (later instructions may
//! read it), then used.

use crate::bc::op::{Func, Op, Reg};

/// An instruction as the interpreter runs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Inst {
    Op(Op),
    /// `t = a·b; d = t + c` (`c` read after `t` is written, so `c = t` gives `t + t`).
    MulAdd {
        t: Reg,
        d: Reg,
        a: Reg,
        b: Reg,
        c: Reg,
    },
    /// `t = f(x); d = k·t` (`k` read after `t` is written).
    CallMul {
        t: Reg,
        d: Reg,
        f: Func,
        x: Reg,
        k: Reg,
    },
}

/// The operand of a sum or product that is not `t`, if the other is `t`.
fn other(t: Reg, x: Reg, y: Reg) -> Option<Reg> {
    if x == t {
        Some(y)
    } else if y == t {
        Some(x)
    } else {
        None
    }
}

/// `block[i]` and `block[i + 1]` as a product and the sum that uses it.
fn mul_add(block: &[Op], i: usize) -> Option<Inst> {
    match (block.get(i)?, block.get(i + 1)?) {
        // IEEE addition and multiplication are commutative: `x + t` and `t + x` are one number.
        (&Op::Mul { dst: t, a, b }, &Op::Add { dst: d, a: x, b: y }) => Some(Inst::MulAdd { t, d, a, b, c: other(t, x, y)? }),
        _ => None,
    }
}

/// Translates one block. Never fuses across blocks: each block is translated on its own.
pub(super) fn fuse(block: &[Op], out: &mut Vec<Inst>) {
    let mut i = 0;
    while i < block.len() {
        let fused = mul_add(block, i).or_else(|| match (block[i], block.get(i + 1)) {
            // A product already summed right after keeps that fusion instead.
            (Op::Call1 { f, dst: t, a: x }, Some(&Op::Mul { dst: d, a, b })) if mul_add(block, i + 1).is_none() => {
                other(t, a, b).map(|k| Inst::CallMul { t, d, f, x, k })
            }
            _ => None,
        });
        match fused {
            Some(inst) => {
                out.push(inst);
                i += 2;
            }
            None => {
                out.push(Inst::Op(block[i]));
                i += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_product_feeding_the_next_sum_is_fused_and_nothing_else_is() {
        let code = [
            Op::Mul { dst: 5, a: 1, b: 2 },
            Op::Add { dst: 6, a: 3, b: 5 },
            Op::Mul { dst: 7, a: 1, b: 2 },
            Op::Add { dst: 8, a: 7, b: 7 },
            Op::Mul { dst: 9, a: 1, b: 2 },
            Op::Add { dst: 10, a: 3, b: 4 },
            Op::Mul { dst: 11, a: 1, b: 2 },
        ];
        let mut out = Vec::new();
        fuse(&code, &mut out);
        assert_eq!(
            out,
            vec![
                Inst::MulAdd { t: 5, d: 6, a: 1, b: 2, c: 3 },
                Inst::MulAdd { t: 7, d: 8, a: 1, b: 2, c: 7 },
                Inst::Op(code[4]),
                Inst::Op(code[5]),
                Inst::Op(code[6]),
            ]
        );
    }

    #[test]
    fn a_scaled_function_value_is_fused_unless_its_product_is_summed_next() {
        let code = [
            Op::Call1 { f: Func::Sin, dst: 5, a: 1 },
            Op::Mul { dst: 6, a: 2, b: 5 },
            Op::Call1 { f: Func::Cos, dst: 7, a: 1 },
            Op::Mul { dst: 8, a: 7, b: 3 },
            Op::Add { dst: 9, a: 8, b: 6 },
        ];
        let mut out = Vec::new();
        fuse(&code, &mut out);
        assert_eq!(out, vec![Inst::CallMul { t: 5, d: 6, f: Func::Sin, x: 1, k: 2 }, Inst::Op(code[2]), Inst::MulAdd { t: 8, d: 9, a: 7, b: 3, c: 6 },]);
    }
}
