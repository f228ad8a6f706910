//! A small SVG writer for "predicted vs measured torque, with the error below" (no plotting
//! crate): two stacked panels sharing the time axis, with ticks, labels and a legend.

use std::fmt::Write as _;

use crate::error::{Error, Result, check_len};

/// One line of a panel.
#[derive(Debug, Clone)]
pub struct Line<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Values, one per time sample.
    pub values: &'a [f64],
    /// SVG colour (e.g. `"#d62728"`).
    pub color: &'a str,
    /// Stroke width in pixels.
    pub width: f64,
}

/// The figure: a title, shared time axis, top panel lines (torques) and bottom panel lines
/// (errors).
#[derive(Debug, Clone)]
pub struct TorquePlot<'a> {
    /// Title above the top panel.
    pub title: &'a str,
    /// Time samples (s).
    pub time: &'a [f64],
    /// Lines of the top panel.
    pub top: Vec<Line<'a>>,
    /// Lines of the bottom panel.
    pub bottom: Vec<Line<'a>>,
    /// Y-axis label of the top panel.
    pub top_label: &'a str,
    /// Y-axis label of the bottom panel.
    pub bottom_label: &'a str,
    /// Optional shaded time spans `(start, end, label)` (e.g. the motion sets).
    pub spans: Vec<(f64, f64, &'a str)>,
}

impl<'a> TorquePlot<'a> {
    /// The usual figure: measured and predicted torque on top, `predicted - measured` below.
    pub fn torque(
        title: &'a str,
        time: &'a [f64],
        measured: &'a [f64],
        predicted: &'a [f64],
        error: &'a [f64],
    ) -> Self {
        TorquePlot {
            title,
            time,
            top: vec![
                Line { label: "measured", values: measured, color: "#222222", width: 1.0 },
                Line { label: "predicted", values: predicted, color: "#d62728", width: 1.2 },
            ],
            bottom: vec![Line { label: "predicted - measured", values: error, color: "#1f77b4", width: 1.0 }],
            top_label: "torque (N m)",
            bottom_label: "error (N m)",
            spans: Vec::new(),
        }
    }

    /// Renders the SVG document. Errors if a line's length differs from the time axis or there
    /// are fewer than two samples.
    pub fn to_svg(&self) -> Result<String> {
        let n = self.time.len();
        if n < 2 {
            return Err(Error::NotEnoughData("a plot needs at least 2 samples".into()));
        }
        for l in self.top.iter().chain(&self.bottom) {
            check_len(&format!("plot line `{}`", l.label), n, l.values.len())?;
        }
        let (w, h) = (1000.0, 620.0);
        let (left, right) = (80.0, 20.0);
        let top_panel = (50.0, 380.0); // y from, y to
        let bottom_panel = (420.0, 570.0);
        let (t0, t1) = finite_range(self.time.iter().copied()).unwrap_or((0.0, 1.0));
        let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };
        let xmap = |t: f64| left + (t - t0) / (t1 - t0) * (w - left - right);
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="28" font-size="16" text-anchor="middle">{}</text>"#,
            w / 2.0,
            esc(self.title)
        );
        for (panel, lines, label) in
            [(top_panel, &self.top, self.top_label), (bottom_panel, &self.bottom, self.bottom_label)]
        {
            let (y0, y1) = panel;
            let (lo, hi) = finite_range(lines.iter().flat_map(|l| l.values.iter().copied())).unwrap_or((-1.0, 1.0));
            let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
            let (lo, hi) = (lo - pad, hi + pad);
            let ymap = |v: f64| y1 - (v - lo) / (hi - lo) * (y1 - y0);
            for (a, b, lab) in &self.spans {
                let (xa, xb) = (xmap(a.max(t0)), xmap(b.min(t1)));
                if xb > xa {
                    let _ = writeln!(
                        s,
                        r##"<rect x="{xa:.1}" y="{y0}" width="{:.1}" height="{}" fill="#f0f0f0"/><text x="{:.1}" y="{}" fill="#888" text-anchor="middle">{}</text>"##,
                        xb - xa,
                        y1 - y0,
                        (xa + xb) / 2.0,
                        y0 + 14.0,
                        esc(lab)
                    );
                }
            }
            let _ = writeln!(
                s,
                r##"<rect x="{left}" y="{y0}" width="{}" height="{}" fill="none" stroke="#444"/>"##,
                w - left - right,
                y1 - y0
            );
            for v in ticks(lo, hi, 6) {
                let y = ymap(v);
                let _ = writeln!(
                    s,
                    r##"<line x1="{left}" x2="{:.1}" y1="{y:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" text-anchor="end">{}</text>"##,
                    w - right,
                    left - 6.0,
                    y + 4.0,
                    fmt_tick(v)
                );
            }
            if lo < 0.0 && hi > 0.0 {
                let y = ymap(0.0);
                let _ =
                    writeln!(s, r##"<line x1="{left}" x2="{:.1}" y1="{y:.1}" y2="{y:.1}" stroke="#999"/>"##, w - right);
            }
            let _ = writeln!(
                s,
                r#"<text transform="translate(20,{:.1}) rotate(-90)" text-anchor="middle">{}</text>"#,
                (y0 + y1) / 2.0,
                esc(label)
            );
            for l in lines.iter() {
                let mut d = String::new();
                let mut pen = false;
                for (t, v) in self.time.iter().zip(l.values) {
                    if !(t.is_finite() && v.is_finite()) {
                        pen = false;
                        continue;
                    }
                    let _ = write!(d, "{}{:.1},{:.1} ", if pen { "L" } else { "M" }, xmap(*t), ymap(*v));
                    pen = true;
                }
                let _ = writeln!(
                    s,
                    r#"<path d="{}" fill="none" stroke="{}" stroke-width="{}"/>"#,
                    d.trim_end(),
                    l.color,
                    l.width
                );
            }
            for (k, l) in lines.iter().enumerate() {
                let x = left + 10.0 + 200.0 * k as f64;
                let y = y0 + 30.0;
                let _ = writeln!(
                    s,
                    r#"<line x1="{x}" x2="{}" y1="{y}" y2="{y}" stroke="{}" stroke-width="2"/><text x="{}" y="{}">{}</text>"#,
                    x + 20.0,
                    l.color,
                    x + 25.0,
                    y + 4.0,
                    esc(l.label)
                );
            }
        }
        for v in ticks(t0, t1, 10) {
            let x = xmap(v);
            let _ = writeln!(
                s,
                r##"<line x1="{x:.1}" x2="{x:.1}" y1="{}" y2="{}" stroke="#444"/><text x="{x:.1}" y="{}" text-anchor="middle">{}</text>"##,
                bottom_panel.1,
                bottom_panel.1 + 5.0,
                bottom_panel.1 + 18.0,
                fmt_tick(v)
            );
        }
        let _ = writeln!(s, r#"<text x="{}" y="{}" text-anchor="middle">time (s)</text>"#, w / 2.0, h - 12.0);
        s.push_str("</svg>\n");
        Ok(s)
    }

    /// Renders and writes the SVG to `path`.
    pub fn write(&self, path: impl AsRef<std::path::Path>) -> Result<()> {
        let path = path.as_ref();
        std::fs::write(path, self.to_svg()?).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })
    }
}

fn finite_range(it: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let mut r: Option<(f64, f64)> = None;
    for v in it.filter(|v| v.is_finite()) {
        r = Some(match r {
            None => (v, v),
            Some((a, b)) => (a.min(v), b.max(v)),
        });
    }
    r
}

/// "Nice" tick positions (1, 2, 5 x 10^k steps) covering `[lo, hi]` with about `target` ticks.
pub fn ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || target == 0 {
        return Vec::new();
    }
    let raw = (hi - lo) / target as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

fn fmt_tick(v: f64) -> String {
    // (Exponent form for ticks whose digits would run long, 1e16 and more: a plot of nonsense
    // stays readable, and a clock's 1.7e9 s stays a time stamp.)
    if v.is_finite() && v.abs() >= 1e16 {
        return format!("{v:e}");
    }
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    if s == "-0" { "0".to_string() } else { s }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}
