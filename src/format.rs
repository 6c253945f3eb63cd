//! Numbers as the tool writes them in every CSV cell: the shortest text that reads back as
//! the same `f64` (Ryū), so `2.498e-16` rather than `0.0000000000000002498…`, integers
//! without a trailing `.0`, and `-0` written as `0`. Non-finite values keep Rust's words
//! (`NaN`, `inf`, `-inf`); callers that want an empty cell for them filter first.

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
    if x == 0.0 {
        out.push('0');
    } else if x.is_finite() {
        let mut buffer = ryu::Buffer::new();
        let text = buffer.format_finite(x);
        out.push_str(text.strip_suffix(".0").unwrap_or(text));
    } else {
        use std::fmt::Write;
        let _ = write!(out, "{x}");
    }
}

/// An optional number as a cell: empty for `None` and for a non-finite value.
pub fn cell(x: Option<f64>) -> String {
    x.filter(|x| x.is_finite()).map_or(String::new(), number)
}

#[cfg(test)]
mod tests {
    use super::*;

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
