//! Self-contained SVG charts: line charts for time series and scatter charts for studies.
//!
//! Drawn by hand (no system fonts or libraries needed): text is left to the SVG viewer,
//! axes get "nice" ticks, every chart has a title, axis labels with units and a legend
//! **below** the plot area (never over the data). The layout is computed by
//! [`Chart::geometry`] and emitted with `class` names (`chart`, `plot-area`, `legend-box`,
//! `x-label`, `y-label`) so that tests can read it back from the SVG. Scatter points and
//! lines carry hover text (`<title>`) when their series has it.

use std::fmt::Write;

/// One data series.
#[derive(Debug, Clone, Default)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// (x, y) points; non-finite points break the line.
    pub points: Vec<(f64, f64)>,
    /// CSS colour.
    pub color: String,
    /// Dashed line.
    pub dashed: bool,
    /// Draw markers of this shape instead of a line.
    pub marker: Option<Marker>,
    /// Draw the line and the markers.
    pub line_and_markers: bool,
    /// Hover text of each point (empty: none), drawn as the markers' `<title>`.
    pub point_titles: Vec<String>,
    /// Hover text of the whole line.
    pub title: Option<String>,
}

/// Marker shapes for scatter series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A filled circle.
    Circle,
    /// An × cross.
    Cross,
    /// A filled triangle.
    Triangle,
    /// An open square with a dot: where a run ended early.
    Stop,
}

/// A drawing coordinate as SVG text: one decimal (0.1 px), written by
/// [`crate::format::push_fixed`] (never `NaN` or `inf`).
struct Px(f64);

impl std::fmt::Display for Px {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(crate::format::FixedBuffer::new().format(self.0, 1))
    }
}

impl Marker {
    fn draw(self, svg: &mut String, x: f64, y: f64, color: &str, size: f64) {
        match self {
            Marker::Circle => {
                let _ = write!(
                    svg,
                    r#"<circle cx="{}" cy="{}" r="{}" fill="{color}" fill-opacity="0.85"/>"#,
                    Px(x),
                    Px(y),
                    Px(size)
                );
            }
            Marker::Cross => {
                let d = size;
                let _ = write!(
                    svg,
                    r#"<path d="M{},{}L{},{}M{},{}L{},{}" stroke="{color}" stroke-width="1.6"/>"#,
                    Px(x - d),
                    Px(y - d),
                    Px(x + d),
                    Px(y + d),
                    Px(x - d),
                    Px(y + d),
                    Px(x + d),
                    Px(y - d)
                );
            }
            Marker::Triangle => {
                let d = size * 1.2;
                let _ = write!(
                    svg,
                    r#"<path d="M{},{}L{},{}L{},{}Z" fill="{color}"/>"#,
                    Px(x),
                    Px(y - d),
                    Px(x + d),
                    Px(y + 0.8 * d),
                    Px(x - d),
                    Px(y + 0.8 * d)
                );
            }
            Marker::Stop => {
                let d = size * 1.3;
                let _ = write!(
                    svg,
                    r#"<rect x="{}" y="{}" width="{}" height="{}" fill="white" stroke="{color}" stroke-width="2"/><rect x="{}" y="{}" width="3" height="3" fill="{color}"/>"#,
                    Px(x - d),
                    Px(y - d),
                    Px(2.0 * d),
                    Px(2.0 * d),
                    Px(x - 1.5),
                    Px(y - 1.5)
                );
            }
        }
    }
}

impl Series {
    /// A solid line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>, color: &str) -> Self {
        Self {
            label: label.into(),
            points,
            color: color.to_string(),
            ..Self::default()
        }
    }

    /// Markers only.
    pub fn scatter(
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        color: &str,
        marker: Marker,
    ) -> Self {
        Self {
            marker: Some(marker),
            ..Self::line(label, points, color)
        }
    }

    /// The same series dashed.
    #[must_use]
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }

    /// The same series with circle markers on the line.
    #[must_use]
    pub fn with_markers(mut self) -> Self {
        self.marker = Some(Marker::Circle);
        self.line_and_markers = true;
        self
    }

    /// The same series with hover text for each point (in the order of `points`).
    #[must_use]
    pub fn with_point_titles(mut self, titles: Vec<String>) -> Self {
        self.point_titles = titles;
        self
    }

    /// The same series with hover text for the whole line.
    #[must_use]
    pub fn with_title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// The last finite point, where a run that ended early stopped.
    pub fn last_point(&self) -> Option<(f64, f64)> {
        self.points
            .iter()
            .rev()
            .copied()
            .find(|p| p.0.is_finite() && p.1.is_finite())
    }

    fn has_points(&self) -> bool {
        self.points
            .iter()
            .any(|p| p.0.is_finite() && p.1.is_finite())
    }
}

/// A chart: title, axis labels, series and optional vertical markers.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// A smaller line under the title (what is plotted, which case), may be empty.
    pub subtitle: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// The data.
    pub series: Vec<Series>,
    /// Vertical lines at these x values, with labels.
    pub vertical_markers: Vec<(f64, String)>,
    /// Horizontal lines at these y values, with labels.
    pub horizontal_markers: Vec<(f64, String)>,
}

/// A rectangle in SVG user units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left edge.
    pub x: f64,
    /// Top edge.
    pub y: f64,
    /// Width.
    pub width: f64,
    /// Height.
    pub height: f64,
}

impl Rect {
    /// Whether the two rectangles overlap (touching edges do not).
    pub fn intersects(&self, other: &Rect) -> bool {
        self.x < other.x + other.width
            && other.x < self.x + self.width
            && self.y < other.y + other.height
            && other.y < self.y + self.height
    }
}

/// Where a chart draws what: its size, the plot area and the legend box.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Width of the SVG.
    pub width: f64,
    /// Height of the SVG.
    pub height: f64,
    /// The plot area (axes frame); data is clipped to it.
    pub plot: Rect,
    /// The legend box, below the plot area (`None` without labelled data).
    pub legend: Option<Rect>,
    title_lines: Vec<String>,
    subtitle_lines: Vec<String>,
    legend_columns: usize,
    legend_column_width: f64,
}

/// Palette for series.
pub const COLORS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
];

const WIDTH: f64 = 720.0;
const PLOT_HEIGHT: f64 = 324.0;
const LEFT: f64 = 78.0;
const RIGHT: f64 = 24.0;
/// Below the plot area: tick labels and the x-axis label.
const BELOW_PLOT: f64 = 50.0;
const LEGEND_ROW: f64 = 18.0;
/// Characters per title line (15 px bold) and per subtitle line (12 px).
const TITLE_CHARS: usize = 78;
const SUBTITLE_CHARS: usize = 100;
/// Approximate width of one 12 px character of the legend.
const CHAR_WIDTH: f64 = 6.8;

/// `text` broken at spaces into lines of at most `width` characters (a longer word stays
/// whole on its own line).
fn wrap(text: &str, width: usize) -> Vec<String> {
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
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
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
struct Extent(f64, f64);

impl Extent {
    const EMPTY: Self = Self(f64::INFINITY, f64::NEG_INFINITY);

    /// Take `v` in, unless it is beyond ±1e300: off any chart (and the span would
    /// overflow), or not finite. (Compared directly: neither bound is ever NaN, so
    /// `f64::min`'s and `max`'s care for NaN would be a cost for nothing; an equal `v`
    /// leaves the bound as they do.)
    #[inline]
    fn add(&mut self, v: f64) {
        if v.abs() <= 1e300 {
            self.0 = if v < self.0 { v } else { self.0 };
            self.1 = if v > self.1 { v } else { self.1 };
        }
    }
}

/// Axis range with a margin around the extent of the data and then `markers`; a flat
/// range is widened.
fn range(mut extent: Extent, markers: impl Iterator<Item = f64>) -> (f64, f64) {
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

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn format_tick(v: f64) -> String {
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

impl Chart {
    /// The series that appear in the legend: labelled and with at least one finite point.
    fn legend_entries(&self) -> Vec<&Series> {
        self.series
            .iter()
            .filter(|s| !s.label.is_empty() && s.has_points())
            .collect()
    }

    /// The layout: title lines, plot area and legend box (below the x-axis label, in as
    /// many columns as fit the width).
    pub fn geometry(&self) -> Geometry {
        let title_lines = wrap(&self.title, TITLE_CHARS);
        let subtitle_lines = wrap(&self.subtitle, SUBTITLE_CHARS);
        let top = 14.0 + 19.0 * title_lines.len() as f64 + 16.0 * subtitle_lines.len() as f64;
        let plot = Rect {
            x: LEFT,
            y: top,
            width: WIDTH - LEFT - RIGHT,
            height: PLOT_HEIGHT,
        };
        let entries = self.legend_entries();
        let longest = entries
            .iter()
            .map(|s| s.label.chars().count())
            .max()
            .unwrap_or(0);
        let legend_column_width = 48.0 + CHAR_WIDTH * longest as f64;
        let available = WIDTH - 2.0 * 12.0;
        let legend_columns =
            ((available / legend_column_width).floor() as usize).clamp(1, entries.len().max(1));
        let rows = entries.len().div_ceil(legend_columns);
        let legend_top = plot.y + plot.height + BELOW_PLOT;
        let legend = (!entries.is_empty()).then(|| {
            let width = (legend_column_width * legend_columns as f64).min(available);
            Rect {
                x: (WIDTH - width) / 2.0,
                y: legend_top,
                width,
                height: 8.0 + LEGEND_ROW * rows as f64,
            }
        });
        let height = legend.map_or(legend_top, |l| l.y + l.height + 8.0);
        Geometry {
            width: WIDTH,
            height,
            plot,
            legend,
            title_lines,
            subtitle_lines,
            legend_columns,
            legend_column_width,
        }
    }

    /// Render to an SVG document.
    pub fn to_svg(&self) -> String {
        let g = self.geometry();
        let plot = g.plot;
        // One pass over the points for both axes (each axis takes its values in the same
        // order as on its own, so the extents are the same to the bit).
        let (mut xs, mut ys) = (Extent::EMPTY, Extent::EMPTY);
        for s in &self.series {
            for &(x, y) in &s.points {
                xs.add(x);
                ys.add(y);
            }
        }
        let (x0, x1) = range(xs, self.vertical_markers.iter().map(|m| m.0));
        let (y0, y1) = range(ys, self.horizontal_markers.iter().map(|m| m.0));
        let (left, top, pw, ph) = (plot.x, plot.y, plot.width, plot.height);
        // By value (no loads through references in the loops of `draw_line`).
        let sx = move |x: f64| left + (x - x0) / (x1 - x0) * pw;
        let sy = move |y: f64| top + (1.0 - (y - y0) / (y1 - y0)) * ph;
        let (width, height) = (g.width, g.height);
        let mut svg = String::new();
        let _ = write!(
            svg,
            r#"<svg xmlns="http://www.w3.org/2000/svg" class="chart" width="{width}" height="{height:.0}" viewBox="0 0 {width} {height:.0}" font-family="sans-serif" font-size="12">"#
        );
        svg.push_str(r#"<rect width="100%" height="100%" fill="white"/>"#);
        for (i, line) in g.title_lines.iter().enumerate() {
            let _ = write!(
                svg,
                r#"<text class="title" x="{}" y="{}" text-anchor="middle" font-size="15" font-weight="bold">{}</text>"#,
                width / 2.0,
                26.0 + 19.0 * i as f64,
                escape(line)
            );
        }
        let subtitle_top = 26.0 + 19.0 * g.title_lines.len() as f64 - 2.0;
        for (i, line) in g.subtitle_lines.iter().enumerate() {
            let _ = write!(
                svg,
                r##"<text class="subtitle" x="{}" y="{}" text-anchor="middle" fill="#444">{}</text>"##,
                width / 2.0,
                subtitle_top + 16.0 * i as f64,
                escape(line)
            );
        }
        // Grid and ticks.
        for t in ticks(x0, x1) {
            let x = Px(sx(t));
            let _ = write!(
                svg,
                r##"<line x1="{x}" y1="{top}" x2="{x}" y2="{}" stroke="#e5e5e5"/><text x="{x}" y="{}" text-anchor="middle">{}</text>"##,
                Px(top + ph),
                Px(top + ph + 16.0),
                format_tick(t)
            );
        }
        for t in ticks(y0, y1) {
            let y = sy(t);
            let _ = write!(
                svg,
                r##"<line x1="{left}" y1="{}" x2="{}" y2="{}" stroke="#e5e5e5"/><text x="{}" y="{}" text-anchor="end">{}</text>"##,
                Px(y),
                Px(left + pw),
                Px(y),
                Px(left - 6.0),
                Px(y + 4.0),
                format_tick(t)
            );
        }
        let _ = write!(
            svg,
            r#"<rect class="plot-area" x="{left}" y="{top}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
        );
        let _ = write!(
            svg,
            r#"<text class="x-label" x="{}" y="{}" text-anchor="middle">{}</text><text class="y-label" transform="translate(18 {}) rotate(-90)" text-anchor="middle">{}</text>"#,
            Px(left + pw / 2.0),
            Px(top + ph + 38.0),
            escape(&self.x_label),
            Px(top + ph / 2.0),
            escape(&self.y_label)
        );
        // Markers.
        for (x, label) in &self.vertical_markers {
            let px = sx(*x);
            let _ = write!(
                svg,
                r##"<line x1="{}" y1="{top}" x2="{}" y2="{}" stroke="#555" stroke-dasharray="2 3"/><text x="{}" y="{}" fill="#555">{}</text>"##,
                Px(px),
                Px(px),
                Px(top + ph),
                Px(px + 4.0),
                Px(top + 14.0),
                escape(label)
            );
        }
        for (y, label) in &self.horizontal_markers {
            let py = sy(*y);
            let _ = write!(
                svg,
                r##"<line x1="{left}" y1="{}" x2="{}" y2="{}" stroke="#555" stroke-dasharray="2 3"/><text x="{}" y="{}" fill="#555">{}</text>"##,
                Px(py),
                Px(left + pw),
                Px(py),
                Px(left + 4.0),
                Px(py - 4.0),
                escape(label)
            );
        }
        // Data, clipped to the plot area.
        let _ = write!(
            svg,
            r#"<svg x="{left}" y="{top}" width="{pw}" height="{ph}" viewBox="{left} {top} {pw} {ph}" overflow="hidden">"#
        );
        for s in &self.series {
            if s.marker.is_none() || s.line_and_markers {
                draw_line(&mut svg, s, sx, sy, pw);
            }
            if let Some(marker) = s.marker {
                for (i, &(x, y)) in s.points.iter().enumerate() {
                    if !(x.is_finite() && y.is_finite()) {
                        continue;
                    }
                    match s.point_titles.get(i) {
                        Some(title) => {
                            let _ = write!(svg, "<g><title>{}</title>", escape(title));
                            marker.draw(&mut svg, sx(x), sy(y), &s.color, 3.2);
                            svg.push_str("</g>");
                        }
                        None => marker.draw(&mut svg, sx(x), sy(y), &s.color, 3.2),
                    }
                }
            }
        }
        svg.push_str("</svg>");
        if let Some(legend) = g.legend {
            self.draw_legend(&mut svg, &g, legend);
        }
        svg.push_str("</svg>\n");
        svg
    }

    fn draw_legend(&self, svg: &mut String, g: &Geometry, legend: Rect) {
        let _ = write!(
            svg,
            r##"<g class="legend"><rect class="legend-box" x="{}" y="{}" width="{}" height="{}" fill="white" stroke="#ccc"/>"##,
            Px(legend.x),
            Px(legend.y),
            Px(legend.width),
            Px(legend.height)
        );
        for (i, s) in self.legend_entries().iter().enumerate() {
            let (row, col) = (i / g.legend_columns, i % g.legend_columns);
            let y = legend.y + 16.0 + LEGEND_ROW * row as f64;
            let x = legend.x + 6.0 + g.legend_column_width * col as f64;
            let dash = if s.dashed {
                r#" stroke-dasharray="7 4""#
            } else {
                ""
            };
            if let (Some(marker), false) = (s.marker, s.line_and_markers) {
                marker.draw(svg, x + 14.0, y - 4.0, &s.color, 4.0);
            } else {
                let _ = write!(
                    svg,
                    r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="2"{dash}/>"#,
                    Px(x),
                    Px(y - 4.0),
                    Px(x + 28.0),
                    Px(y - 4.0),
                    s.color
                );
                if let Some(marker) = s.marker {
                    marker.draw(svg, x + 14.0, y - 4.0, &s.color, 3.2);
                }
            }
            let _ = write!(
                svg,
                r#"<text x="{}" y="{}">{}</text>"#,
                Px(x + 34.0),
                Px(y),
                escape(&s.label)
            );
        }
        svg.push_str("</g>");
    }
}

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
fn draw_line(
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

/// Charts stacked in one SVG, one panel under the other (e.g. two quantities of different
/// units against the same time axis).
pub fn stack(charts: &[Chart]) -> String {
    let geometries: Vec<Geometry> = charts.iter().map(Chart::geometry).collect();
    let height: f64 = geometries.iter().map(|g| g.height.round()).sum();
    let mut svg = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" class="panels" width="{WIDTH}" height="{height:.0}" viewBox="0 0 {WIDTH} {height:.0}">"#
    );
    let mut y = 0.0;
    for (chart, g) in charts.iter().zip(&geometries) {
        let inner = chart.to_svg();
        // The chart's own `<svg ` tag (its first) placed at y.
        let inner = inner.trim_end();
        match inner.split_once("<svg ") {
            Some((before, after)) => {
                let _ = write!(svg, r#"{before}<svg x="0" y="{y:.0}" "#);
                svg.push_str(after);
            }
            None => svg.push_str(inner),
        }
        y += g.height.round();
    }
    svg.push_str("</svg>\n");
    svg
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

    #[test]
    fn a_long_series_is_drawn_with_a_bounded_number_of_points() {
        let points: Vec<(f64, f64)> = (0..200_000)
            .map(|i| (f64::from(i) * 1e-4, (f64::from(i) * 0.37).sin()))
            .collect();
        let chart = Chart {
            series: vec![Series::line("a", points, COLORS[0])],
            ..Chart::default()
        };
        let svg = chart.to_svg();
        let drawn = svg.matches('L').count();
        let columns = (WIDTH - LEFT - RIGHT) as usize + 1;
        assert!(drawn <= 4 * columns, "{drawn} points drawn");
        assert!(
            drawn > 2 * columns,
            "{drawn} points drawn: the extremes are kept"
        );
    }

    #[test]
    fn no_nan_or_infinity_reaches_the_svg() {
        let chart = Chart {
            series: vec![
                Series::line(
                    "huge",
                    vec![
                        (0.0, 1e308),
                        (1.0, -1e308),
                        (2.0, f64::NAN),
                        (3.0, f64::INFINITY),
                    ],
                    COLORS[0],
                ),
                Series::scatter(
                    "points",
                    vec![(1e308, 0.0), (0.5, 1.0)],
                    COLORS[1],
                    Marker::Circle,
                ),
            ],
            vertical_markers: vec![(f64::MAX, "far".into())],
            ..Chart::default()
        };
        let svg = chart.to_svg();
        assert!(!svg.contains("NaN") && !svg.contains("inf"), "{svg}");
    }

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

    #[test]
    fn chart_has_title_labels_legend_and_breaks_on_nan() {
        let chart = Chart {
            title: "Normal force <left>".into(),
            x_label: "time [s]".into(),
            y_label: "F_N [N]".into(),
            series: vec![Series::line(
                "a",
                vec![(0.0, 1.0), (1.0, f64::NAN), (2.0, 3.0)],
                COLORS[0],
            )],
            vertical_markers: vec![(0.52, "0.52 s".into())],
            ..Chart::default()
        };
        let svg = chart.to_svg();
        assert!(svg.contains("Normal force &lt;left&gt;"));
        assert!(svg.contains("time [s]") && svg.contains("F_N [N]") && svg.contains(">a</text>"));
        assert_eq!(
            svg.matches(" M").count() + svg.matches("\"M").count(),
            2,
            "{svg}"
        );
    }

    #[test]
    fn legend_sits_below_the_plot_area_and_skips_empty_series() {
        let many: Vec<Series> = (0..9)
            .map(|i| {
                Series::line(
                    format!("a rather long legend label number {i}"),
                    vec![(0.0, i as f64), (1.0, 2.0)],
                    COLORS[i % COLORS.len()],
                )
            })
            .chain(std::iter::once(Series::scatter(
                "empty",
                vec![],
                COLORS[0],
                Marker::Cross,
            )))
            .collect();
        let chart = Chart {
            title: "A title long enough to be wrapped onto a second line because it names the \
                    case and the vehicle in full"
                .into(),
            series: many,
            ..Chart::default()
        };
        let g = chart.geometry();
        let legend = g.legend.expect("a legend");
        assert!(!legend.intersects(&g.plot), "{g:?}");
        assert!(legend.y >= g.plot.y + g.plot.height);
        assert!(legend.y + legend.height <= g.height && legend.x + legend.width <= g.width);
        assert_eq!(g.title_lines.len(), 2, "{g:?}");
        let svg = chart.to_svg();
        assert!(
            !svg.contains(">empty</text>"),
            "an empty series has no legend entry"
        );
        assert_eq!(svg.matches("a rather long legend label number").count(), 9);
    }

    #[test]
    fn points_carry_their_hover_text() {
        let chart = Chart {
            series: vec![
                Series::scatter("d", vec![(0.0, 1.0), (1.0, 2.0)], COLORS[0], Marker::Circle)
                    .with_point_titles(vec!["case 0".into(), "case 1 <b>".into()]),
            ],
            ..Chart::default()
        };
        let svg = chart.to_svg();
        assert!(svg.contains("<title>case 0</title>") && svg.contains("case 1 &lt;b&gt;"));
    }
}
