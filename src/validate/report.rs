//! Writing what the studies found, so that `summary.csv` stays readable by any CSV reader and the
//! report's tables show a missing number as `-` rather than `NaN`.

use super::Row;
use std::fmt::Write as _;
use std::path::Path;

/// A CSV field, quoted (RFC 4180) when it holds a comma, a quote or a line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Writes `summary.csv` (header `study,model,case,resolution,quantity,simulated,analytic,rel_error`).
///
/// `resolution` is written with `{}`, which gives a whole `R/dx` as an integer (`20`) and the
/// square droplet's fractional one in full; the numbers with `{:e}`, which reads back to the same
/// `f64`, with `NaN` and `inf` as pandas reads them.
pub fn write_summary(path: &Path, rows: &[Row]) -> std::io::Result<()> {
    let mut s = String::from("study,model,case,resolution,quantity,simulated,analytic,rel_error\n");
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{:e},{:e},{:e}",
            csv_field(&r.study),
            csv_field(&r.model),
            csv_field(&r.case),
            r.resolution,
            csv_field(&r.quantity),
            r.simulated,
            r.analytic,
            r.rel_error()
        );
    }
    std::fs::write(path, s)
}

pub(super) fn fmt_or(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$e}")
    } else {
        "-".into()
    }
}

pub(super) fn pct(v: f64) -> String {
    if v.is_finite() {
        format!("{:.1}%", 100.0 * v)
    } else {
        "-".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// summary.csv stays machine-readable when a label holds a comma (the smoothing study's).
    #[test]
    fn summary_quotes_fields_with_commas() {
        let dir = std::env::temp_dir().join(format!("meniscus-summary-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("summary.csv");
        let row = Row {
            study: "smoothing".into(),
            model: "global, trade-off".into(),
            case: "lobed_drop".into(),
            resolution: 25.0,
            quantity: "curvature_rms_over_mean".into(),
            simulated: 0.11,
            analytic: 0.0,
        };
        write_summary(&path, &[row]).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        let line = text.lines().nth(1).unwrap();
        assert!(
            line.starts_with("smoothing,\"global, trade-off\",lobed_drop,25,"),
            "{line}"
        );
        assert_eq!(csv_field("a\"b"), "\"a\"\"b\"");
    }

    /// A whole `R/dx` is a plain integer, a fractional one and the numbers read back exactly, and
    /// a missing value is `NaN`.
    #[test]
    fn summary_numbers_read_back() {
        let dir = std::env::temp_dir().join(format!("meniscus-numbers-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("summary.csv");
        let row = |resolution: f64, simulated: f64, analytic: f64| Row {
            study: "s".into(),
            model: "m".into(),
            case: "c".into(),
            resolution,
            quantity: "q".into(),
            simulated,
            analytic,
        };
        let rows = [
            row(20.0, 0.1 + 0.2, f64::NAN),
            row(10.155412503859614, 41.76596700640528, f64::INFINITY),
        ];
        write_summary(&path, &rows).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        let fields: Vec<Vec<&str>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect())
            .collect();
        assert_eq!(fields[0][3], "20");
        assert_eq!(fields[0][5].parse::<f64>().unwrap(), 0.1 + 0.2);
        assert_eq!(fields[0][6], "NaN");
        assert_eq!(fields[1][3].parse::<f64>().unwrap(), 10.155412503859614);
        assert_eq!(fields[1][5].parse::<f64>().unwrap(), 41.76596700640528);
        assert_eq!(fields[1][6], "inf");
    }
}
