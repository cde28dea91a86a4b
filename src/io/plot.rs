//! Minimal SVG figures: lines and scatter points on linear (or log-y) axes with ticks and
//! labels. Enough for a person to look at a curve; data go to CSV for real plotting.

use std::fmt::Write as _;

#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Line,
    Points,
    /// A closed polygon filled translucent: a band between two curves ([`Figure::area`]).
    Area,
    /// Diamonds, larger than points: sparse values that must stand out.
    Diamonds,
}

pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
}

pub struct Figure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_y: bool,
    /// Logarithmic x-axis (ticks at powers of ten).
    pub log_x: bool,
    pub series: Vec<Series>,
    /// Text at data points (x, y, text), e.g. the δt of each point of a chart.
    pub notes: Vec<(f64, f64, String)>,
    /// Shaded x-bands (from, to, label, grey level 0–1 of opacity) drawn behind the data.
    pub bands: Vec<(f64, f64, String, f64)>,
    /// Series against a second y-axis on the right, and its label.
    pub right: Vec<Series>,
    pub y2_label: String,
    /// Fixed axis ranges instead of the data's.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    /// Size in px (default 720 × 480).
    pub size: (f64, f64),
}

const COLOURS: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf",
];

fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).abs().max(1e-300);
    let raw = span / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 7.0)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() * step;
    (0..20)
        .map(|k| first + k as f64 * step)
        .take_while(|v| *v <= hi + 1e-9 * step)
        .collect()
}

fn fmt_tick(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e4 || v.abs() < 1e-3 {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

impl Figure {
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Figure {
        Figure {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_y: false,
            log_x: false,
            series: vec![],
            notes: vec![],
            bands: vec![],
            right: vec![],
            y2_label: String::new(),
            x_range: None,
            y_range: None,
            size: (720.0, 480.0),
        }
    }

    pub fn band(mut self, from: f64, to: f64, label: &str, opacity: f64) -> Self {
        self.bands.push((from, to, label.into(), opacity));
        self
    }

    /// The region between `lower` and `upper` (same x), filled.
    pub fn area(mut self, label: &str, lower: &[(f64, f64)], upper: &[(f64, f64)]) -> Self {
        let mut points = lower.to_vec();
        points.extend(upper.iter().rev());
        self.series.push(Series {
            label: label.into(),
            points,
            style: Style::Area,
        });
        self
    }

    /// Diamonds against the right-hand axis labelled `y2_label`.
    pub fn right_diamonds(mut self, label: &str, y2_label: &str, points: Vec<(f64, f64)>) -> Self {
        self.right.push(Series {
            label: label.into(),
            points,
            style: Style::Diamonds,
        });
        self.y2_label = y2_label.into();
        self
    }

    /// Both axes logarithmic (an error–cost chart).
    pub fn log_log(mut self) -> Self {
        self.log_x = true;
        self.log_y = true;
        self
    }

    /// `text` written beside the point (x, y).
    pub fn note(mut self, x: f64, y: f64, text: &str) -> Self {
        self.notes.push((x, y, text.into()));
        self
    }

    pub fn with_size(mut self, w: f64, h: f64) -> Self {
        self.size = (w, h);
        self
    }

    pub fn with_x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    pub fn line(mut self, label: &str, points: Vec<(f64, f64)>) -> Self {
        self.series.push(Series {
            label: label.into(),
            points,
            style: Style::Line,
        });
        self
    }

    pub fn scatter(mut self, label: &str, points: Vec<(f64, f64)>) -> Self {
        self.series.push(Series {
            label: label.into(),
            points,
            style: Style::Points,
        });
        self
    }

    pub fn svg(&self) -> String {
        let (w, h) = self.size;
        let r = if self.right.is_empty() { 20.0 } else { 70.0 };
        let (l, t, b) = (80.0, 40.0, 60.0);
        let ty = |y: f64| if self.log_y { y.max(1e-300).log10() } else { y };
        let tx = |x: f64| if self.log_x { x.max(1e-300).log10() } else { x };
        let shown = |x: f64, y: f64| {
            x.is_finite() && y.is_finite() && (!self.log_y || y > 0.0) && (!self.log_x || x > 0.0)
        };
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| shown(*x, *y));
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in pts {
            x0 = x0.min(tx(x));
            x1 = x1.max(tx(x));
            y0 = y0.min(ty(y));
            y1 = y1.max(ty(y));
        }
        if !x0.is_finite() {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        if let Some((a, c)) = self.x_range {
            (x0, x1) = (tx(a), tx(c));
        }
        if let Some((a, c)) = self.y_range {
            (y0, y1) = (ty(a), ty(c));
        }
        if x1 == x0 {
            x1 = x0 + 1.0;
        }
        if y1 == y0 {
            y1 = y0 + 1.0;
        }
        let pad = if self.y_range.is_some() {
            0.0
        } else {
            0.04 * (y1 - y0)
        };
        let (y0, y1) = (y0 - pad, y1 + pad);
        let (x0, x1) = if self.log_x && self.x_range.is_none() {
            let pad = 0.04 * (x1 - x0);
            (x0 - pad, x1 + pad)
        } else {
            (x0, x1)
        };
        let sx = |x: f64| l + (tx(x) - x0) / (x1 - x0) * (w - l - r);
        // Tick positions are in axis units (log10 on a log axis).
        let sx_axis = |v: f64| l + (v - x0) / (x1 - x0) * (w - l - r);
        let sy = |y: f64| h - b - (ty(y) - y0) / (y1 - y0) * (h - t - b);
        let mut s = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"13\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n");
        for (from, to, label, opacity) in &self.bands {
            let (a, c) = (sx_axis(tx(*from).max(x0)), sx_axis(tx(*to).min(x1)));
            if c > a {
                let _ = writeln!(s, "<rect x=\"{a:.1}\" y=\"{t}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#000\" fill-opacity=\"{opacity}\"><title>{}</title></rect>", c - a, h - t - b, esc(label));
            }
        }
        let _ = writeln!(
            s,
            "<rect x=\"{l}\" y=\"{t}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>",
            w - l - r,
            h - t - b
        );
        for v in ticks(x0, x1) {
            if self.log_x && (v - v.round()).abs() > 1e-9 {
                continue;
            }
            let x = sx_axis(v);
            let label = if self.log_x {
                format!("1e{}", v.round() as i64)
            } else {
                fmt_tick(v)
            };
            let _ = writeln!(s, "<line x1=\"{x:.1}\" y1=\"{}\" x2=\"{x:.1}\" y2=\"{}\" stroke=\"black\"/><text x=\"{x:.1}\" y=\"{}\" text-anchor=\"middle\">{label}</text>", h - b, h - b + 5.0, h - b + 20.0);
        }
        for v in ticks(y0, y1) {
            let y = h - b - (v - y0) / (y1 - y0) * (h - t - b);
            let label = if self.log_y {
                format!("1e{}", v.round() as i64)
            } else {
                fmt_tick(v)
            };
            if self.log_y && (v - v.round()).abs() > 1e-9 {
                continue;
            }
            let _ = writeln!(s, "<line x1=\"{}\" y1=\"{y:.1}\" x2=\"{l}\" y2=\"{y:.1}\" stroke=\"black\"/><text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{label}</text>", l - 5.0, l - 8.0, y + 4.0);
        }
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">{}</text>",
            w / 2.0,
            esc(&self.title)
        );
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            l + (w - l - r) / 2.0,
            h - 15.0,
            esc(&self.x_label)
        );
        let _ = writeln!(s, "<text x=\"18\" y=\"{}\" text-anchor=\"middle\" transform=\"rotate(-90 18 {})\">{}</text>", t + (h - t - b) / 2.0, t + (h - t - b) / 2.0, esc(&self.y_label));
        for (k, ser) in self.series.iter().enumerate() {
            let c = COLOURS[k % COLOURS.len()];
            let visible = ser.points.iter().filter(|(x, y)| shown(*x, *y));
            match ser.style {
                Style::Line => {
                    let d: Vec<String> = visible
                        .map(|&(x, y)| format!("{:.2},{:.2}", sx(x), sy(y)))
                        .collect();
                    let _ = writeln!(s, "<polyline fill=\"none\" stroke=\"{c}\" stroke-width=\"1.5\" points=\"{}\"/>", d.join(" "));
                }
                Style::Area => {
                    let d: Vec<String> = visible
                        .map(|&(x, y)| format!("{:.2},{:.2}", sx(x), sy(y)))
                        .collect();
                    let _ = writeln!(s, "<polygon fill=\"{c}\" fill-opacity=\"0.3\" stroke=\"none\" points=\"{}\"/>", d.join(" "));
                }
                Style::Diamonds => {
                    for &(x, y) in visible {
                        let (cx, cy) = (sx(x), sy(y));
                        let _ = writeln!(s, "<polygon fill=\"{c}\" points=\"{:.1},{:.1} {:.1},{:.1} {:.1},{:.1} {:.1},{:.1}\"/>", cx, cy - 5.0, cx + 5.0, cy, cx, cy + 5.0, cx - 5.0, cy);
                    }
                }
                Style::Points => {
                    // Few points are data to be seen one by one; many are a cloud.
                    let radius = if ser.points.len() < 300 { 3.5 } else { 1.8 };
                    for &(x, y) in visible {
                        let _ = writeln!(
                            s,
                            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{radius}\" fill=\"{c}\"/>",
                            sx(x),
                            sy(y)
                        );
                    }
                }
            }
            let ly = t + 16.0 + 16.0 * k as f64;
            let _ = writeln!(s, "<rect x=\"{}\" y=\"{}\" width=\"12\" height=\"4\" fill=\"{c}\"/><text x=\"{}\" y=\"{}\">{}</text>", w - r - 200.0, ly - 4.0, w - r - 184.0, ly, esc(&ser.label));
        }
        for (x, y, text) in &self.notes {
            if shown(*x, *y) {
                let _ = writeln!(
                    s,
                    "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" fill=\"#444\">{}</text>",
                    sx(*x) + 5.0,
                    sy(*y) - 4.0,
                    esc(text)
                );
            }
        }
        if !self.right.is_empty() {
            self.right_axis(&mut s, (l, r, t, b), sx);
        }
        s.push_str("</svg>\n");
        s
    }

    /// The right-hand axis and its series (linear), legend entries after the left ones.
    fn right_axis(
        &self,
        s: &mut String,
        (_l, r, t, b): (f64, f64, f64, f64),
        sx: impl Fn(f64) -> f64,
    ) {
        let (w, h) = self.size;
        let ys = self
            .right
            .iter()
            .flat_map(|q| q.points.iter())
            .map(|p| p.1)
            .filter(|y| y.is_finite());
        let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
        for y in ys {
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if !y0.is_finite() {
            (y0, y1) = (0.0, 1.0);
        }
        y0 = y0.min(0.0);
        if y1 <= y0 {
            y1 = y0 + 1.0;
        }
        let y1 = y1 + 0.08 * (y1 - y0);
        let sy = |y: f64| h - b - (y - y0) / (y1 - y0) * (h - t - b);
        let xr = w - r;
        for v in ticks(y0, y1) {
            let y = sy(v);
            let _ = writeln!(s, "<line x1=\"{xr}\" y1=\"{y:.1}\" x2=\"{}\" y2=\"{y:.1}\" stroke=\"black\"/><text x=\"{}\" y=\"{:.1}\">{}</text>", xr + 5.0, xr + 8.0, y + 4.0, fmt_tick(v));
        }
        let ym = t + (h - t - b) / 2.0;
        let _ = writeln!(s, "<text x=\"{}\" y=\"{ym}\" text-anchor=\"middle\" transform=\"rotate(90 {} {ym})\">{}</text>", w - 14.0, w - 14.0, esc(&self.y2_label));
        for (k, ser) in self.right.iter().enumerate() {
            let c = COLOURS[(self.series.len() + k) % COLOURS.len()];
            for &(x, y) in ser
                .points
                .iter()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
            {
                let (cx, cy) = (sx(x), sy(y));
                let _ = writeln!(s, "<polygon fill=\"{c}\" points=\"{:.1},{:.1} {:.1},{:.1} {:.1},{:.1} {:.1},{:.1}\"/>", cx, cy - 5.0, cx + 5.0, cy, cx, cy + 5.0, cx - 5.0, cy);
            }
            let ly = t + 16.0 + 16.0 * (self.series.len() + k) as f64;
            let _ = writeln!(s, "<rect x=\"{}\" y=\"{}\" width=\"12\" height=\"4\" fill=\"{c}\"/><text x=\"{}\" y=\"{}\">{}</text>", w - r - 200.0, ly - 4.0, w - r - 184.0, ly, esc(&ser.label));
        }
    }

    /// Write as SVG, or as PNG by rendering the SVG with `rsvg-convert` (Debian package
    /// librsvg2-bin); any other extension is refused with a message naming it.
    pub fn save(&self, path: &std::path::Path) -> Result<(), String> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("svg") => std::fs::write(path, self.svg())
                .map_err(|e| format!("cannot write {}: {e}", path.display())),
            Some("png") => {
                let svg = path.with_extension("svg");
                std::fs::write(&svg, self.svg())
                    .map_err(|e| format!("cannot write {}: {e}", svg.display()))?;
                let out = std::process::Command::new("rsvg-convert")
                    .arg(&svg)
                    .arg("-o")
                    .arg(path)
                    .output();
                match out {
                    Ok(o) if o.status.success() => Ok(()),
                    Ok(o) => Err(format!("rsvg-convert failed for {}: {}", path.display(), String::from_utf8_lossy(&o.stderr))),
                    Err(_) => Err(format!("--plot {}: PNG needs `rsvg-convert` (apt-get install -y librsvg2-bin); the SVG is at {}", path.display(), svg.display())),
                }
            }
            other => Err(format!(
                "--plot {}: use .svg or .png (got {:?})",
                path.display(),
                other.unwrap_or("no extension")
            )),
        }
    }
}

/// Panels side by side (`columns` per row) in one SVG, each panel at its own size.
pub fn compose(panels: &[Figure], columns: usize) -> String {
    let columns = columns.max(1);
    let (pw, ph) = panels.iter().fold((0.0f64, 0.0f64), |(w, h), p| {
        (w.max(p.size.0), h.max(p.size.1))
    });
    let rows = panels.len().div_ceil(columns);
    let (w, h) = (pw * columns.min(panels.len()) as f64, ph * rows as f64);
    let mut s = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n");
    for (k, p) in panels.iter().enumerate() {
        let (x, y) = ((k % columns) as f64 * pw, (k / columns) as f64 * ph);
        let inner = p
            .svg()
            .replacen("<svg ", &format!("<svg x=\"{x}\" y=\"{y}\" "), 1);
        s.push_str(&inner);
    }
    s.push_str("</svg>\n");
    s
}

/// Write an SVG text to `path` (.svg), and also render it to PNG beside it when `png` is set
/// (needs `rsvg-convert`, Debian package librsvg2-bin).
pub fn save_svg(svg: &str, path: &std::path::Path, png: bool) -> Result<(), String> {
    std::fs::write(path, svg).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    if png {
        let out = path.with_extension("png");
        let o = std::process::Command::new("rsvg-convert")
            .arg(path)
            .arg("-o")
            .arg(&out)
            .output()
            .map_err(|_| {
                format!(
                    "PNG of {} needs `rsvg-convert` (apt-get install -y librsvg2-bin)",
                    path.display()
                )
            })?;
        if !o.status.success() {
            return Err(format!(
                "rsvg-convert failed for {}: {}",
                out.display(),
                String::from_utf8_lossy(&o.stderr)
            ));
        }
    }
    Ok(())
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
