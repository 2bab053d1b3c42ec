//! The primitive encodings of the `.mdlb` body (docs/bytecode.md, "Conventions"): unsigned
//! LEB128 integers, zigzag for signed ones, and numbers as a decimal, an `f32` or an `f64`,
//! whichever is shortest and exact.

/// An unsigned LEB128 integer: 7 bits a byte, low group first, the high bit set on every byte but
/// the last.
pub fn put_uint(w: &mut Vec<u8>, mut x: u64) {
    loop {
        let low = (x & 0x7f) as u8;
        x >>= 7;
        if x == 0 {
            w.push(low);
            return;
        }
        w.push(low | 0x80);
    }
}

/// Zigzag: 0, −1, 1, −2, ... as 0, 1, 2, 3, ...
pub fn zigzag(x: i64) -> u64 {
    ((x << 1) ^ (x >> 63)) as u64
}

pub fn unzigzag(x: u64) -> i64 {
    ((x >> 1) as i64) ^ -((x & 1) as i64)
}

pub fn put_int(w: &mut Vec<u8>, x: i64) {
    put_uint(w, zigzag(x));
}

/// How a number is stored: the low 2 bits of its first integer.
pub const NUM_DECIMAL: u64 = 0;
pub const NUM_F32: u64 = 1;
pub const NUM_F64: u64 = 2;

/// `x` as `mantissa × 10^exponent` with the fewest digits that read back as `x` exactly, if
/// there is one (not for −0, NaN or ±∞).
pub fn decimal(x: f64) -> Option<(i64, i64)> {
    if !x.is_finite() || (x == 0.0 && x.is_sign_negative()) {
        return None;
    }
    // `{:e}` is the shortest text that reads back as `x`: `-3.5454876e1`.
    let text = format!("{x:e}");
    let (digits, exp) = text.split_once('e')?;
    let exp: i64 = exp.parse().ok()?;
    let (int, frac) = digits.split_once('.').unwrap_or((digits, ""));
    let mantissa: i64 = format!("{int}{frac}").parse().ok()?;
    let exponent = exp - frac.len() as i64;
    (from_decimal(mantissa, exponent) == x.to_bits()).then_some((mantissa, exponent))
}

/// The bits of the `f64` nearest to `mantissa × 10^exponent` (correctly rounded).
pub fn from_decimal(mantissa: i64, exponent: i64) -> u64 {
    format!("{mantissa}e{exponent}").parse::<f64>().map_or(f64::NAN.to_bits(), f64::to_bits)
}

/// A number, exactly, in the shortest of its three forms.
pub fn put_number(w: &mut Vec<u8>, x: f64) {
    let mut best = Vec::with_capacity(9);
    put_uint(&mut best, NUM_F64);
    best.extend_from_slice(&x.to_bits().to_le_bytes());
    if ((x as f32) as f64).to_bits() == x.to_bits() {
        let mut f = Vec::with_capacity(5);
        put_uint(&mut f, NUM_F32);
        f.extend_from_slice(&(x as f32).to_bits().to_le_bytes());
        if f.len() <= best.len() {
            best = f;
        }
    }
    if let Some((mantissa, exponent)) = decimal(x) {
        let mut d = Vec::with_capacity(10);
        put_uint(&mut d, zigzag(exponent) << 2 | NUM_DECIMAL);
        put_int(&mut d, mantissa);
        if d.len() <= best.len() {
            best = d;
        }
    }
    w.extend_from_slice(&best);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leb128_and_zigzag() {
        let mut w = Vec::new();
        for x in [0, 1, 127, 128, 300, u64::MAX] {
            put_uint(&mut w, x);
        }
        assert_eq!(w[..6], [0, 1, 0x7f, 0x80, 0x01, 0xac]);
        assert_eq!(w.len(), 1 + 1 + 1 + 2 + 2 + 10);
        for x in [0, -1, 1, -2, 2, i64::MIN, i64::MAX] {
            assert_eq!(unzigzag(zigzag(x)), x);
        }
        assert_eq!([0, -1, 1, -2].map(zigzag), [0, 1, 2, 3]);
    }

    #[test]
    fn numbers_take_their_shortest_exact_form() {
        let size = |x: f64| {
            let mut w = Vec::new();
            put_number(&mut w, x);
            w.len()
        };
        assert_eq!(decimal(-35.454876), Some((-35454876, -6)));
        assert_eq!(decimal(0.22), Some((22, -2)));
        assert_eq!(decimal(1e300), Some((1, 300)));
        assert_eq!(decimal(-0.0), None);
        assert_eq!([0.0, 3.0, -80.0, 0.02, -35.454876].map(size), [2, 2, 2, 2, 5]);
        // 0.1f32 widened has 17 significant digits; its f32 bits take 5 bytes.
        assert_eq!(size(0.1f32 as f64), 5);
        assert_eq!(size(-0.0), 5);
        assert_eq!(size(std::f64::consts::PI), 9);
        for x in [0.23555405990408101, 5e-324, f64::MAX, f64::MIN_POSITIVE, 123456789.0] {
            let (m, e) = decimal(x).expect("finite");
            assert_eq!(from_decimal(m, e), x.to_bits());
        }
    }
}
