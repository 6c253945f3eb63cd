//! Self-contained SVG charts: line charts for time series and scatter charts for studies.
//!
//! Drawn by hand (no system fonts or libraries needed): text is left to the SVG viewer,
//! axes get "nice" ticks, every chart has a title, axis labels with units and a legend.

use std::fmt::Write;

/// One data series.
#[derive(Debug, Clone)]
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
}

impl Marker {
    fn draw(self, svg: &mut String, x: f64, y: f64, color: &str, size: f64) {
        match self {
            Marker::Circle => {
                let _ = write!(
                    svg,
                    r#"<circle cx="{x:.1}" cy="{y:.1}" r="{size:.1}" fill="{color}" fill-opacity="0.85"/>"#
                );
            }
            Marker::Cross => {
                let d = size;
                let _ = write!(
                    svg,
                    r#"<path d="M{:.1},{:.1}L{:.1},{:.1}M{:.1},{:.1}L{:.1},{:.1}" stroke="{color}" stroke-width="1.6"/>"#,
                    x - d,
                    y - d,
                    x + d,
                    y + d,
                    x - d,
                    y + d,
                    x + d,
                    y - d
                );
            }
            Marker::Triangle => {
                let d = size * 1.2;
                let _ = write!(
                    svg,
                    r#"<path d="M{x:.1},{:.1}L{:.1},{:.1}L{:.1},{:.1}Z" fill="{color}"/>"#,
                    y - d,
                    x + d,
                    y + 0.8 * d,
                    x - d,
                    y + 0.8 * d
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
            dashed: false,
            marker: None,
            line_and_markers: false,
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
}

/// A chart: title, axis labels, series and optional vertical markers.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Title.
    pub title: String,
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

/// Palette for series.
pub const COLORS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
];

const WIDTH: f64 = 720.0;
const HEIGHT: f64 = 420.0;
const LEFT: f64 = 78.0;
const RIGHT: f64 = 24.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 56.0;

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

/// Axis range with a margin; a flat range is widened.
fn range(values: impl Iterator<Item = f64>, markers: &[f64]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values
        .chain(markers.iter().copied())
        .filter(|v| v.is_finite())
    {
        lo = lo.min(v);
        hi = hi.max(v);
    }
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
    /// Render to an SVG document.
    pub fn to_svg(&self) -> String {
        let xs = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0));
        let vx: Vec<f64> = self.vertical_markers.iter().map(|m| m.0).collect();
        let (x0, x1) = range(xs, &vx);
        let ys = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1));
        let hy: Vec<f64> = self.horizontal_markers.iter().map(|m| m.0).collect();
        let (y0, y1) = range(ys, &hy);
        let pw = WIDTH - LEFT - RIGHT;
        let ph = HEIGHT - TOP - BOTTOM;
        let sx = |x: f64| LEFT + (x - x0) / (x1 - x0) * pw;
        let sy = |y: f64| TOP + (1.0 - (y - y0) / (y1 - y0)) * ph;
        let mut svg = String::new();
        let _ = write!(
            svg,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" viewBox="0 0 {WIDTH} {HEIGHT}" font-family="sans-serif" font-size="12">"#
        );
        let _ = write!(
            svg,
            r#"<rect width="100%" height="100%" fill="white"/><text x="{}" y="22" text-anchor="middle" font-size="15" font-weight="bold">{}</text>"#,
            WIDTH / 2.0,
            escape(&self.title)
        );
        // Grid and ticks.
        for t in ticks(x0, x1) {
            let x = sx(t);
            let _ = write!(
                svg,
                r##"<line x1="{x:.1}" y1="{TOP}" x2="{x:.1}" y2="{:.1}" stroke="#e5e5e5"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"##,
                TOP + ph,
                TOP + ph + 16.0,
                format_tick(t)
            );
        }
        for t in ticks(y0, y1) {
            let y = sy(t);
            let _ = write!(
                svg,
                r##"<line x1="{LEFT}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#e5e5e5"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
                LEFT + pw,
                LEFT - 6.0,
                y + 4.0,
                format_tick(t)
            );
        }
        let _ = write!(
            svg,
            r#"<rect x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
        );
        let _ = write!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text><text transform="translate(18 {:.1}) rotate(-90)" text-anchor="middle">{}</text>"#,
            LEFT + pw / 2.0,
            HEIGHT - 14.0,
            escape(&self.x_label),
            TOP + ph / 2.0,
            escape(&self.y_label)
        );
        // Markers.
        for (x, label) in &self.vertical_markers {
            let px = sx(*x);
            let _ = write!(
                svg,
                r##"<line x1="{px:.1}" y1="{TOP}" x2="{px:.1}" y2="{:.1}" stroke="#555" stroke-dasharray="2 3"/><text x="{:.1}" y="{:.1}" fill="#555">{}</text>"##,
                TOP + ph,
                px + 4.0,
                TOP + 14.0,
                escape(label)
            );
        }
        for (y, label) in &self.horizontal_markers {
            let py = sy(*y);
            let _ = write!(
                svg,
                r##"<line x1="{LEFT}" y1="{py:.1}" x2="{:.1}" y2="{py:.1}" stroke="#555" stroke-dasharray="2 3"/><text x="{:.1}" y="{:.1}" fill="#555">{}</text>"##,
                LEFT + pw,
                LEFT + 4.0,
                py - 4.0,
                escape(label)
            );
        }
        // Data.
        let _ = write!(
            svg,
            r#"<svg x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}" viewBox="{LEFT} {TOP} {pw} {ph}" overflow="hidden">"#
        );
        for s in &self.series {
            if let Some(marker) = s.marker {
                for &(x, y) in s
                    .points
                    .iter()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                {
                    marker.draw(&mut svg, sx(x), sy(y), &s.color, 3.2);
                }
                if !s.line_and_markers {
                    continue;
                }
            }
            let mut path = String::new();
            let mut pen_down = false;
            for &(x, y) in &s.points {
                if x.is_finite() && y.is_finite() {
                    let _ = write!(
                        path,
                        "{}{:.1},{:.1} ",
                        if pen_down { "L" } else { "M" },
                        sx(x),
                        sy(y)
                    );
                    pen_down = true;
                } else {
                    pen_down = false;
                }
            }
            let dash = if s.dashed {
                r#" stroke-dasharray="7 4""#
            } else {
                ""
            };
            let _ = write!(
                svg,
                r#"<path d="{path}" fill="none" stroke="{}" stroke-width="1.8"{dash}/>"#,
                s.color
            );
        }
        svg.push_str("</svg>");
        // Legend: a white box in the top-right corner of the plot, sized to its labels.
        let longest = self
            .series
            .iter()
            .map(|s| s.label.chars().count())
            .max()
            .unwrap_or(0);
        let box_width = 50.0 + 7.2 * longest as f64;
        let box_height = 8.0 + 18.0 * self.series.len() as f64;
        // The corner that hides the fewest data points.
        let corners = [
            (LEFT + pw - box_width - 6.0, TOP + 4.0),
            (LEFT + 6.0, TOP + 4.0),
            (LEFT + pw - box_width - 6.0, TOP + ph - box_height - 4.0),
            (LEFT + 6.0, TOP + ph - box_height - 4.0),
        ];
        let hidden = |(bx, by): (f64, f64)| {
            self.series
                .iter()
                .flat_map(|s| s.points.iter())
                .filter(|p| {
                    let (x, y) = (sx(p.0), sy(p.1));
                    x >= bx && x <= bx + box_width && y >= by && y <= by + box_height
                })
                .count()
        };
        let (box_x, box_y) = corners
            .iter()
            .copied()
            .min_by_key(|c| hidden(*c))
            .unwrap_or(corners[0]);
        if !self.series.is_empty() {
            let _ = write!(
                svg,
                r##"<rect x="{box_x:.1}" y="{box_y:.1}" width="{box_width:.1}" height="{box_height:.1}" fill="white" fill-opacity="0.85" stroke="#ccc"/>"##
            );
        }
        for (i, s) in self.series.iter().enumerate() {
            let y = box_y + 16.0 + 18.0 * i as f64;
            let x = box_x + 6.0;
            let dash = if s.dashed {
                r#" stroke-dasharray="7 4""#
            } else {
                ""
            };
            if let (Some(marker), false) = (s.marker, s.line_and_markers) {
                marker.draw(&mut svg, x + 14.0, y - 4.0, &s.color, 4.0);
            } else {
                let _ = write!(
                    svg,
                    r#"<line x1="{x:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="2"{dash}/>"#,
                    y - 4.0,
                    x + 28.0,
                    y - 4.0,
                    s.color
                );
            }
            let _ = write!(
                svg,
                r#"<text x="{:.1}" y="{y:.1}">{}</text>"#,
                x + 34.0,
                escape(&s.label)
            );
        }
        svg.push_str("</svg>\n");
        svg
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
            horizontal_markers: vec![],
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
}
