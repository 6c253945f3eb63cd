//! Drawing a series' line: the pixel-column decimation of a long series and the
//! simplification within a twentieth of the stroke, so that a 200 000-point time series is
//! drawn with a bounded number of points and the same picture.

use std::fmt::Write;

use super::{Series, escape};

/// The points of a polyline worth drawing at the chart's pixel resolution (the M4
/// decimation): of each run of consecutive points in the same pixel column (`column` of
/// the point's x, in drawing units), the first, the lowest, the highest and the last, in
/// their order. So every column keeps the extent the full line covers in it and the
/// connections between columns are the full line's; the first and last points are always
/// kept. A non-finite point (a break in the line) ends a run and is kept.
fn decimate(points: &[(f64, f64)], column: impl Fn(f64) -> i64) -> Vec<(f64, f64)> {
    let mut kept = Vec::with_capacity(points.len().min(4096));
    let mut run = 0;
    while run < points.len() {
        let (x, y) = points[run];
        if !(x.is_finite() && y.is_finite()) {
            kept.push((x, y));
            run += 1;
            continue;
        }
        let col = column(x);
        let mut end = run + 1;
        let (mut lo, mut hi) = (run, run);
        while let Some(&(x, y)) = points.get(end) {
            if !(x.is_finite() && y.is_finite()) || column(x) != col {
                break;
            }
            if y < points[lo].1 {
                lo = end;
            }
            if y > points[hi].1 {
                hi = end;
            }
            end += 1;
        }
        let mut picks = [run, lo.min(hi), lo.max(hi), end - 1];
        picks.sort_unstable();
        let mut last = None;
        for i in picks {
            if last != Some(i) {
                kept.push(points[i]);
                last = Some(i);
            }
        }
        run = end;
    }
    kept
}

/// How far a point left out of a drawn line may lie from the line drawn instead, in drawing
/// units (px): a twentieth of the 1.8 px stroke and below the 0.05 px by which writing the
/// coordinates at 0.1 px moves them anyway, so the picture is the same.
const SIMPLIFY_TOLERANCE: f64 = 0.05;

/// The points of a polyline (in drawing units) that draw it within `tolerance`: every point
/// left out lies within `tolerance` of the segment between the kept points around it. One
/// pass, from each kept point (the anchor) on: the directions from the anchor along which a
/// segment passes within `tolerance` of every point since the anchor form a cone (for a
/// point at distance r, the directions within asin(tolerance / r) of it); a point is left
/// out while the next one lies in the cone of all before it and no nearer to the anchor
/// than any of them (so each lies beside the segment, not beyond its end). The cone's edges
/// are kept as vectors, compared by cross products (no angles and no division; one square
/// root a point).
/// Kept always: the first and last point, a non-finite point (a break) and the points
/// around it, and the lowest and the highest point (the line's extremes, exactly).
fn simplify(points: &[(f64, f64)], tolerance: f64) -> Vec<(f64, f64)> {
    let mut extremes = Extremes::NONE;
    for (i, &p) in points.iter().enumerate() {
        extremes.add(i, p);
    }
    simplify_keeping(points, tolerance, extremes)
}

/// Whether both coordinates are finite: x − x is 0 for a finite x and NaN for an infinite
/// or NaN one (fewer instructions than two `is_finite`, on the hot paths of drawing).
#[inline]
#[allow(clippy::eq_op)] // x − x is the test
fn finite(p: (f64, f64)) -> bool {
    (p.0 - p.0) + (p.1 - p.1) == 0.0
}

/// The first lowest and the first highest of the finite points of a polyline, by index
/// (`usize::MAX` while there is none): the points [`simplify`] keeps besides the ends and
/// breaks; and whether there are breaks. Gathered by the pass that makes the points when
/// there is one ([`draw_line`]), so that [`simplify_keeping`] needs no pass of its own.
#[derive(Clone, Copy)]
struct Extremes {
    lowest: usize,
    highest: usize,
    low: f64,
    high: f64,
    /// Whether there is a point that is not finite.
    breaks: bool,
}

impl Extremes {
    const NONE: Self = Self {
        lowest: usize::MAX,
        highest: usize::MAX,
        low: f64::INFINITY,
        high: f64::NEG_INFINITY,
        breaks: false,
    };

    /// Take the point at index `i` in (the points in order; a finite y lies strictly
    /// between the initial bounds, so the first finite point sets both).
    #[inline]
    fn add(&mut self, i: usize, p: (f64, f64)) {
        if finite(p) {
            if p.1 < self.low {
                (self.low, self.lowest) = (p.1, i);
            }
            if p.1 > self.high {
                (self.high, self.highest) = (p.1, i);
            }
        } else {
            self.breaks = true;
        }
    }
}

/// [`simplify`] with the `extremes` of `points` known. Piece by piece: the runs of finite
/// points between breaks, each cut at the lowest and the highest point in it. Such a point
/// ends one piece and starts the next, just as `simplify` keeps it (it closes the sleeve
/// there and starts afresh from it), so the pieces need no test for either in their loop.
fn simplify_keeping(points: &[(f64, f64)], tolerance: f64, extremes: Extremes) -> Vec<(f64, f64)> {
    let mut kept = Vec::with_capacity(points.len());
    let (first, second) = (
        extremes.lowest.min(extremes.highest),
        extremes.lowest.max(extremes.highest),
    );
    let mut start = 0;
    while let Some(&p) = points.get(start) {
        kept.push(p);
        if !finite(p) {
            start += 1;
            continue;
        }
        // The run of finite points from `start` on (all of them without a break).
        let end = if extremes.breaks {
            points[start..]
                .iter()
                .position(|&p| !finite(p))
                .map_or(points.len(), |n| start + n)
        } else {
            points.len()
        };
        let mut from = start;
        for stop in [first, second, end - 1] {
            if from < stop && stop < end {
                simplify_piece(&points[from..=stop], tolerance, &mut kept);
                from = stop;
            }
        }
        start = end;
    }
    kept
}

/// The one pass of [`simplify`] over a piece of line (finite points; the first kept
/// already): keeps the points it needs after the first, the last among them.
fn simplify_piece(points: &[(f64, f64)], tolerance: f64, kept: &mut Vec<(f64, f64)>) {
    let mut sleeve = Sleeve::from(points[0], tolerance);
    let mut i = 1;
    loop {
        // As far as the sleeve extends: a loop with no call in it (keeping a point may
        // allocate), so that the sleeve stays in registers.
        while i < points.len() && sleeve.extends_to(points[i]) {
            i += 1;
        }
        let Some(&p) = points.get(i) else {
            break;
        };
        i += 1;
        // Keep the candidate end and start from it; p extends the fresh sleeve.
        let anchor = sleeve.close(kept);
        sleeve = Sleeve::from(anchor, tolerance);
        sleeve.extends_to(p);
    }
    sleeve.close(kept);
}

/// The state of [`simplify`] since its anchor: the cone of directions that pass near every
/// point since, the farthest distance of one, and the last point (the candidate end).
#[derive(Clone, Copy)]
struct Sleeve {
    anchor: (f64, f64),
    tolerance: f64,
    /// The cone's clockwise and counter-clockwise edges, when `narrowed` (before, no point
    /// was farther than the tolerance, so any direction will do).
    lo: (f64, f64),
    hi: (f64, f64),
    narrowed: bool,
    /// The squared distance of the farthest point since the anchor.
    farthest: f64,
    /// The candidate end, when `ends`.
    last: (f64, f64),
    ends: bool,
}

fn cross(a: (f64, f64), b: (f64, f64)) -> f64 {
    a.0 * b.1 - a.1 * b.0
}

fn dot(a: (f64, f64), b: (f64, f64)) -> f64 {
    a.0 * b.0 + a.1 * b.1
}

impl Sleeve {
    fn from(anchor: (f64, f64), tolerance: f64) -> Self {
        Self {
            anchor,
            tolerance,
            lo: (0.0, 0.0),
            hi: (0.0, 0.0),
            narrowed: false,
            farthest: 0.0,
            last: anchor,
            ends: false,
        }
    }

    /// Whether the segment from the anchor to `p` passes within the tolerance of every
    /// point since the anchor; if so, `p` becomes the candidate end and its own cone
    /// narrows the sleeve for the points after it.
    #[inline]
    fn extends_to(&mut self, p: (f64, f64)) -> bool {
        let d = (p.0 - self.anchor.0, p.1 - self.anchor.1);
        // Squared distances: the comparisons need no square root.
        let r2 = dot(d, d);
        if r2 < self.farthest {
            return false;
        }
        // Within a quarter-turn of both edges, so that the signs of the cross products
        // order the directions; a direction that is not is outside the cone anyway. (The
        // cross products first: where a point leaves the cone, one of them tells.)
        if self.narrowed
            && !(cross(self.lo, d) >= 0.0
                && cross(d, self.hi) >= 0.0
                && dot(d, self.lo) > 0.0
                && dot(d, self.hi) > 0.0)
        {
            return false;
        }
        let (t, t2) = (self.tolerance, self.tolerance * self.tolerance);
        if r2 > t2 {
            // The directions within asin(tolerance / r) of d: d turned by that angle either
            // way, scaled by r (w = r·cos, tolerance = r·sin), with no division.
            let w = (r2 - t2).sqrt();
            let lo = (d.0 * w + d.1 * t, d.1 * w - d.0 * t);
            let hi = (d.0 * w - d.1 * t, d.1 * w + d.0 * t);
            if !self.narrowed || cross(self.lo, lo) > 0.0 {
                self.lo = lo;
            }
            if !self.narrowed || cross(hi, self.hi) > 0.0 {
                self.hi = hi;
            }
            self.narrowed = true;
        }
        self.farthest = r2;
        self.last = p;
        self.ends = true;
        true
    }

    /// Keep the candidate end (when there is one besides the anchor) and return the point
    /// the next sleeve starts from.
    fn close(&self, kept: &mut Vec<(f64, f64)>) -> (f64, f64) {
        if self.ends {
            kept.push(self.last);
        }
        self.last
    }
}

/// The line of a series, broken at non-finite points, with its hover text; decimated to
/// the pixel columns ([`decimate`]) when it has more points than four a column of the plot
/// area (`width` px wide; a shorter line is within that bound already, and the decimation
/// would keep nearly all its points), then simplified within [`SIMPLIFY_TOLERANCE`]
/// ([`simplify`]), a point that would repeat the previous one at 0.1 px left out.
pub(super) fn draw_line(
    svg: &mut String,
    s: &Series,
    sx: impl Fn(f64) -> f64,
    sy: impl Fn(f64) -> f64,
    width: f64,
) {
    // The points in drawing units, and their extremes in the same pass.
    let mut extremes = Extremes::NONE;
    // Pushed into room made beforehand (zeroing it first would cost a pass of its own).
    let mut screen = Vec::with_capacity(s.points.len());
    for (i, &(x, y)) in s.points.iter().enumerate() {
        let q = if finite((x, y)) {
            (sx(x), sy(y))
        } else {
            (f64::NAN, f64::NAN)
        };
        extremes.add(i, q);
        screen.push(q);
    }
    // The pixel column: ⌊x⌋ (a truncation corrected for negative x, without a libm call).
    let column = |x: f64| {
        let t = x as i64;
        if (t as f64) > x { t - 1 } else { t }
    };
    let kept = if screen.len() as f64 > 4.0 * (width + 1.0) {
        simplify(&decimate(&screen, column), SIMPLIFY_TOLERANCE)
    } else {
        simplify_keeping(&screen, SIMPLIFY_TOLERANCE, extremes)
    };
    let dash = if s.dashed {
        r#" stroke-dasharray="7 4""#
    } else {
        ""
    };
    // Each pair is written straight into the path and taken back out when its text repeats
    // the previous pair's (`previous`, where that one is in the path).
    let mut path: Vec<u8> = Vec::with_capacity(16 * kept.len() + 16);
    let mut number = crate::format::FixedBuffer::new();
    let mut previous = 0..0;
    let mut pen_down = false;
    for (x, y) in kept {
        if !(x.is_finite() && y.is_finite()) {
            pen_down = false;
            continue;
        }
        let start = path.len();
        path.push(if pen_down { b'L' } else { b'M' });
        path.extend_from_slice(number.format_bytes(x, 1));
        path.push(b',');
        path.extend_from_slice(number.format_bytes(y, 1));
        if pen_down && path[start + 1..] == path[previous.clone()] {
            path.truncate(start);
            continue;
        }
        previous = start + 1..path.len();
        path.push(b' ');
        pen_down = true;
    }
    svg.push_str(r#"<path d=""#);
    svg.push_str(std::str::from_utf8(&path).expect("ASCII path data"));
    svg.push_str(r#"" fill="none" stroke=""#);
    svg.push_str(&s.color);
    svg.push_str(r#"" stroke-width="1.8""#);
    svg.push_str(dash);
    svg.push('>');
    if let Some(title) = &s.title {
        let _ = write!(svg, "<title>{}</title>", escape(title));
    }
    svg.push_str("</path>");
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::collections::BTreeMap;

    /// (lowest, highest) y of the finite points per pixel column.
    fn extent_per_column(points: &[(f64, f64)]) -> BTreeMap<i64, (f64, f64)> {
        let mut map = BTreeMap::new();
        for &(x, y) in points.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
            let e = map.entry(x.floor() as i64).or_insert((y, y));
            e.0 = e.0.min(y);
            e.1 = e.1.max(y);
        }
        map
    }

    fn is_subsequence(part: &[(f64, f64)], whole: &[(f64, f64)]) -> bool {
        let mut it = whole.iter();
        part.iter()
            .all(|p| it.any(|q| q.0.to_bits() == p.0.to_bits() && q.1.to_bits() == p.1.to_bits()))
    }

    fn series(sorted: bool) -> impl Strategy<Value = Vec<(f64, f64)>> {
        prop::collection::vec(
            (0.0..700.0f64, -1e4..1e4f64, prop::bool::weighted(0.02)),
            1..3000,
        )
        .prop_map(move |raw| {
            let mut xs: Vec<f64> = raw.iter().map(|r| r.0).collect();
            if sorted {
                xs.sort_by(f64::total_cmp);
            }
            xs.iter()
                .zip(&raw)
                .map(|(&x, &(_, y, gap))| if gap { (f64::NAN, f64::NAN) } else { (x, y) })
                .collect()
        })
    }

    proptest! {
        #[test]
        fn decimation_keeps_every_column_extent_and_the_ends(
            points in prop_oneof![series(true), series(false)]
        ) {
            let kept = decimate(&points, |x| x.floor() as i64);
            prop_assert!(is_subsequence(&kept, &points));
            prop_assert_eq!(extent_per_column(&kept), extent_per_column(&points));
            let bits = |p: Option<&(f64, f64)>| p.map(|p| (p.0.to_bits(), p.1.to_bits()));
            prop_assert_eq!(bits(kept.first()), bits(points.first()));
            prop_assert_eq!(bits(kept.last()), bits(points.last()));
            let breaks = |v: &[(f64, f64)]| v.iter().filter(|p| p.0.is_nan()).count();
            prop_assert_eq!(breaks(&kept), breaks(&points));
        }

        #[test]
        fn decimation_of_a_time_series_keeps_at_most_four_points_a_column(
            points in series(true).prop_map(|v| v.into_iter().filter(|p| p.0.is_finite()).collect::<Vec<_>>())
        ) {
            let kept = decimate(&points, |x| x.floor() as i64);
            let columns = extent_per_column(&points).len();
            prop_assert!(kept.len() <= 4 * columns, "{} points for {} columns", kept.len(), columns);
        }
    }

    /// Distance from `p` to the segment `a`–`b`.
    fn to_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let length2 = dx * dx + dy * dy;
        let t = if length2 > 0.0 {
            (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / length2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        ((p.0 - a.0 - t * dx).powi(2) + (p.1 - a.1 - t * dy).powi(2)).sqrt()
    }

    /// Drawing-unit polylines: a time series (x increasing, steps of a fraction of a pixel
    /// to several, smooth or noisy) or a wandering path (a top view), with breaks.
    fn drawn(time_series: bool) -> impl Strategy<Value = Vec<(f64, f64)>> {
        prop::collection::vec(
            (0.01..3.0f64, -2.0..2.0f64, prop::bool::weighted(0.01)),
            1..2000,
        )
        .prop_flat_map(move |raw| (Just(raw), 0.0..0.2f64, 0.0..1.0f64, 0.0..6.0f64))
        .prop_map(move |(raw, curve, noise, turn)| {
            let (mut x, mut y, mut heading) = (0.0, 0.0, 0.0f64);
            raw.iter()
                .enumerate()
                .map(|(i, &(step, wiggle, gap))| {
                    if time_series {
                        x += step;
                        y = 100.0 * (curve * x).sin() + noise * wiggle;
                    } else {
                        heading += turn * 0.01 * wiggle;
                        x += step * heading.cos();
                        y += step * heading.sin() + noise * 0.1 * wiggle;
                    }
                    if gap && i > 0 {
                        (f64::NAN, f64::NAN)
                    } else {
                        (x, y)
                    }
                })
                .collect()
        })
    }

    proptest! {
        #[test]
        fn simplification_stays_within_the_tolerance_of_every_point_it_leaves_out(
            points in prop_oneof![drawn(true), drawn(false)],
            tolerance in prop_oneof![Just(SIMPLIFY_TOLERANCE), 0.01..1.0f64],
        ) {
            let kept = simplify(&points, tolerance);
            let bits = |p: &(f64, f64)| (p.0.to_bits(), p.1.to_bits());
            // Where each kept point is among the points (x increases or wanders: distinct).
            let mut at = Vec::new();
            let mut next = 0;
            for (i, p) in points.iter().enumerate() {
                if next < kept.len() && bits(p) == bits(&kept[next]) {
                    at.push(i);
                    next += 1;
                }
            }
            prop_assert_eq!(next, kept.len(), "the kept points are a subsequence");
            prop_assert_eq!(at.first(), Some(&0));
            prop_assert_eq!(at.last(), Some(&(points.len() - 1)));
            let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
            for w in at.windows(2) {
                let (a, b) = (points[w[0]], points[w[1]]);
                for &p in &points[w[0] + 1..w[1]] {
                    prop_assert!(finite(&p), "a break is kept");
                    prop_assert!(finite(&a) && finite(&b), "the points around a break are kept");
                    let d = to_segment(p, a, b);
                    prop_assert!(d <= tolerance * (1.0 + 1e-9), "{:?} is {} from {:?}–{:?}", p, d, a, b);
                }
            }
            let ys = |v: &[(f64, f64)]| {
                v.iter().filter(|p| finite(p)).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)))
            };
            prop_assert_eq!(ys(&kept), ys(&points), "the extremes are kept");
        }
    }

    #[test]
    fn simplification_draws_a_smooth_curve_with_fewer_points() {
        let points: Vec<(f64, f64)> = (0..1400)
            .map(|i| {
                (
                    78.0 + f64::from(i) * 0.44,
                    200.0 + 150.0 * (f64::from(i) * 0.004).sin(),
                )
            })
            .collect();
        let kept = simplify(&points, SIMPLIFY_TOLERANCE);
        assert!(
            kept.len() < points.len() / 3,
            "{} of {} points kept",
            kept.len(),
            points.len()
        );
        let line: Vec<(f64, f64)> = (0..100)
            .map(|i| (f64::from(i), 2.0 * f64::from(i)))
            .collect();
        assert_eq!(
            simplify(&line, SIMPLIFY_TOLERANCE).len(),
            2,
            "a straight line is its ends"
        );
    }
}
