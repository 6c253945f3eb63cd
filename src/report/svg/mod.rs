//! Self-contained SVG charts: line charts for time series and scatter charts for studies.
//!
//! Drawn by hand (no system fonts or libraries needed): text is left to the SVG viewer,
//! axes get "nice" ticks, every chart has a title, axis labels with units and a legend
//! **below** the plot area (never over the data). The layout is computed by
//! [`Chart::geometry`] and emitted with `class` names (`chart`, `plot-area`, `legend-box`,
//! `x-label`, `y-label`) so that tests can read it back from the SVG. Scatter points and
//! lines carry hover text (`<title>`) when their series has it.

mod axes;
mod line;

use std::fmt::Write;

use axes::{Extent, format_tick, range, ticks, wrap};
use line::draw_line;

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

/// Text for SVG: `&`, `<` and `>` escaped.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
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
