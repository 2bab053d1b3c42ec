//! Interval analysis: the range of values an expression can take, given the ranges of what it
//! reads (time, declared sensor ranges, joint limits, parameter ranges). Sound: the true value
//! always lies inside the computed interval (or the interval is unbounded); NaN never appears in
//! a bound.

use super::{BinOp, Expr, ExprKind, Func};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
}

impl Interval {
    pub const ALL: Interval = Interval { lo: f64::NEG_INFINITY, hi: f64::INFINITY };

    pub fn new(lo: f64, hi: f64) -> Interval {
        if lo.is_nan() || hi.is_nan() {
            return Interval::ALL;
        }
        Interval { lo: lo.min(hi), hi: lo.max(hi) }
    }

    pub fn point(v: f64) -> Interval {
        Interval::new(v, v)
    }

    pub fn is_point(self) -> bool {
        self.lo == self.hi
    }

    pub fn contains(self, v: f64) -> bool {
        self.lo <= v && v <= self.hi
    }

    pub fn is_bounded(self) -> bool {
        self.lo.is_finite() && self.hi.is_finite()
    }

    fn hull(values: &[f64]) -> Interval {
        if values.iter().any(|v| v.is_nan()) {
            return Interval::ALL;
        }
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Interval::new(lo, hi)
    }

    pub fn abs(self) -> Interval {
        if self.lo >= 0.0 {
            self
        } else if self.hi <= 0.0 {
            -self
        } else {
            Interval::new(0.0, (-self.lo).max(self.hi))
        }
    }

    pub fn pow(self, e: Interval) -> Interval {
        if e.is_point() && e.lo.fract() == 0.0 && e.lo.abs() <= 64.0 {
            let n = e.lo as i32;
            let base = if n % 2 == 0 { self.abs() } else { self };
            if n < 0 && base.contains(0.0) {
                return Interval::ALL;
            }
            return Interval::hull(&[base.lo.powi(n), base.hi.powi(n)]);
        }
        if self.lo > 0.0 {
            // x^y = exp(y·ln x) is bilinear in (y, ln x): the extremes are at the corners.
            return Interval::hull(&[self.lo.powf(e.lo), self.lo.powf(e.hi), self.hi.powf(e.lo), self.hi.powf(e.hi)]);
        }
        Interval::ALL
    }

    pub fn sin(self) -> Interval {
        if !self.is_bounded() || self.hi - self.lo >= TAU {
            return Interval::new(-1.0, 1.0);
        }
        let mut r = Interval::hull(&[self.lo.sin(), self.hi.sin()]);
        // Does the interval hold a maximum (π/2 + 2kπ) or a minimum (−π/2 + 2kπ)?
        let holds = |x: f64| ((self.lo - x) / TAU).ceil() * TAU + x <= self.hi;
        if holds(FRAC_PI_2) {
            r.hi = 1.0;
        }
        if holds(-FRAC_PI_2) {
            r.lo = -1.0;
        }
        r
    }

    pub fn cos(self) -> Interval {
        (self + Interval::point(FRAC_PI_2)).sin()
    }

    pub fn tan(self) -> Interval {
        if !self.is_bounded() || self.hi - self.lo >= PI {
            return Interval::ALL;
        }
        // A pole at π/2 + kπ inside?
        let k = ((self.lo - FRAC_PI_2) / PI).ceil();
        if k * PI + FRAC_PI_2 <= self.hi {
            return Interval::ALL;
        }
        Interval::new(self.lo.tan(), self.hi.tan())
    }

    fn monotone(self, f: fn(f64) -> f64) -> Interval {
        Interval::hull(&[f(self.lo), f(self.hi)])
    }

    fn clamp_domain(self, lo: f64, hi: f64) -> Interval {
        Interval::new(self.lo.clamp(lo, hi), self.hi.clamp(lo, hi))
    }

    pub fn min(self, o: Interval) -> Interval {
        Interval::new(self.lo.min(o.lo), self.hi.min(o.hi))
    }

    pub fn max(self, o: Interval) -> Interval {
        Interval::new(self.lo.max(o.lo), self.hi.max(o.hi))
    }

    pub fn call(f: Func, a: &[Interval]) -> Interval {
        match f {
            Func::Sin => a[0].sin(),
            Func::Cos => a[0].cos(),
            Func::Tan => a[0].tan(),
            Func::Asin => a[0].clamp_domain(-1.0, 1.0).monotone(f64::asin),
            Func::Acos => a[0].clamp_domain(-1.0, 1.0).monotone(f64::acos),
            Func::Atan => a[0].monotone(f64::atan),
            Func::Atan2 => Interval::new(-PI, PI),
            Func::Sqrt => a[0].clamp_domain(0.0, f64::INFINITY).monotone(f64::sqrt),
            Func::Abs => a[0].abs(),
            Func::Min => a[0].min(a[1]),
            Func::Max => a[0].max(a[1]),
            Func::Clamp => a[0].min(a[2]).max(a[1]),
            Func::Exp => a[0].monotone(f64::exp),
            Func::Ln => {
                if a[0].hi <= 0.0 {
                    Interval::ALL
                } else {
                    Interval::new(if a[0].lo <= 0.0 { f64::NEG_INFINITY } else { a[0].lo.ln() }, a[0].hi.ln())
                }
            }
        }
    }
}

impl std::ops::Add for Interval {
    type Output = Interval;
    fn add(self, o: Interval) -> Interval {
        Interval::new(self.lo + o.lo, self.hi + o.hi)
    }
}

impl std::ops::Neg for Interval {
    type Output = Interval;
    fn neg(self) -> Interval {
        Interval::new(-self.hi, -self.lo)
    }
}

impl std::ops::Sub for Interval {
    type Output = Interval;
    fn sub(self, o: Interval) -> Interval {
        self + -o
    }
}

impl std::ops::Mul for Interval {
    type Output = Interval;
    fn mul(self, o: Interval) -> Interval {
        // 0 × ∞ counts as 0: a factor that is exactly zero wins.
        let m = |a: f64, b: f64| if a == 0.0 || b == 0.0 { 0.0 } else { a * b };
        Interval::hull(&[m(self.lo, o.lo), m(self.lo, o.hi), m(self.hi, o.lo), m(self.hi, o.hi)])
    }
}

impl std::ops::Div for Interval {
    type Output = Interval;
    fn div(self, o: Interval) -> Interval {
        if o.contains(0.0) {
            return Interval::ALL;
        }
        self * Interval::new(1.0 / o.hi, 1.0 / o.lo)
    }
}

/// The ranges of everything an expression can read.
#[derive(Clone, Copy, Debug)]
pub struct Ranges<'a> {
    pub time: Interval,
    /// By sensor index.
    pub sensors: &'a [Interval],
    /// By joint id: the joint's range.
    pub joints: &'a [Interval],
    /// By parameter index; a parameter with no value and no range is `Interval::ALL`.
    pub params: &'a [Interval],
}

pub fn range(e: &Expr, r: &Ranges) -> Interval {
    let read = |xs: &[Interval], i: u32| xs.get(i as usize).copied().unwrap_or(Interval::ALL);
    match &e.kind {
        ExprKind::Const(v) => Interval::point(*v),
        ExprKind::Time => r.time,
        ExprKind::Sensor(i) => read(r.sensors, *i),
        ExprKind::JointAngle(i) => read(r.joints, *i),
        ExprKind::Param(i) => read(r.params, *i),
        ExprKind::Neg(a) => -range(a, r),
        ExprKind::Binary(op, a, b) => {
            let (a, b) = (range(a, r), range(b, r));
            match op {
                BinOp::Add => a + b,
                BinOp::Sub => a - b,
                BinOp::Mul => a * b,
                BinOp::Div => a / b,
                BinOp::Pow => a.pow(b),
            }
        }
        ExprKind::Call(f, args) => {
            let mut vals = [Interval::ALL; 3];
            for (v, a) in vals.iter_mut().zip(args) {
                *v = range(a, r);
            }
            Interval::call(*f, &vals[..args.len().min(3)])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Rng;

    fn i(lo: f64, hi: f64) -> Interval {
        Interval::new(lo, hi)
    }

    #[test]
    fn sine_of_an_interval_finds_the_peaks_inside_it() {
        assert_eq!(i(0.0, 1.0).sin(), i(0.0, 1.0f64.sin()));
        assert_eq!(i(0.0, 2.0).sin().hi, 1.0);
        assert_eq!(i(3.0, 5.0).sin().lo, -1.0);
        assert_eq!(i(0.0, 100.0).sin(), i(-1.0, 1.0));
        assert_eq!(i(2.0 * TAU + 0.1, 2.0 * TAU + 0.2).sin().hi, (2.0 * TAU + 0.2).sin());
    }

    #[test]
    fn abs_and_sum_give_the_seed_example_bound() {
        // 30 + |gyro.x| with gyro.x in ±180 deg/s
        assert_eq!(Interval::point(30.0) + i(-180.0, 180.0).abs(), i(30.0, 210.0));
    }

    #[test]
    fn division_by_an_interval_holding_zero_is_unbounded() {
        assert_eq!(i(1.0, 2.0) / i(-1.0, 1.0), Interval::ALL);
        assert_eq!(i(1.0, 2.0) / i(2.0, 4.0), i(0.25, 1.0));
    }

    #[test]
    fn even_powers_are_never_negative() {
        assert_eq!(i(-3.0, 2.0).pow(Interval::point(2.0)), i(0.0, 9.0));
        assert_eq!(i(-3.0, 2.0).pow(Interval::point(3.0)), i(-27.0, 8.0));
        assert_eq!(i(-1.0, 1.0).pow(Interval::point(-1.0)), Interval::ALL);
    }

    #[test]
    fn tan_over_a_pole_is_unbounded() {
        assert_eq!(i(1.0, 2.0).tan(), Interval::ALL);
        assert_eq!(i(-0.5, 0.5).tan(), i((-0.5f64).tan(), 0.5f64.tan()));
    }

    #[test]
    fn nan_never_reaches_a_bound() {
        let r = i(f64::NEG_INFINITY, 0.0) * i(0.0, f64::INFINITY);
        assert!(!r.lo.is_nan() && !r.hi.is_nan());
        assert!(!Interval::new(f64::NAN, 1.0).lo.is_nan());
    }

    fn random_expr(rng: &mut Rng, depth: u32) -> Expr {
        let s = crate::span::Span::default();
        let leaf = depth == 0 || rng.below(4) == 0;
        let kind = if leaf {
            match rng.below(4) {
                0 => ExprKind::Const((rng.unit() - 0.5) * 8.0),
                1 => ExprKind::Time,
                2 => ExprKind::Sensor(0),
                _ => ExprKind::Param(0),
            }
        } else {
            let sub = |rng: &mut Rng| Box::new(random_expr(rng, depth - 1));
            match rng.below(4) {
                0 => ExprKind::Neg(sub(rng)),
                1 => {
                    let op = [BinOp::Add, BinOp::Sub, BinOp::Mul, BinOp::Div, BinOp::Pow][rng.below(5)];
                    ExprKind::Binary(op, sub(rng), sub(rng))
                }
                _ => {
                    let f = Func::ALL[rng.below(Func::ALL.len())];
                    ExprKind::Call(f, (0..f.arity()).map(|_| random_expr(rng, depth - 1)).collect())
                }
            }
        };
        Expr { kind, span: s }
    }

    #[test]
    fn every_value_an_expression_takes_lies_in_its_interval() {
        use crate::ir::eval::{eval, Env};
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let (time, sensor, param) = (i(0.0, 2.0), i(-3.0, 3.0), i(0.5, 2.0));
        let ranges = Ranges { time, sensors: &[sensor], joints: &[], params: &[param] };
        let mut checked = 0;
        for _ in 0..3000 {
            let e = random_expr(&mut rng, 4);
            let r = range(&e, &ranges);
            for _ in 0..40 {
                let pick = |rng: &mut Rng, iv: Interval| iv.lo + rng.unit() * (iv.hi - iv.lo);
                let env = Env { time: pick(&mut rng, time), sensors: &[pick(&mut rng, sensor)], joints: &[], params: &[pick(&mut rng, param)] };
                let v = eval(&e, &env);
                if v.is_finite() {
                    let slack = 1e-9 * (1.0 + v.abs());
                    assert!(r.lo - slack <= v && v <= r.hi + slack, "{v} outside [{}, {}] for {e:?} at {env:?}", r.lo, r.hi);
                    checked += 1;
                }
            }
        }
        assert!(checked > 50_000, "only {checked} finite samples");
    }
}
