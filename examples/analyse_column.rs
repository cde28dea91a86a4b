//! Read one column of a CSV file and run mutual information, false nearest neighbours and
//! Kantz's maximal Lyapunov exponent on it, as TISEAN's `mutual`, `false_nearest` and
//! `lyap_k` would.
//!
//!     cargo run --release --example analyse_column -- FILE.csv [COLUMN]
//!
//! COLUMN is a header name or a 1-based index (default 1). Try it on a Lorenz series:
//! `pdamp generate lorenz -n 20000 --dt 0.01 -o lorenz.csv`, then `... lorenz.csv x`.

use pdamp::analysis::fnn::{false_nearest, FnnParams};
use pdamp::analysis::lyapunov::{fit, kantz_curves, KantzParams};
use pdamp::analysis::mutual::mutual;
use pdamp::io::series::{Column, Table};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .ok_or("usage: analyse_column FILE.csv [COLUMN]")?;
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let table = Table::parse(&text).map_err(|e| format!("{path}: {e}"))?;
    let column = Column::parse(args.get(1).map_or("1", |s| s.as_str()));
    let x = table.column(&column).map_err(|e| format!("{path}: {e}"))?;

    // The delay: the first minimum of the mutual information (16 boxes, as TISEAN's default).
    let mi = mutual(&x, 16, 100.min(x.len() / 4)).map_err(|e| e.to_string())?;
    let tau = mi.first_minimum.unwrap_or(1);
    println!("mutual information: first minimum at τ = {tau} samples");

    // The embedding dimension: false nearest neighbours up to m = 6.
    let fnn = false_nearest(
        &x,
        &FnnParams {
            max_dim: 6,
            delay: tau,
            theiler: tau,
            ..FnnParams::default()
        },
    )
    .map_err(|e| e.to_string())?;
    let m = fnn.dimension.unwrap_or(3);
    println!("false nearest neighbours: embedding dimension m = {m}");

    // Kantz: S(Δn) at m and m + 1 over TISEAN's default ε range (range/1000 to range/100).
    let curves = kantz_curves(
        &x,
        &KantzParams {
            min_dim: m,
            max_dim: m + 1,
            delay: tau,
            steps: 10 * tau,
            theiler: 2 * tau,
            reference_points: Some(4000),
            ..KantzParams::default()
        },
    )
    .map_err(|e| e.to_string())?;
    let kantz = fit(&curves);
    match kantz.lambda_per_sample {
        Some(l) => println!(
            "Kantz: λ = {l:.5} per sample ({})",
            kantz.verdict.describe()
        ),
        None => println!("Kantz: {} ({})", kantz.verdict.describe(), kantz.reason),
    }
    Ok(())
}
