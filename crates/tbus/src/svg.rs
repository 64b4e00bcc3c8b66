//! Hand-written SVG line plots in the layout of the paper's figures 6–9.
//!
//! A [`Figure`] is one or more [`Panel`]s side by side sharing the x and y scales
//! (so "linear left, nonlinear right" are directly comparable), each with line
//! [`Series`] and shaded [`Band`]s (the time intervals during which an axle is on
//! an obstacle). Every series is a `<polyline class="series" data-series="NAME">`
//! and every band a `<rect class="band" data-label="…">`, so a test or a script can
//! find them. Long series are reduced to the minimum and maximum of each
//! half-pixel column, which keeps every peak visible.

use std::fmt::Write as _;

/// A line to draw.
#[derive(Debug, Clone)]
pub struct Series<'a> {
    /// Legend name, also the `data-series` attribute.
    pub name: String,
    /// Times (s).
    pub t: &'a [f64],
    /// Values, already in the plotted unit.
    pub v: Vec<f64>,
    /// CSS colour.
    pub color: &'static str,
    /// Dashed line.
    pub dashed: bool,
}

/// A shaded time interval.
#[derive(Debug, Clone)]
pub struct Band {
    /// Start (s).
    pub t0: f64,
    /// End (s).
    pub t1: f64,
    /// Label, also the `data-label` attribute.
    pub label: String,
}

/// One plot area.
#[derive(Debug, Clone)]
pub struct Panel<'a> {
    /// Title above the panel.
    pub title: String,
    /// Lines.
    pub series: Vec<Series<'a>>,
    /// Shaded intervals.
    pub bands: Vec<Band>,
}

/// Panels side by side with common scales.
#[derive(Debug, Clone)]
pub struct Figure<'a> {
    /// Title of the figure.
    pub title: String,
    /// Label of the y axis (with unit).
    pub y_label: String,
    /// Label of the x axis (with unit).
    pub x_label: String,
    /// The panels, left to right.
    pub panels: Vec<Panel<'a>>,
}

const PANEL_W: f64 = 440.0;
const PANEL_H: f64 = 300.0;
const MARGIN_L: f64 = 64.0;
const MARGIN_R: f64 = 16.0;
const MARGIN_T: f64 = 56.0;
const MARGIN_B: f64 = 72.0;
const GAP: f64 = 40.0;
/// Figure title font size (px) and line height.
const TITLE_FS: f64 = 15.0;
const TITLE_LINE: f64 = 19.0;
/// Legend rows start this far below the plot, under the x-axis label (whose
/// baseline is 30 px below it).
const LEGEND_TOP: f64 = 50.0;
const LEGEND_ROW: f64 = 14.0;

/// A conservative width estimate (px) of `text` in a sans-serif font of size
/// `fs`: 0.62 em per character covers the widest common glyphs of DejaVu/Arial
/// text (lower-case averages ≈ 0.5 em), so text laid out by it is not clipped.
pub fn text_width(text: &str, fs: f64) -> f64 {
    0.62 * fs * text.chars().count() as f64
}

/// `text` broken at spaces into lines no wider than `width` px at size `fs`
/// ([`text_width`]); a single word wider than that stays on its own line.
pub fn wrap(text: &str, fs: f64, width: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut cur = String::new();
    for w in text.split_whitespace() {
        let next = if cur.is_empty() {
            w.to_string()
        } else {
            format!("{cur} {w}")
        };
        if !cur.is_empty() && text_width(&next, fs) > width {
            lines.push(std::mem::take(&mut cur));
            cur = w.to_string();
        } else {
            cur = next;
        }
    }
    if !cur.is_empty() || lines.is_empty() {
        lines.push(cur);
    }
    lines
}

/// Escapes text for XML content and attributes.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// "Nice" tick positions covering [lo, hi], about `n` of them.
pub fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater)
        || !lo.is_finite()
        || !hi.is_finite()
    {
        return vec![lo];
    }
    let raw = (hi - lo) / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

fn fmt_tick(x: f64) -> String {
    let s = format!("{:.3}", x);
    let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    if s == "-0" { "0".into() } else { s }
}

/// Min/max reduction to at most two points per column of width `dt_col`.
fn reduce(t: &[f64], v: &[f64], t0: f64, dt_col: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < t.len() {
        let col = ((t[i] - t0) / dt_col).floor();
        let mut j = i;
        let (mut imin, mut imax) = (i, i);
        while j < t.len() && ((t[j] - t0) / dt_col).floor() == col {
            if v[j] < v[imin] {
                imin = j;
            }
            if v[j] > v[imax] {
                imax = j;
            }
            j += 1;
        }
        let (a, b) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push((t[a], v[a]));
        if b != a {
            out.push((t[b], v[b]));
        }
        i = j;
    }
    out
}

/// The column width (s) of the min/max reduction of a figure whose time axis
/// runs from `x0` to `x1` (s): two columns per pixel of a panel.
pub fn column_width(x0: f64, x1: f64) -> f64 {
    let (x0, x1) = if x0.is_finite() && x1 > x0 {
        (x0, x1)
    } else {
        (0.0, 1.0)
    };
    (x1 - x0) / (2.0 * PANEL_W)
}

/// A column of a [`Reducer`]: its index, (t, v) of its min and of its max, and
/// whether the min came first.
type Column = (f64, (f64, f64), (f64, f64), bool);

/// The min/max reduction of a series sample by sample, for a figure whose time
/// axis runs from `x0` to `x1` (s): the points [`Figure::render`] draws of the
/// whole series, plus its first and last sample (which fix the axis range), in
/// memory bounded by the figure's width, not the record length.
#[derive(Debug, Clone)]
pub struct Reducer {
    t0: f64,
    dt_col: f64,
    /// The current column: its index, (t, v) of its min and of its max, and
    /// the order they were found in.
    col: Option<Column>,
    first: Option<(f64, f64)>,
    last: Option<(f64, f64)>,
    out: Vec<(f64, f64)>,
}

impl Reducer {
    /// A reducer for a time axis from `x0` to `x1` (s).
    pub fn new(x0: f64, x1: f64) -> Self {
        Self {
            t0: x0,
            dt_col: column_width(x0, x1),
            col: None,
            first: None,
            last: None,
            out: Vec::new(),
        }
    }

    fn close(&mut self) {
        if let Some((_, lo, hi, min_first)) = self.col.take() {
            let (a, b) = if min_first { (lo, hi) } else { (hi, lo) };
            self.out.push(a);
            if a != b {
                self.out.push(b);
            }
        }
    }

    /// Adds the sample `v` at time `t` (times increasing).
    pub fn push(&mut self, t: f64, v: f64) {
        if self.first.is_none() {
            self.first = Some((t, v));
        }
        self.last = Some((t, v));
        let c = ((t - self.t0) / self.dt_col).floor();
        match &mut self.col {
            Some((k, lo, hi, min_first)) if *k == c => {
                // Strict comparisons: the first sample of a repeated extreme, as
                // `reduce`; the earlier of min and max is drawn first.
                if v < lo.1 {
                    *lo = (t, v);
                    *min_first = false;
                }
                if v > hi.1 {
                    *hi = (t, v);
                    *min_first = true;
                }
            }
            _ => {
                self.close();
                self.col = Some((c, (t, v), (t, v), true));
            }
        }
    }

    /// The points kept, as (times, values).
    pub fn finish(mut self) -> (Vec<f64>, Vec<f64>) {
        self.close();
        let mut pts = Vec::with_capacity(self.out.len() + 2);
        if let Some(f) = self.first
            && self.out.first() != Some(&f)
        {
            pts.push(f);
        }
        pts.extend_from_slice(&self.out);
        if let Some(l) = self.last
            && pts.last() != Some(&l)
        {
            pts.push(l);
        }
        pts.into_iter().unzip()
    }
}

impl Figure<'_> {
    /// The x range (s) and y range common to all panels, y padded by 5 %.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for p in &self.panels {
            for s in &p.series {
                if let (Some(a), Some(b)) = (s.t.first(), s.t.last()) {
                    x0 = x0.min(*a);
                    x1 = x1.max(*b);
                }
                for &y in &s.v {
                    y0 = y0.min(y);
                    y1 = y1.max(y);
                }
            }
        }
        if !x0.is_finite() || x1 <= x0 {
            (x0, x1) = (0.0, 1.0);
        }
        if !y0.is_finite() || y1 <= y0 {
            let c = if y0.is_finite() { y0 } else { 0.0 };
            (y0, y1) = (c - 1.0, c + 1.0);
        }
        let pad = 0.05 * (y1 - y0);
        ((x0, x1), (y0 - pad, y1 + pad))
    }

    /// The SVG document.
    pub fn render(&self) -> String {
        let n = self.panels.len().max(1) as f64;
        let width = MARGIN_L + n * PANEL_W + (n - 1.0) * (GAP + MARGIN_L) + MARGIN_R;
        // The title wraps inside the figure (a long one was clipped at both
        // edges); the plots move down by its extra lines.
        let title = wrap(&self.title, TITLE_FS, width - 16.0);
        let extra_top = TITLE_LINE * (title.len() - 1) as f64;
        // Legend rows below the x-axis label, two entries per row.
        let rows = self
            .panels
            .iter()
            .map(|p| p.series.len().div_ceil(2))
            .max()
            .unwrap_or(0)
            .max(1) as f64;
        let margin_b = MARGIN_B.max(LEGEND_TOP + LEGEND_ROW * rows + 8.0);
        let height = MARGIN_T + extra_top + PANEL_H + margin_b;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(s, "<title>{}</title>", escape(&self.title));
        let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
        for (i, line) in title.iter().enumerate() {
            let _ = writeln!(
                s,
                r#"<text class="title" x="{:.1}" y="{:.1}" text-anchor="middle" font-size="{TITLE_FS}">{}</text>"#,
                width / 2.0,
                20.0 + TITLE_LINE * i as f64,
                escape(line)
            );
        }
        let xt = ticks(x0, x1, 8);
        let yt = ticks(y0, y1, 6);
        for (k, p) in self.panels.iter().enumerate() {
            let left = MARGIN_L + k as f64 * (PANEL_W + GAP + MARGIN_L);
            let top = MARGIN_T + extra_top;
            let sx = |t: f64| left + (t - x0) / (x1 - x0) * PANEL_W;
            let sy = |y: f64| top + (y1 - y) / (y1 - y0) * PANEL_H;
            let _ = writeln!(s, r#"<g class="panel" data-title="{}">"#, escape(&p.title));
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="13">{}</text>"#,
                left + PANEL_W / 2.0,
                top - 22.0,
                escape(&p.title)
            );
            for b in &p.bands {
                let (a, c) = (sx(b.t0.max(x0)), sx(b.t1.min(x1)));
                if c > a {
                    let _ = writeln!(
                        s,
                        r##"<rect class="band" data-label="{}" x="{a:.2}" y="{top:.1}" width="{:.2}" height="{PANEL_H:.1}" fill="#f2c14e" fill-opacity="0.35"><title>{}</title></rect>"##,
                        escape(&b.label),
                        (c - a).max(0.5),
                        escape(&b.label)
                    );
                }
            }
            for &t in &xt {
                let x = sx(t);
                let _ = writeln!(
                    s,
                    r##"<line x1="{x:.2}" y1="{top:.1}" x2="{x:.2}" y2="{:.1}" stroke="#ddd"/><text x="{x:.2}" y="{:.1}" text-anchor="middle">{}</text>"##,
                    top + PANEL_H,
                    top + PANEL_H + 16.0,
                    fmt_tick(t)
                );
            }
            for &y in &yt {
                let yy = sy(y);
                let _ = writeln!(
                    s,
                    r##"<line x1="{left:.1}" y1="{yy:.2}" x2="{:.1}" y2="{yy:.2}" stroke="#ddd"/><text x="{:.1}" y="{:.2}" text-anchor="end">{}</text>"##,
                    left + PANEL_W,
                    left - 6.0,
                    yy + 4.0,
                    fmt_tick(y)
                );
            }
            if y0 < 0.0 && y1 > 0.0 {
                let _ = writeln!(
                    s,
                    r##"<line x1="{left:.1}" y1="{:.2}" x2="{:.1}" y2="{:.2}" stroke="#888"/>"##,
                    sy(0.0),
                    left + PANEL_W,
                    sy(0.0)
                );
            }
            let _ = writeln!(
                s,
                r#"<rect x="{left:.1}" y="{top:.1}" width="{PANEL_W:.1}" height="{PANEL_H:.1}" fill="none" stroke="black"/>"#
            );
            let dt_col = column_width(x0, x1);
            for (j, ser) in p.series.iter().enumerate() {
                let pts = reduce(ser.t, &ser.v, x0, dt_col);
                let mut d = String::with_capacity(pts.len() * 16);
                for (t, y) in pts {
                    let _ = write!(d, "{:.2},{:.2} ", sx(t), sy(y));
                }
                let dash = if ser.dashed {
                    r#" stroke-dasharray="6 3""#
                } else {
                    ""
                };
                let _ = writeln!(
                    s,
                    r#"<polyline class="series" data-series="{}" fill="none" stroke="{}" stroke-width="1.2"{dash} points="{}"/>"#,
                    escape(&ser.name),
                    ser.color,
                    d.trim_end()
                );
                let ly = top + PANEL_H + LEGEND_TOP + LEGEND_ROW * (j / 2) as f64;
                let lx = left + 10.0 + 210.0 * (j % 2) as f64;
                let _ = writeln!(
                    s,
                    r#"<line x1="{lx:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="2"{dash}/><text x="{:.1}" y="{ly:.1}">{}</text>"#,
                    ly - 4.0,
                    lx + 24.0,
                    ly - 4.0,
                    ser.color,
                    lx + 30.0,
                    escape(&ser.name)
                );
            }
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                left + PANEL_W / 2.0,
                top + PANEL_H + 30.0,
                escape(&self.x_label)
            );
            let _ = writeln!(
                s,
                r#"<text transform="translate({:.1},{:.1}) rotate(-90)" text-anchor="middle">{}</text>"#,
                left - 46.0,
                top + PANEL_H / 2.0,
                escape(&self.y_label)
            );
            let _ = writeln!(s, "</g>");
        }
        s.push_str("</svg>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice_and_cover_the_range() {
        // 9 s in about 8 steps: 1.125 rounds up to the nice step 2
        let t = ticks(0.0, 9.0, 8);
        assert_eq!(t.len(), 5);
        assert!((t[4] - 8.0).abs() < 1e-12);
        let t = ticks(-12.3, 47.0, 6);
        assert!(t.windows(2).all(|w| ((w[1] - w[0]) - 10.0).abs() < 1e-9));
    }

    #[test]
    fn a_reduced_series_draws_the_same_points_as_the_whole_one() {
        let t: Vec<f64> = (0..20_001).map(|i| i as f64 * 5e-4).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|&x| (37.0 * x).sin() + 0.3 * (501.0 * x).cos())
            .collect();
        let (x0, x1) = (t[0], t[t.len() - 1]);
        let mut r = Reducer::new(x0, x1);
        t.iter().zip(&v).for_each(|(&a, &b)| r.push(a, b));
        let (rt, rv) = r.finish();
        // 2·PANEL_W columns (one more for a sample exactly at x1), at most two
        // points each, and the first and last sample.
        assert!(
            rt.len() <= 2 * (2 * PANEL_W as usize + 1) + 2,
            "{} points",
            rt.len()
        );
        // The same axis range, and the same drawn points (samples picked, not
        // computed: the same values exactly).
        assert_eq!((rt[0], rt[rt.len() - 1]), (x0, x1));
        let dt = column_width(x0, x1);
        assert_eq!(reduce(&rt, &rv, x0, dt), reduce(&t, &v, x0, dt));
    }

    #[test]
    fn reduction_keeps_extremes() {
        let t: Vec<f64> = (0..10_000).map(|i| i as f64 * 1e-3).collect();
        let v: Vec<f64> = t.iter().map(|&x| (37.0 * x).sin()).collect();
        let r = reduce(&t, &v, 0.0, 0.01);
        assert!(r.len() <= 2 * 1000 + 2);
        let vmax = r.iter().fold(f64::NEG_INFINITY, |m, p| m.max(p.1));
        let full = v.iter().fold(f64::NEG_INFINITY, |m, &p| m.max(p));
        assert!(vmax == full);
    }

    #[test]
    fn long_titles_wrap_inside_the_figure_and_the_legend_clears_the_axis_label() {
        let t = [0.0, 1.0];
        let title =
            "vertical displacement of the left front half axle z1: linear and nonlinear overlaid";
        let series = |name: &str| Series {
            name: name.into(),
            t: &t,
            v: vec![0.0, 1.0],
            color: "black",
            dashed: false,
        };
        let fig = Figure {
            title: title.into(),
            y_label: "z1 (mm)".into(),
            x_label: "t (s)".into(),
            panels: vec![Panel {
                title: "both models".into(),
                series: vec![series("linear z1"), series("nonlinear z1")],
                bands: vec![],
            }],
        };
        let svg = fig.render();
        let width: f64 = svg
            .split("width=\"")
            .nth(1)
            .and_then(|r| r.split('"').next())
            .unwrap()
            .parse()
            .unwrap();
        // Every title line, centred, fits inside the figure by the estimate.
        let lines: Vec<&str> = svg
            .lines()
            .filter(|l| l.contains("class=\"title\""))
            .map(|l| l.split('>').nth(1).unwrap().split('<').next().unwrap())
            .collect();
        assert!(lines.len() >= 2, "{lines:?}");
        assert_eq!(lines.join(" "), title);
        for l in &lines {
            assert!(text_width(l, TITLE_FS) <= width, "{l}");
        }
        // The legend's text baselines lie at least one text height (12 px)
        // below the x-axis label's baseline.
        let y_of = |text: &str| -> f64 {
            let tag = format!(">{text}</text>");
            let at = svg.find(&tag).unwrap();
            let open = svg[..at].rfind("<text").unwrap();
            svg[open..at]
                .split(" y=\"")
                .nth(1)
                .and_then(|r| r.split('"').next())
                .unwrap()
                .parse()
                .unwrap()
        };
        let label = y_of("t (s)");
        for name in ["linear z1", "nonlinear z1"] {
            assert!(y_of(name) - label >= 12.0, "{name}");
        }
    }

    #[test]
    fn render_names_series_and_bands() {
        let t = [0.0, 1.0, 2.0];
        let fig = Figure {
            title: "a < b".into(),
            y_label: "z (mm)".into(),
            x_label: "t (s)".into(),
            panels: vec![Panel {
                title: "p".into(),
                series: vec![Series {
                    name: "lin z".into(),
                    t: &t,
                    v: vec![0.0, 1.0, -1.0],
                    color: "black",
                    dashed: false,
                }],
                bands: vec![Band {
                    t0: 0.5,
                    t1: 0.6,
                    label: "obstacle 1".into(),
                }],
            }],
        };
        let svg = fig.render();
        assert!(svg.contains(r#"data-series="lin z""#));
        assert!(svg.contains(r#"data-label="obstacle 1""#));
        assert!(svg.contains("a &lt; b"));
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    }
}
