//! Invariant: bad input to the analysis — empty file, a non-numeric cell, NaN, a constant
//! series, too few points for m and τ, an unknown column — is a clear error naming what is
//! wrong (line and column for cells), never a panic or a number.
//! Catches: unwraps on parsing, silent skipping of bad lines, division by a zero range.

use pdamp::analysis::{fnn, lyapunov, mutual, spectrum};
use pdamp::io::series::{Column, Table};

#[test]
fn reader_errors_name_line_and_column() {
    assert!(Table::parse("")
        .unwrap_err()
        .to_string()
        .contains("no data"));
    assert!(Table::parse("# only a comment\n").is_err());
    let t = Table::parse("t,z\n0,1\n1,x\n").unwrap();
    let e = t.column(&Column::Name("z".into())).unwrap_err().to_string();
    assert!(
        e.contains("line 3") && e.contains("column 2") && e.contains("`x`"),
        "{e}"
    );
    let e = t.column(&Column::Name("q".into())).unwrap_err().to_string();
    assert!(e.contains("`q`") && e.contains("t, z"), "{e}");
    let t = Table::parse("1 2\n3 nan\n").unwrap();
    let e = t.column(&Column::Index(2)).unwrap_err().to_string();
    assert!(e.contains("line 2") && e.contains("finite"), "{e}");
    let e = t.column(&Column::Index(5)).unwrap_err().to_string();
    assert!(e.contains("column 5"), "{e}");
    assert!(t.column(&Column::Index(0)).is_err());
    // A single unlabelled column, a BOM, CRLF line ends: all read.
    let t = Table::parse("\u{feff}1.5\r\n2.5\r\n").unwrap();
    assert_eq!(t.column(&Column::Index(1)).unwrap(), vec![1.5, 2.5]);
}

#[test]
fn methods_refuse_bad_series() {
    let constant = vec![3.0; 1000];
    assert!(mutual::mutual(&constant, 16, 20)
        .unwrap_err()
        .to_string()
        .contains("constant"));
    assert!(fnn::false_nearest(&constant, &fnn::FnnParams::default())
        .unwrap_err()
        .to_string()
        .contains("constant"));
    assert!(lyapunov::kantz_curves(&constant, &lyapunov::KantzParams::default()).is_err());
    let short: Vec<f64> = (0..20).map(|k| (k as f64).sin()).collect();
    let e = lyapunov::kantz_curves(&short, &lyapunov::KantzParams::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("needs at least"), "{e}");
    assert!(fnn::false_nearest(
        &short,
        &fnn::FnnParams {
            max_dim: 10,
            delay: 3,
            ..Default::default()
        }
    )
    .is_err());
    let with_nan = vec![1.0, 2.0, f64::NAN, 1.0, 0.0, 2.0, 1.0, 3.0, 4.0, 1.0];
    assert!(mutual::mutual(&with_nan, 4, 2)
        .unwrap_err()
        .to_string()
        .contains("not finite"));
    assert!(spectrum::spectrum(&short, 0.0, spectrum::Window::Hann, None, 0.1).is_err());
    assert!(mutual::mutual(&short, 1, 2).is_err());
    assert!(lyapunov::kantz_curves(
        &short,
        &lyapunov::KantzParams {
            min_dim: 1,
            ..Default::default()
        }
    )
    .is_err());
}

/// A delay longer than the series allows for the candidates (N − (M+1)τ < 1) is too short,
/// not a capacity overflow (found by the sweep on a 0.06 s window).
#[test]
fn false_nearest_with_a_long_delay_on_a_short_series_is_too_short() {
    let x: Vec<f64> = (0..49).map(|k| (k as f64 * 0.7).sin()).collect();
    for delay in 1..=12 {
        let p = fnn::FnnParams {
            max_dim: 6,
            delay,
            theiler: delay,
            ..fnn::FnnParams::default()
        };
        if let Err(e) = fnn::false_nearest(&x, &p) {
            assert!(e.to_string().contains("needs at least"), "τ = {delay}: {e}");
        }
    }
}
