//! ArithExpression → IR expression: variables, parameters and functions resolved, constants
//! folded.

use super::{msg, Lower};
use crate::diag::did_you_mean;
use crate::ir::{apply_binary, Expr, ExprKind, Func};
use crate::span::Span;
use crate::syntax::ast::{self, BinOp};

pub use crate::vocab::{JOINT_PREFIX, TIME};

impl Lower<'_> {
    /// Lowers an expression, or reports why not and returns `None`.
    pub(super) fn expr(&mut self, e: &ast::Expr) -> Option<Expr> {
        let span = e.span;
        let kind = match &e.kind {
            ast::ExprKind::Number(v) => ExprKind::Const(*v),
            ast::ExprKind::Pi => ExprKind::Const(std::f64::consts::PI),
            ast::ExprKind::Var(name) => self.variable(name, span)?,
            ast::ExprKind::PosParam(i) => ExprKind::Param(self.param(&format!("p{i}"), span)),
            ast::ExprKind::NamedParam(name) => ExprKind::Param(self.param(name, span)),
            ast::ExprKind::Neg(a) => ExprKind::Neg(Box::new(self.expr(a)?)),
            ast::ExprKind::Abs(a) => ExprKind::Call(Func::Abs, vec![self.expr(a)?]),
            ast::ExprKind::Binary(op, a, b) => {
                let (a, b) = (self.expr(a), self.expr(b));
                let (a, b) = (a?, b?);
                if *op == BinOp::Div && b.as_const() == Some(0.0) {
                    self.diags.push(msg::division_by_zero(b.span));
                    return None;
                }
                ExprKind::Binary(*op, Box::new(a), Box::new(b))
            }
            ast::ExprKind::Call { name, name_span, args } => {
                let lowered: Vec<Option<Expr>> = args.iter().map(|a| self.expr(a)).collect();
                let Some(f) = Func::from_name(name) else {
                    self.diags.push(msg::unknown_function(name, *name_span));
                    return None;
                };
                if args.len() != f.arity() {
                    self.diags.push(msg::wrong_arity(f, args.len(), span));
                    return None;
                }
                ExprKind::Call(f, lowered.into_iter().collect::<Option<Vec<_>>>()?)
            }
        };
        Some(fold(kind, span))
    }

    /// Lowers an expression that must be a constant (parameter declarations).
    pub(super) fn constant(&mut self, e: &ast::Expr) -> Option<f64> {
        let lowered = self.expr(e)?;
        match lowered.as_const() {
            Some(v) => Some(v),
            None => {
                self.diags.push(msg::not_constant(lowered.span));
                None
            }
        }
    }

    fn variable(&mut self, name: &str, span: Span) -> Option<ExprKind> {
        if name == TIME {
            return Some(ExprKind::Time);
        }
        if let Some(i) = self.robot.sensors.iter().position(|s| s.name == name) {
            return Some(ExprKind::Sensor(i as u32));
        }
        if let Some(joint) = name.strip_prefix(JOINT_PREFIX).and_then(|j| self.robot.joint_by_name(j)) {
            return Some(ExprKind::JointAngle(joint.id));
        }
        let mut known: Vec<String> = vec![TIME.to_string()];
        known.extend(self.robot.sensors.iter().map(|s| s.name.clone()));
        known.extend(self.robot.joints.iter().map(|j| format!("{JOINT_PREFIX}{}", j.name)));
        let suggestion = did_you_mean(name, known.iter().map(String::as_str)).map(str::to_string);
        self.diags.push(msg::unknown_variable(name, span, &self.robot.name).with_suggested_fix(suggestion.as_deref(), span, str::to_string));
        None
    }
}

/// Builds a node, evaluating it now when every operand is a constant (and the result is finite:
/// `sqrt(-1)` is left for the checker to report where it was written).
pub fn fold(kind: ExprKind, span: Span) -> Expr {
    let value = match &kind {
        ExprKind::Neg(a) => a.as_const().map(|a| -a),
        ExprKind::Binary(op, a, b) => a.as_const().zip(b.as_const()).map(|(a, b)| apply_binary(*op, a, b)),
        ExprKind::Call(f, args) => {
            let vals: Option<Vec<f64>> = args.iter().map(Expr::as_const).collect();
            vals.map(|v| f.apply(&v))
        }
        _ => None,
    };
    match value {
        Some(v) if v.is_finite() => Expr::constant(v, span),
        _ => Expr { kind, span },
    }
}
