//! Figures drawn with `plotters`: lines, points, filled bands and areas on linear or
//! logarithmic axes, a second y-axis on the right, panels side by side; SVG and PNG written
//! natively (text from the embedded DejaVu Sans, so no system font or external program).
//! Enough for a person to look at a result; the data go to CSV for real plotting.
//!
//! What keeps a figure legible, whatever the data:
//! - the y-axis leaves room above the data for the legend, which goes in the upper corner
//!   with the fewest data points, inside the axes, on a white box: it covers neither the tick
//!   labels nor the data;
//! - notes at points are dropped where they would overlap an earlier note;
//! - a series is drawn only to the resolution of the pixels ([`decimate`]): a 196.83-s run
//!   draws like a 4-s one, and its SVG stays small.
//!
//! ```
//! use pdamp::io::plot::Figure;
//! let fig = Figure::new("a parabola", "x", "y")
//!     .line("x²", (0..50).map(|k| (k as f64, (k * k) as f64)).collect());
//! let svg = fig.svg().unwrap();
//! assert!(svg.starts_with("<svg") && svg.contains("a parabola"));
//! ```

use crate::io::FileError;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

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
    /// Logarithmic x-axis.
    pub log_x: bool,
    pub series: Vec<Series>,
    /// Text at data points (x, y, text), e.g. the δt of each point of a chart.
    pub notes: Vec<(f64, f64, String)>,
    /// Shaded x-bands (from, to, label, opacity 0–1 of black) drawn behind the data.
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

const COLOURS: [RGBColor; 8] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0x17, 0xbe, 0xcf),
];

/// The font every figure uses, registered once from the embedded DejaVu Sans.
const FONT: &str = "sans-serif";

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The embedded font is a valid TrueType file; failing here is a build defect.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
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

    pub fn with_y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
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

    fn pixels(&self) -> (u32, u32) {
        (self.size.0.round() as u32, self.size.1.round() as u32)
    }

    /// The figure as SVG text.
    pub fn svg(&self) -> Result<String, PlotError> {
        panels_svg(std::slice::from_ref(self), 1)
    }

    /// Write as SVG or PNG, by the extension; any other is refused with a message naming it.
    pub fn save(&self, path: &Path) -> Result<(), PlotError> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("svg") => save_panels(std::slice::from_ref(self), 1, path, false),
            Some("png") => {
                register_font();
                let root = BitMapBackend::new(path, self.pixels()).into_drawing_area();
                draw_panels(&root, std::slice::from_ref(self), 1).map_err(PlotError::Draw)?;
                root.present().map_err(|e| written(path, e))
            }
            other => Err(PlotError::Extension {
                path: path.to_path_buf(),
                got: other.unwrap_or("no extension").to_string(),
            }),
        }
    }

    /// Whether a point can be drawn on these axes (finite, and positive on a log axis).
    fn shown(&self, x: f64, y: f64) -> bool {
        x.is_finite() && y.is_finite() && (!self.log_y || y > 0.0) && (!self.log_x || x > 0.0)
    }

    /// The axis ranges: the data's (padded by 4 %), or the fixed ones.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in self.series.iter().flat_map(|s| s.points.iter()) {
            if self.shown(x, y) {
                (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
            }
        }
        if !x0.is_finite() {
            (x0, x1, y0, y1) = (1.0, 10.0, 1.0, 10.0);
        }
        // 4 % each side; on top, room for the legend as well, so it covers no data.
        let pad = |lo: f64, hi: f64, log: bool, top: f64| -> (f64, f64) {
            let (a, b) = if log {
                (lo.log10(), hi.log10())
            } else {
                (lo, hi)
            };
            let (a, b) = if b > a { (a, b) } else { (a - 0.5, b + 0.5) };
            let (lo, hi) = (a - 0.04 * (b - a), b + (0.04 + top) * (b - a));
            if log {
                (10f64.powf(lo), 10f64.powf(hi))
            } else {
                (lo, hi)
            }
        };
        let x = self.x_range.unwrap_or_else(|| pad(x0, x1, self.log_x, 0.0));
        let y = self
            .y_range
            .unwrap_or_else(|| pad(y0, y1, self.log_y, self.legend_headroom()));
        (x, y)
    }

    /// The legend's height as a fraction of the data's span on the y-axis: its rows (18 px
    /// each, and a margin) against the plot's height, which is the panel's less its caption
    /// and x-axis labels (about 100 px).
    fn legend_headroom(&self) -> f64 {
        let rows = self
            .series
            .iter()
            .chain(&self.right)
            .filter(|s| !s.label.is_empty())
            .count();
        if rows == 0 {
            return 0.0;
        }
        let legend = 18.0 * rows as f64 + 24.0;
        let plot = (self.size.1 - 100.0).max(2.0 * legend);
        legend / (plot - legend)
    }
}

/// Panels side by side (`columns` per row) as one SVG text.
pub fn panels_svg(panels: &[Figure], columns: usize) -> Result<String, PlotError> {
    register_font();
    let mut text = String::new();
    {
        let root =
            SVGBackend::with_string(&mut text, grid_size(panels, columns)).into_drawing_area();
        draw_panels(&root, panels, columns).map_err(PlotError::Draw)?;
        root.present().map_err(|e| PlotError::Draw(e.to_string()))?;
    }
    Ok(text)
}

/// Panels side by side written to `path` (.svg), and to PNG beside it when `png` is set.
pub fn save_panels(
    panels: &[Figure],
    columns: usize,
    path: &Path,
    png: bool,
) -> Result<(), PlotError> {
    let svg = panels_svg(panels, columns)?;
    std::fs::write(path, svg)
        .map_err(|e| PlotError::File(FileError::io("cannot write", path)(e)))?;
    if png {
        let out = path.with_extension("png");
        let root = BitMapBackend::new(&out, grid_size(panels, columns)).into_drawing_area();
        draw_panels(&root, panels, columns).map_err(PlotError::Draw)?;
        root.present().map_err(|e| written(&out, e))?;
    }
    Ok(())
}

/// Why a figure could not be drawn or saved (issue 36, item 3).
#[derive(Clone, Debug, PartialEq)]
pub enum PlotError {
    /// The plotting library refused to draw (its message).
    Draw(String),
    /// The file could not be written.
    File(FileError),
    /// A file name whose extension is neither .svg nor .png.
    Extension {
        path: std::path::PathBuf,
        got: String,
    },
}

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlotError::Draw(m) => write!(f, "{m}"),
            PlotError::File(e) => write!(f, "{e}"),
            PlotError::Extension { path, got } => {
                write!(
                    f,
                    "--plot {}: use .svg or .png (got {got:?})",
                    path.display()
                )
            }
        }
    }
}

impl std::error::Error for PlotError {}

impl From<PlotError> for String {
    fn from(e: PlotError) -> String {
        e.to_string()
    }
}

/// A PNG that plotters could not write to `path`.
fn written(path: &Path, e: impl std::fmt::Display) -> PlotError {
    PlotError::File(FileError::Io {
        action: "cannot write",
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

fn grid_size(panels: &[Figure], columns: usize) -> (u32, u32) {
    let columns = columns.clamp(1, panels.len().max(1));
    let (w, h) = panels.iter().fold((1, 1), |(w, h), p| {
        let (a, b) = p.pixels();
        (w.max(a), h.max(b))
    });
    let rows = panels.len().div_ceil(columns).max(1);
    (w * columns as u32, h * rows as u32)
}

fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[Figure],
    columns: usize,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let columns = columns.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(columns).max(1);
    let areas = root.split_evenly((rows, columns));
    for (p, area) in panels.iter().zip(areas.iter()) {
        draw(area, p)?;
    }
    Ok(())
}

/// One figure on `area`, on each combination of linear and log axes.
fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, fig: &Figure) -> Result<(), String> {
    let ((x0, x1), (y0, y1)) = fig.ranges();
    match (fig.log_x, fig.log_y) {
        (false, false) => draw_on(area, fig, x0..x1, y0..y1),
        (true, false) => draw_on(area, fig, (x0..x1).log_scale(), y0..y1),
        (false, true) => draw_on(area, fig, x0..x1, (y0..y1).log_scale()),
        (true, true) => draw_on(area, fig, (x0..x1).log_scale(), (y0..y1).log_scale()),
    }
}

fn draw_on<DB, X, Y>(area: &DrawingArea<DB, Shift>, fig: &Figure, x: X, y: Y) -> Result<(), String>
where
    DB: DrawingBackend,
    X: AsRangedCoord<Value = f64> + Clone,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let ((x0, x1), (y0, y1)) = fig.ranges();
    let right = !fig.right.is_empty();
    let mut chart = ChartBuilder::on(area)
        .caption(&fig.title, (FONT, 16))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .right_y_label_area_size(if right { 64 } else { 0 })
        .build_cartesian_2d(x.clone(), y)
        .map_err(err)?
        // The right axis is set before the mesh is drawn, so that the left axis' labels are
        // not repeated on the right (without a right axis it is never drawn).
        .set_secondary_coord(x, right_range(fig));
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .x_labels(10)
        .y_labels(10)
        .x_label_formatter(&|v| if fig.log_x { log_tick(*v) } else { tick(*v) })
        .y_label_formatter(&|v| if fig.log_y { log_tick(*v) } else { tick(*v) })
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 13))
        .draw()
        .map_err(err)?;
    for (from, to, label, opacity) in &fig.bands {
        let (a, b) = (from.max(x0), to.min(x1));
        if b > a {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(a, y0), (b, y1)],
                    RGBAColor(0, 0, 0, *opacity).filled(),
                )))
                .map_err(err)?;
            let _ = label; // the bands' meaning is in the caption of the figure that draws them
        }
    }
    let plot_px = chart.plotting_area().dim_in_pixel();
    // Where a data point lands, in pixels (the axes' own mapping, linear or log).
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let axis = |v: f64, log: bool| {
        if log {
            v.max(f64::MIN_POSITIVE).log10()
        } else {
            v
        }
    };
    let (ax0, ax1) = (axis(x0, fig.log_x), axis(x1, fig.log_x));
    let (ay0, ay1) = (axis(y0, fig.log_y), axis(y1, fig.log_y));
    let to_px = |(x, y): (f64, f64)| {
        let fx = (axis(x, fig.log_x) - ax0) / (ax1 - ax0);
        let fy = (axis(y, fig.log_y) - ay0) / (ay1 - ay0);
        (
            xr.start + (fx * (xr.end - xr.start) as f64).round() as i32,
            yr.end - (fy * (yr.end - yr.start) as f64).round() as i32,
        )
    };
    for (k, s) in fig.series.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| fig.shown(p.0, p.1))
            .collect();
        let pts = decimate(&pts, s.style, &to_px);
        let anno = match s.style {
            Style::Line => chart.draw_series(LineSeries::new(pts, c.stroke_width(2))),
            Style::Area => {
                chart.draw_series(std::iter::once(Polygon::new(pts, c.mix(0.3).filled())))
            }
            Style::Points => {
                // Few points are data to be seen one by one; many are a cloud.
                let r = if s.points.len() < 300 { 3 } else { 1 };
                chart.draw_series(pts.into_iter().map(|p| Circle::new(p, r, c.filled())))
            }
            Style::Diamonds => chart.draw_series(
                pts.into_iter()
                    .map(|p| EmptyElement::at(p) + Polygon::new(DIAMOND.to_vec(), c.filled())),
            ),
        }
        .map_err(err)?;
        if !s.label.is_empty() {
            anno.label(s.label.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 3), (x + 14, y + 3)], c.filled()));
        }
    }
    // Notes, skipping any that would overlap one already written (about 6 px per character).
    let mut placed: Vec<(i32, i32, i32, i32)> = Vec::new();
    let mut notes = Vec::new();
    for (x, y, text) in fig.notes.iter().filter(|n| fig.shown(n.0, n.1)) {
        let (px, py) = to_px((*x, *y));
        let bx = (
            px + 5,
            py - 14,
            px + 5 + 6 * text.chars().count() as i32,
            py - 2,
        );
        if placed
            .iter()
            .all(|q| bx.2 < q.0 || q.2 < bx.0 || bx.3 < q.1 || q.3 < bx.1)
        {
            placed.push(bx);
            notes.push((*x, *y, text.clone()));
        }
    }
    chart
        .draw_series(notes.into_iter().map(|(x, y, t)| {
            EmptyElement::at((x, y))
                + Text::new(
                    t,
                    (5, -14),
                    (FONT, 10).into_font().color(&RGBColor(0x44, 0x44, 0x44)),
                )
        }))
        .map_err(err)?;
    let corner = emptiest_corner(fig, &to_px, plot_px, chart.plotting_area().get_base_pixel());
    if right {
        chart
            .configure_secondary_axes()
            .y_desc(&fig.y2_label)
            .y_labels(7)
            .y_label_formatter(&|v| tick(*v))
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 13))
            .draw()
            .map_err(err)?;
        for (k, s) in fig.right.iter().enumerate() {
            let c = COLOURS[(fig.series.len() + k) % COLOURS.len()];
            let pts = s
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite());
            chart
                .draw_secondary_series(
                    pts.map(|p| EmptyElement::at(p) + Polygon::new(DIAMOND.to_vec(), c.filled())),
                )
                .map_err(err)?
                .label(s.label.as_str())
                .legend(move |(x, y)| diamond_px((x + 7, y), c));
        }
    }
    // The secondary series' labels are kept with the primary's: one legend for all.
    legend(&mut chart, corner, err)
}

/// The right axis' range: from 0 (or below) to 8 % above the largest value, and room for
/// the legend as on the left.
fn right_range(fig: &Figure) -> std::ops::Range<f64> {
    let ys = fig
        .right
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|v| v.is_finite());
    let (lo, hi) = ys.fold((0.0f64, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let hi = if hi > lo {
        hi + (0.08 + fig.legend_headroom()) * (hi - lo)
    } else {
        lo + 1.0
    };
    lo..hi
}

fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    corner: SeriesLabelPosition,
    err: impl Fn(DrawingAreaErrorKind<DB::ErrorType>) -> String,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(corner)
        .margin(8)
        .label_font((FONT, 12))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .draw()
        .map_err(err)
}

/// Where the legend covers the least: the corner of the plot whose third holds the fewest
/// drawn points.
fn emptiest_corner(
    fig: &Figure,
    to_px: &impl Fn((f64, f64)) -> (i32, i32),
    (w, h): (u32, u32),
    (bx, by): (i32, i32),
) -> SeriesLabelPosition {
    let (w, h) = (w as i32, h as i32);
    let mut count = [0usize; 4]; // upper right, upper left, lower right, lower left
                                 // A line counts along its segments too (a long segment covers a corner without a vertex).
    let along = fig.series.iter().flat_map(|s| {
        let pts = s.points.iter().copied().filter(|p| fig.shown(p.0, p.1));
        let dense = s.style == Style::Line && s.points.len() < 2000;
        let mut prev: Option<(i32, i32)> = None;
        pts.flat_map(move |p| {
            let q = to_px(p);
            let from = prev.replace(q).filter(|_| dense).unwrap_or(q);
            (1..=16).map(move |k| {
                let f = k as f64 / 16.0;
                let lerp = |a: i32, b: i32| a + ((b - a) as f64 * f).round() as i32;
                (lerp(from.0, q.0), lerp(from.1, q.1))
            })
        })
        .collect::<Vec<_>>()
    });
    for (px, py) in along {
        let (px, py) = (px - bx, py - by);
        let (left, right) = (px < w / 3, px > 2 * w / 3);
        let (top, bottom) = (py < h / 3, py > 2 * h / 3);
        for (k, hit) in [top && right, top && left, bottom && right, bottom && left]
            .into_iter()
            .enumerate()
        {
            count[k] += hit as usize;
        }
    }
    // With the headroom of `legend_headroom` above the data an upper corner is free; only
    // a fixed y-range (no headroom) may need a lower one.
    let corners = if fig.y_range.is_none() { 2 } else { 4 };
    match (0..corners).min_by_key(|&k| count[k]).unwrap_or(0) {
        0 => SeriesLabelPosition::UpperRight,
        1 => SeriesLabelPosition::UpperLeft,
        2 => SeriesLabelPosition::LowerRight,
        _ => SeriesLabelPosition::LowerLeft,
    }
}

/// The points of a series as far as the pixels can show them: a line keeps a point only when
/// it moves to another pixel (and each x-pixel column's extremes, so no spike is lost); points
/// keep one per pixel.
pub fn decimate(
    pts: &[(f64, f64)],
    style: Style,
    to_px: &impl Fn((f64, f64)) -> (i32, i32),
) -> Vec<(f64, f64)> {
    match style {
        Style::Area | Style::Diamonds => pts.to_vec(),
        Style::Line => {
            let mut out: Vec<(f64, f64)> = Vec::with_capacity(pts.len().min(1 << 16));
            let mut last = None;
            for &p in pts {
                let q = to_px(p);
                if last != Some(q) {
                    out.push(p);
                    last = Some(q);
                }
            }
            if let (Some(&end), Some(&kept)) = (pts.last(), out.last()) {
                if end != kept {
                    out.push(end);
                }
            }
            out
        }
        Style::Points => {
            let mut seen = std::collections::HashSet::new();
            pts.iter()
                .copied()
                .filter(|&p| seen.insert(to_px(p)))
                .collect()
        }
    }
}

/// A diamond 5 px each way around its anchor, in pixels relative to it.
const DIAMOND: [(i32, i32); 4] = [(0, -5), (5, 0), (0, 5), (-5, 0)];

fn diamond_px(p: (i32, i32), c: RGBColor) -> Polygon<(i32, i32)> {
    let (x, y) = p;
    Polygon::new(
        vec![(x, y - 5), (x + 5, y), (x, y + 5), (x - 5, y)],
        c.filled(),
    )
}

/// A tick label on a log axis: 1, 2 and 5 times a power of ten are labelled, the ticks
/// between them are left unlabelled (they would run into each other).
fn log_tick(v: f64) -> String {
    // Rounded first, so that 9.99…e-3 and 1e-2 are one tick; each mantissa labelled once.
    let v = {
        let scale = 10f64.powf(v.log10().floor() - 6.0);
        (v / scale).round() * scale
    };
    let mantissa = v / 10f64.powf(v.log10().floor());
    if [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-6) {
        tick(v)
    } else {
        String::new()
    }
}

/// A tick label: plain for ordinary magnitudes, 1e±k where a number would be long.
fn tick(v: f64) -> String {
    // A tick at zero computed as a sum of steps lands at ±1e-17 or so: it is zero.
    if v.abs() < 1e-14 {
        "0".into()
    } else if v.abs() >= 1e4 || v.abs() < 1e-3 {
        let s = format!("{v:.1e}");
        s.replace(".0e", "e")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}
