//! Figures (`pdamp::io::plot`): SVG and PNG are written by pdamp itself, and a series is drawn
//! only to the resolution of the pixels. Catches: PNG that needs an external program, and the
//! failure seen on a 196.83-s run, an attractor drawn as one SVG polyline of millions of points
//! that no renderer would read.

use pdamp::io::plot::{save_panels, Figure};

/// A long chaotic-looking trajectory: a Lissajous curve of incommensurate frequencies.
fn long_curve(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|k| {
            let t = k as f64 * 1e-3;
            ((1.0 * t).sin(), (2f64.sqrt() * t).sin())
        })
        .collect()
}

#[test]
fn two_million_points_draw_into_a_small_svg_and_a_png() {
    let fig = Figure::new("attractor", "z(t)", "z(t + τ)")
        .with_size(400.0, 400.0)
        .line("trajectory", long_curve(2_000_000))
        .scatter("section", long_curve(200_000));
    let svg = fig.svg().unwrap();
    assert!(svg.len() < 8_000_000, "SVG of {} bytes", svg.len());
    let dir = std::env::temp_dir().join(format!("pdamp-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("attractor.svg");
    save_panels(&[fig], 1, &path, true).unwrap();
    let png = std::fs::read(dir.join("attractor.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn log_axes_and_a_right_axis_draw() {
    let pts: Vec<(f64, f64)> = (1..50)
        .map(|k| (k as f64 * 1e-7, 1e-3 / k as f64))
        .collect();
    let fig = Figure::new("error against δt", "δt (s)", "error")
        .log_log()
        .line("variant", pts.clone())
        .note(pts[0].0, pts[0].1, "1×")
        .right_diamonds("cost", "s", vec![(2e-7, 3.0), (4e-7, 1.5)]);
    let svg = fig.svg().unwrap();
    assert!(svg.contains("error against δt") && svg.contains("1×"));
}

#[test]
fn an_unknown_extension_is_refused_with_its_name() {
    let fig = Figure::new("t", "x", "y").line("a", vec![(0.0, 0.0), (1.0, 1.0)]);
    let e = fig.save(std::path::Path::new("figure.jpeg")).unwrap_err();
    assert!(
        matches!(&e, pdamp::io::plot::PlotError::Extension { got, .. } if got == "jpeg"),
        "{e:?}"
    );
    let e = e.to_string();
    assert!(
        e.contains("figure.jpeg") && e.contains(".svg or .png"),
        "{e}"
    );
}
