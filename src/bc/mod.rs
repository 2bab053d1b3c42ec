//! Bytecode: the compact, verified form a motion runs as. `compile` turns the Motion IR into a
//! [`Program`]; `encode` writes it as a `.mdlb` file and `load` reads one back, verifying every
//! index and register before anything runs; `disasm` prints the text form used in snapshots.
//! The format is documented in docs/bytecode.md.
//!
//! Architecture invariant: the VM only ever sees a [`Verified`] program; instructions carry no
//! spans (the optional side table maps pc → span).

pub mod compile;
pub mod disasm;
pub mod encode;
pub mod load;
pub mod op;
pub mod program;
mod wire;

pub use op::{Func, Op, Reg};
pub use program::{Control, Input, JointInfo, Phase, PhaseKind, Program, Verified};
