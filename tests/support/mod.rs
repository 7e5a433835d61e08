//! Helpers of the end-to-end solver tests: a case from text, quiet runs, a fitted slope.

use meniscus::case::{self, Case};
use meniscus::run::RunOptions;

/// A 2D case from case-file text.
pub fn parse(text: &str) -> Case<2> {
    case::parse(text).unwrap().validate::<2>("test").unwrap()
}

/// A run without frames or progress bar, in a temporary folder of its own.
pub fn quiet(name: &str) -> RunOptions {
    RunOptions {
        out_dir: std::env::temp_dir().join(format!("meniscus-test-{name}-{}", std::process::id())),
        quiet: true,
        frames: false,
        ..Default::default()
    }
}

/// Least-squares slope of `y` against `x`.
pub fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// The one-line error of case text that must be refused, as a `D`-dimensional case.
// Only the wall tests use it; each test file compiles this module on its own.
#[allow(dead_code)]
pub fn refused<const D: usize>(text: &str) -> String {
    case::parse(text)
        .and_then(|f| f.validate::<D>("t"))
        .map(|_| ())
        .expect_err("must be refused")
        .to_string()
}
