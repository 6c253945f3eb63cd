//! The axes of a chart: "nice" ticks, the range around the data, tick labels, and titles
//! wrapped to the chart's width.

/// `text` broken at spaces into lines of at most `width` characters (a longer word stays
/// whole on its own line).
pub(super) fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split_whitespace() {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + word.chars().count() <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// "Nice" tick positions covering [lo, hi] (about 6 ticks).
pub(super) fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = hi - lo;
    let raw = span / 6.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

/// The lowest and highest of values, from `(f64::INFINITY, f64::NEG_INFINITY)` on: an
/// axis's extent before [`range`] adds the margin.
#[derive(Clone, Copy)]
pub(super) struct Extent(f64, f64);

impl Extent {
    pub(super) const EMPTY: Self = Self(f64::INFINITY, f64::NEG_INFINITY);

    /// Take `v` in, unless it is beyond ±1e300: off any chart (and the span would
    /// overflow), or not finite. (Compared directly: neither bound is ever NaN, so
    /// `f64::min`'s and `max`'s care for NaN would be a cost for nothing; an equal `v`
    /// leaves the bound as they do.)
    #[inline]
    pub(super) fn add(&mut self, v: f64) {
        if v.abs() <= 1e300 {
            self.0 = if v < self.0 { v } else { self.0 };
            self.1 = if v > self.1 { v } else { self.1 };
        }
    }
}

/// Axis range with a margin around the extent of the data and then `markers`; a flat
/// range is widened.
pub(super) fn range(mut extent: Extent, markers: impl Iterator<Item = f64>) -> (f64, f64) {
    for v in markers {
        extent.add(v);
    }
    let Extent(lo, hi) = extent;
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - pad, hi + pad);
    }
    let pad = 0.04 * (hi - lo);
    (lo - pad, hi + pad)
}

/// A tick label: at most four decimals, scientific notation for very small or large values.
pub(super) fn format_tick(v: f64) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        let t = ticks(0.0, 1.4);
        let expected = [0.0, 0.25, 0.5, 0.75, 1.0, 1.25];
        assert_eq!(t.len(), expected.len(), "{t:?}");
        assert!(
            t.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-12),
            "{t:?}"
        );
        let t = ticks(-3700.0, 8200.0);
        assert!(
            t.iter()
                .all(|v| (v / 2000.0).fract().abs() < 1e-12 || (v / 2500.0).fract().abs() < 1e-12)
        );
    }
}
