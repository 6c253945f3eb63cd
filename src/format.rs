//! Numbers as the tool writes them in every CSV cell: the shortest text that reads back as
//! the same `f64` (Żmij, laid out as Ryū lays it out), so `2.498e-16` rather than
//! `0.0000000000000002498…`, integers without a trailing `.0`, and `-0` written as `0`.
//! Non-finite values keep Rust's words (`NaN`, `inf`, `-inf`); callers that want an empty
//! cell for them filter first.

/// `x` as a CSV cell (see the module docs).
///
/// ```
/// use pushrod::format::number;
/// assert_eq!(number(0.25), "0.25");
/// assert_eq!(number(40000.0), "40000");
/// assert_eq!(number(-0.0), "0");
/// assert_eq!(number(2.498e-16), "2.498e-16");
/// assert_eq!(number(0.1 + 0.2), "0.30000000000000004");
/// ```
pub fn number(x: f64) -> String {
    let mut out = String::new();
    push_number(&mut out, x);
    out
}

/// Append `x` as [`number`] writes it, without an allocation of its own.
pub fn push_number(out: &mut String, x: f64) {
    out.push_str(NumberBuffer::new().format(x));
}

/// [`push_number`] into a byte buffer, for writers that build lines of bytes (the time
/// series).
pub fn push_number_bytes(out: &mut Vec<u8>, x: f64) {
    out.extend_from_slice(NumberBuffer::new().format(x).as_bytes());
}

/// Room for the text of one [`number`]: Żmij's buffer, and digits for a whole number or a
/// large number's exponent form.
struct NumberBuffer {
    zmij: zmij::Buffer,
    digits: [u8; 24],
}

impl NumberBuffer {
    fn new() -> Self {
        Self {
            zmij: zmij::Buffer::new(),
            digits: [0; 24],
        }
    }

    /// The text of `x` (see the module docs).
    fn format(&mut self, x: f64) -> &str {
        let whole = (x as i64) as f64 == x;
        if x != 0.0 && x.abs() < POSITIVE_EXPONENT_FROM && !whole {
            // Most cells of a time series: neither 0 nor whole nor large, Żmij's text as it
            // is (Schubfach with faster digit output; serde_json's formatter: the same
            // shortest digits as Ryū in about 0.6× the time on the paper run's cells,
            // `benches/format.rs`). A NaN fails the comparison and is written below.
            self.zmij.format_finite(x)
        } else if x == 0.0 {
            "0"
        } else if x.abs() < WHOLE_LIMIT && whole {
            // A whole number below 2⁵³: its shortest text is its digits (digits and no
            // exponent up to 16 digits), so the integer's digits are that text without the
            // 128-bit arithmetic (a switched VSA's stiffness, a count).
            let mut n = (x as i64).unsigned_abs();
            let mut at = self.digits.len();
            while n > 0 {
                at -= 1;
                self.digits[at] = b'0' + (n % 10) as u8;
                n /= 10;
            }
            if x < 0.0 {
                at -= 1;
                self.digits[at] = b'-';
            }
            std::str::from_utf8(&self.digits[at..]).expect("ASCII digits")
        } else if x.is_finite() {
            // Large: Żmij's layout differs from Ryū's in two places, a whole number ends in
            // `.0`, which is trimmed, and a positive exponent is written `e+`, which is
            // written `e` here, as Ryū writes it (only from 10¹⁶ on).
            without_plus(self.zmij.format_finite(x), &mut self.digits)
        } else if x.is_nan() {
            "NaN"
        } else if x > 0.0 {
            "inf"
        } else {
            "-inf"
        }
    }
}

/// 2⁵³: every whole `f64` below it is an exact `i64` with at most 16 digits.
const WHOLE_LIMIT: f64 = 9_007_199_254_740_992.0;

/// Below this magnitude the shortest text has no positive exponent (an exponent is written
/// from 17 digits before the point on, that is from 10¹⁶; the bound leaves a decade's margin).
const POSITIVE_EXPONENT_FROM: f64 = 1e15;

/// `text` (at most 24 bytes) without the `+` of its exponent and without a trailing `.0`,
/// copied into `room`.
fn without_plus<'a>(text: &'a str, room: &'a mut [u8; 24]) -> &'a str {
    let text = text.strip_suffix(".0").unwrap_or(text);
    match text.split_once("e+") {
        None => text,
        Some((mantissa, exponent)) => {
            let (m, e) = (mantissa.len(), exponent.len());
            room[..m].copy_from_slice(mantissa.as_bytes());
            room[m] = b'e';
            room[m + 1..m + 1 + e].copy_from_slice(exponent.as_bytes());
            std::str::from_utf8(&room[..m + 1 + e]).expect("ASCII digits")
        }
    }
}

/// An optional number as a cell: empty for `None` and for a non-finite value.
pub fn cell(x: Option<f64>) -> String {
    x.filter(|x| x.is_finite()).map_or(String::new(), number)
}

/// Most decimals [`push_fixed`] writes.
pub const MAX_FIXED_DECIMALS: usize = 3;

/// Largest magnitude [`push_fixed`] writes; larger values are clamped to it.
pub const FIXED_LIMIT: f64 = 1e9;

/// Append `x` with `decimals` digits after the point (at most [`MAX_FIXED_DECIMALS`]),
/// exactly as `format!("{x:.decimals$}")` writes it (round half to even on the exact
/// binary value, `-` on negative values and on `-0`), with integer arithmetic instead of
/// `core::fmt`. For drawing coordinates: it never writes `NaN` or `inf` (NaN is written as
/// 0, and magnitudes beyond [`FIXED_LIMIT`], infinities included, are clamped to it).
///
/// ```
/// use pushrod::format::push_fixed;
/// let mut s = String::new();
/// push_fixed(&mut s, -12.345, 2);
/// s.push(' ');
/// push_fixed(&mut s, 0.05, 1);
/// assert_eq!(s, "-12.35 0.1");
/// ```
pub fn push_fixed(out: &mut String, x: f64, decimals: usize) {
    let mut buffer = FixedBuffer::new();
    out.push_str(buffer.format(x, decimals));
}

/// [`push_fixed`] into a byte buffer (ASCII), for writers that collect many numbers before
/// turning them into text.
pub fn push_fixed_bytes(out: &mut Vec<u8>, x: f64, decimals: usize) {
    let mut buffer = FixedBuffer::new();
    out.extend_from_slice(buffer.format_bytes(x, decimals));
}

/// Room for the text [`push_fixed`] writes (a sign, ten digits before the point, the point
/// and three after: at most 15 bytes), so that a writer that formats one number at a time
/// needs no allocation.
#[derive(Debug, Clone, Copy)]
pub struct FixedBuffer {
    bytes: [u8; 24],
}

impl Default for FixedBuffer {
    fn default() -> Self {
        Self::new()
    }
}

impl FixedBuffer {
    /// An empty buffer.
    pub fn new() -> Self {
        Self { bytes: [0; 24] }
    }

    /// `x` with `decimals` digits after the point, as [`push_fixed`] writes it.
    pub fn format(&mut self, x: f64, decimals: usize) -> &str {
        std::str::from_utf8(self.format_bytes(x, decimals)).expect("ASCII digits")
    }

    /// [`FixedBuffer::format`] as bytes (ASCII), for writers of bytes (no UTF-8 check).
    pub fn format_bytes(&mut self, x: f64, decimals: usize) -> &[u8] {
        let decimals = decimals.min(MAX_FIXED_DECIMALS);
        let x = if x.is_nan() {
            0.0
        } else {
            x.clamp(-FIXED_LIMIT, FIXED_LIMIT)
        };
        let scale = [1.0, 10.0, 100.0, 1000.0][decimals];
        let a = x.abs();
        // m = a·scale rounded; whether the exact product lies above, below or on the half
        // between two integers is decided exactly: m − ⌊m⌋ − ½ is exact, and near a tie the
        // product's rounding error (a fused multiply-add gives it exactly) settles it.
        let m = a * scale;
        // Truncation is the floor of a non-negative value (at most 10¹², exact in an i64,
        // whose conversions are one instruction each way, unlike a u64's).
        let floor = m as i64;
        let d = m - floor as f64 - 0.5;
        let up = if d.abs() > 1e-3 {
            d > 0.0
        } else {
            let err = a.mul_add(scale, -m);
            if d == -err { floor % 2 == 1 } else { d > -err }
        };
        let mut r = (floor + i64::from(up)).unsigned_abs();
        // From the last digit: the decimals, the point, then at least one digit before it.
        let buf = &mut self.bytes;
        let mut at = buf.len();
        for _ in 0..decimals {
            at -= 1;
            buf[at] = b'0' + (r % 10) as u8;
            r /= 10;
        }
        if decimals > 0 {
            at -= 1;
            buf[at] = b'.';
        }
        loop {
            at -= 1;
            buf[at] = b'0' + (r % 10) as u8;
            r /= 10;
            if r == 0 {
                break;
            }
        }
        if x.is_sign_negative() {
            at -= 1;
            buf[at] = b'-';
        }
        &buf[at..]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixed(x: f64, decimals: usize) -> String {
        let mut s = String::new();
        push_fixed(&mut s, x, decimals);
        s
    }

    /// The next value of a xorshift64 stream (a foundation module uses no other generator).
    fn xorshift(state: &mut u64) -> u64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        *state
    }

    #[test]
    fn fixed_point_matches_core_fmt() {
        let mut values = vec![
            0.0, -0.0, 0.05, 0.15, 0.25, 0.35, 0.45, 0.5, 1.5, 2.5, -0.05, -0.04, -2.5, 0.125,
            0.375, 1.005, 2.675, 1e-9, -1e-9, 999.95, 999.999, 123456.785, 1e9, -1e9, 0.0049,
            0.005, 0.0051, 78.0, 702.0, 9.95, 99.95, 0.95, 0.995, 0.9995,
        ];
        // Halves and near-halves at every scale, from both sides.
        for k in -20000..20000 {
            let base = f64::from(k) / 2000.0;
            values.extend([base, base.next_up(), base.next_down()]);
        }
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        for _ in 0..50000 {
            let state = xorshift(&mut state);
            let unit = (state >> 11) as f64 / (1u64 << 53) as f64;
            let exponent = (state % 21) as i32 - 12;
            let sign = if state & 1 == 0 { 1.0 } else { -1.0 };
            values.push(sign * unit * 10f64.powi(exponent));
        }
        for &x in &values {
            for d in 0..=MAX_FIXED_DECIMALS {
                assert_eq!(fixed(x, d), format!("{x:.d$}"), "{x:e} to {d} decimals");
            }
        }
    }

    #[test]
    fn fixed_point_never_writes_non_finite_values() {
        assert_eq!(fixed(f64::NAN, 1), "0.0");
        assert_eq!(fixed(f64::INFINITY, 1), "1000000000.0");
        assert_eq!(fixed(f64::NEG_INFINITY, 2), "-1000000000.00");
        assert_eq!(fixed(-1e300, 0), "-1000000000");
        assert_eq!(fixed(1.25, 9), "1.250", "at most three decimals");
    }

    /// What [`number`] stands for: Ryū's shortest text (an implementation independent of
    /// the Żmij that [`number`] calls) without a trailing `.0`, `-0` as `0`, and Rust's
    /// words for the non-finite values.
    fn reference(x: f64) -> String {
        if x == 0.0 {
            "0".into()
        } else if x.is_finite() {
            let text = ryu::Buffer::new().format_finite(x).to_string();
            text.strip_suffix(".0").map_or(text.clone(), str::to_string)
        } else {
            format!("{x}")
        }
    }

    proptest::proptest! {
        #[test]
        fn number_is_ryu_shortest_text_for_any_bits(bits in proptest::num::u64::ANY) {
            let x = f64::from_bits(bits);
            proptest::prop_assert_eq!(number(x), reference(x), "{:e}", x);
        }

        #[test]
        fn number_is_ryu_shortest_text_for_whole_numbers_and_near_them(
            n in -(1i64 << 54)..(1i64 << 54),
            scale in proptest::sample::select(vec![1.0, 0.5, 0.1, 10.0, 1e-3, 1e6]),
        ) {
            let x = n as f64 * scale;
            for x in [x, x.next_up(), x.next_down(), -x] {
                let mut bytes = Vec::new();
                push_number_bytes(&mut bytes, x);
                proptest::prop_assert_eq!(String::from_utf8(bytes).unwrap(), reference(x));
            }
        }
    }

    /// Żmij against Ryū on a million bit patterns (every exponent) and on short decimals
    /// at every decade from 10⁻⁴⁰ to 10⁴⁰, where the layouts switch between digits and an
    /// exponent.
    #[test]
    fn number_is_ryu_shortest_text_on_a_million_values() {
        let mut state = 0x2545_F491_4F6C_DD1D_u64;
        let mut next = || xorshift(&mut state);
        for _ in 0..1_000_000 {
            let x = f64::from_bits(next());
            assert_eq!(number(x), reference(x), "{x:e}");
        }
        for decade in -40..=40 {
            for _ in 0..2000 {
                let r = next();
                let digits = [1.0, 10.0, 1e3, 1e5, 1e8][(r >> 40) as usize % 5];
                let x = ((r % 100_000) as f64 / digits) * 10f64.powi(decade);
                for x in [x, -x, x.next_up(), x.next_down()] {
                    assert_eq!(number(x), reference(x), "{x:e}");
                }
            }
        }
    }

    #[test]
    fn whole_numbers_at_the_edges_of_the_digit_path() {
        for x in [
            1.0,
            -1.0,
            9.0,
            10.0,
            40000.0,
            1e15,
            1e15 + 1.0,
            9_007_199_254_740_991.0,
            WHOLE_LIMIT,
            -WHOLE_LIMIT,
            WHOLE_LIMIT * 2.0,
            1e16,
            1e17,
            1e22,
            i64::MAX as f64,
            i64::MIN as f64,
            f64::MAX,
            f64::MIN,
            5e-324,
            -5e-324,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE.next_down(),
        ] {
            assert_eq!(number(x), reference(x), "{x:e}");
        }
    }

    #[test]
    fn shortest_text_that_reads_back() {
        for x in [
            1.0,
            -1.5,
            0.1,
            1e-300,
            123456.789,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            1e16,
            -2.5e-7,
        ] {
            let text = number(x);
            assert_eq!(text.parse::<f64>().unwrap(), x, "{text}");
            assert!(!text.ends_with(".0"), "{text}");
        }
        assert_eq!(number(1e16), "1e16");
        assert_eq!(number(-0.0), "0");
        assert_eq!(number(f64::NAN), "NaN");
        assert_eq!(number(f64::NEG_INFINITY), "-inf");
        assert_eq!(cell(Some(f64::INFINITY)), "");
        assert_eq!(cell(None), "");
        assert_eq!(cell(Some(-0.0)), "0");
    }
}
