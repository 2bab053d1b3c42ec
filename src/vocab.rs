//! The words of ArithExpression that every layer shares: the binary operators, the time variable
//! and the prefix of joint-angle variables. A leaf: the surface syntax, the IR and its printer
//! use these without depending on each other.

/// The variable holding the time since the phase began, in seconds.
pub const TIME: &str = "t";
/// Prefix of the variables holding measured joint angles: `joint.LKnee`.
pub const JOINT_PREFIX: &str = "joint.";

/// A binary operator of ArithExpression.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

impl BinOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Pow => "^",
        }
    }
}
