//! Minimal SVG figures: lines and scatter points on linear (or log-y) axes with ticks and
//! labels. Enough for a person to look at a curve; data go to CSV for real plotting.

use std::fmt::Write as _;

#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Line,
    Points,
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
    pub series: Vec<Series>,
    /// Shaded x-bands (from, to, label) drawn behind the data.
    pub bands: Vec<(f64, f64, String)>,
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
            series: vec![],
            bands: vec![],
        }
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
        let (w, h) = (720.0, 480.0);
        let (l, r, t, b) = (80.0, 20.0, 40.0, 60.0);
        let ty = |y: f64| if self.log_y { y.max(1e-300).log10() } else { y };
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite() && (!self.log_y || *y > 0.0));
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(ty(y));
            y1 = y1.max(ty(y));
        }
        if !x0.is_finite() {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        if x1 == x0 {
            x1 = x0 + 1.0;
        }
        if y1 == y0 {
            y1 = y0 + 1.0;
        }
        let pad = 0.04 * (y1 - y0);
        let (y0, y1) = (y0 - pad, y1 + pad);
        let sx = |x: f64| l + (x - x0) / (x1 - x0) * (w - l - r);
        let sy = |y: f64| h - b - (ty(y) - y0) / (y1 - y0) * (h - t - b);
        let mut s = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"13\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n");
        for (from, to, label) in &self.bands {
            let (a, c) = (sx(from.max(x0)), sx(to.min(x1)));
            if c > a {
                let _ = writeln!(s, "<rect x=\"{a:.1}\" y=\"{t}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#000\" fill-opacity=\"0.08\"><title>{}</title></rect>", c - a, h - t - b, esc(label));
            }
        }
        let _ = writeln!(
            s,
            "<rect x=\"{l}\" y=\"{t}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>",
            w - l - r,
            h - t - b
        );
        for v in ticks(x0, x1) {
            let x = sx(v);
            let _ = writeln!(s, "<line x1=\"{x:.1}\" y1=\"{}\" x2=\"{x:.1}\" y2=\"{}\" stroke=\"black\"/><text x=\"{x:.1}\" y=\"{}\" text-anchor=\"middle\">{}</text>", h - b, h - b + 5.0, h - b + 20.0, fmt_tick(v));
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
            let visible = ser
                .points
                .iter()
                .filter(|(x, y)| x.is_finite() && y.is_finite() && (!self.log_y || *y > 0.0));
            match ser.style {
                Style::Line => {
                    let d: Vec<String> = visible
                        .map(|&(x, y)| format!("{:.2},{:.2}", sx(x), sy(y)))
                        .collect();
                    let _ = writeln!(s, "<polyline fill=\"none\" stroke=\"{c}\" stroke-width=\"1.5\" points=\"{}\"/>", d.join(" "));
                }
                Style::Points => {
                    for &(x, y) in visible {
                        let _ = writeln!(
                            s,
                            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"1.8\" fill=\"{c}\"/>",
                            sx(x),
                            sy(y)
                        );
                    }
                }
            }
            let ly = t + 16.0 + 16.0 * k as f64;
            let _ = writeln!(s, "<rect x=\"{}\" y=\"{}\" width=\"12\" height=\"4\" fill=\"{c}\"/><text x=\"{}\" y=\"{}\">{}</text>", w - r - 200.0, ly - 4.0, w - r - 184.0, ly, esc(&ser.label));
        }
        s.push_str("</svg>\n");
        s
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

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
