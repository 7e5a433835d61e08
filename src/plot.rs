//! PNG pictures: particles with the reconstructed interface, and line plots of time series.

use crate::Vector;
use plotters::prelude::*;
use plotters::style::{FontFamily, register_font};
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

/// Registers the bundled DejaVu Sans (assets/, Bitstream Vera licence) as the "sans-serif" face,
/// so that text renders without system fonts.
fn ensure_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        let _ = register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// Error of a plot, as text.
pub type PlotResult = Result<(), String>;

fn e<E: std::fmt::Debug>(x: E) -> String {
    format!("{x:?}")
}

/// What to draw over a particle picture.
#[derive(Default)]
pub struct Scene<'a> {
    /// Particles, drawn as small blue circles.
    pub particles: &'a [Vector<2>],
    /// RBF data points, drawn as black crosses.
    pub data_points: &'a [Vector<2>],
    /// Interface polylines (closed ones are drawn closed), with a colour index each.
    pub curves: Vec<(Vec<Vector<2>>, usize)>,
    /// Arrows `(start, vector)` in data units, drawn red.
    pub arrows: Vec<(Vector<2>, Vector<2>)>,
    /// Labels of the curves' colours for the legend.
    pub labels: Vec<String>,
}

/// Ten distinct colours, so that a study's series (up to three models at three resolutions)
/// do not repeat one.
const COLORS: [RGBColor; 10] = [
    BLACK,
    RED,
    BLUE,
    MAGENTA,
    RGBColor(0, 140, 0),
    RGBColor(230, 120, 0),
    RGBColor(0, 150, 170),
    RGBColor(140, 80, 20),
    RGBColor(120, 120, 120),
    RGBColor(120, 0, 200),
];

/// Particles, data points, interface curves and arrows, with equal axis scales.
pub fn scene(path: &Path, title: &str, s: &Scene) -> PlotResult {
    ensure_font();
    let mut lo = Vector::<2>::repeat(f64::INFINITY);
    let mut hi = Vector::<2>::repeat(f64::NEG_INFINITY);
    for x in s
        .particles
        .iter()
        .chain(s.data_points)
        .chain(s.curves.iter().flat_map(|c| c.0.iter()))
    {
        lo = lo.inf(x);
        hi = hi.sup(x);
    }
    if !lo.x.is_finite() {
        return Err("nothing to draw".into());
    }
    let span = (hi - lo).max().max(1e-30) * 1.08;
    let c = (lo + hi) * 0.5;
    let root = BitMapBackend::new(path, (900, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FontFamily::SansSerif, 22))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(
            c.x - span / 2.0..c.x + span / 2.0,
            c.y - span / 2.0..c.y + span / 2.0,
        )
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_label_formatter(&|v| format!("{v:.2e}"))
        .y_label_formatter(&|v| format!("{v:.2e}"))
        .draw()
        .map_err(e)?;
    chart
        .draw_series(
            s.particles
                .iter()
                .map(|p| Circle::new((p.x, p.y), 3, BLUE.mix(0.6).stroke_width(1))),
        )
        .map_err(e)?;
    chart
        .draw_series(
            s.data_points
                .iter()
                .map(|p| Cross::new((p.x, p.y), 2, BLACK.stroke_width(1))),
        )
        .map_err(e)?;
    for (pts, color) in &s.curves {
        let col = COLORS[color % COLORS.len()];
        let series = chart
            .draw_series(LineSeries::new(
                pts.iter().map(|p| (p.x, p.y)),
                col.stroke_width(2),
            ))
            .map_err(e)?;
        if let Some(label) = s.labels.get(*color) {
            series
                .label(label.clone())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], col.stroke_width(2)));
        }
    }
    for (start, v) in &s.arrows {
        let end = start + v;
        chart
            .draw_series(std::iter::once(PathElement::new(
                [(start.x, start.y), (end.x, end.y)],
                RED.stroke_width(1),
            )))
            .map_err(e)?;
    }
    if !s.labels.is_empty() {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font((FontFamily::SansSerif, 16))
            .draw()
            .map_err(e)?;
    }
    root.present().map_err(e)
}

/// One named series of `(x, y)` points, drawn as a line (with markers when `markers`).
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub markers: bool,
}

/// A tick label: three significant digits, trailing zeros dropped (`90`, `0.05`, `1.25e-5`), so
/// that the many ticks of a logarithmic axis do not run into each other.
fn compact(v: f64) -> String {
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if v == 0.0 {
        return "0".into();
    }
    let mag = v.abs().log10().floor();
    if (-2.0..4.0).contains(&mag) {
        return trim(format!("{v:.*}", (2.0 - mag).max(0.0) as usize));
    }
    let s = format!("{v:.2e}");
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{e}", trim(m.to_string())),
        None => s,
    }
}

/// A line plot of several series; `log_x`/`log_y` select logarithmic axes.
pub fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_x: bool,
    log_y: bool,
) -> PlotResult {
    ensure_font();
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .collect();
    let finite = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
    let xs: Vec<f64> = all
        .iter()
        .map(|p| p.0)
        .filter(|&v| finite(v, log_x))
        .collect();
    let ys: Vec<f64> = all
        .iter()
        .map(|p| p.1)
        .filter(|&v| finite(v, log_y))
        .collect();
    if xs.is_empty() || ys.is_empty() {
        return Err("no finite data to plot".into());
    }
    let range = |v: &[f64], log: bool| {
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        if log {
            (lo / 1.5, hi * 1.5)
        } else {
            let pad = ((hi - lo) * 0.05).max(1e-30 + hi.abs() * 1e-9);
            (lo - pad, hi + pad)
        }
    };
    let (x0, x1) = range(&xs, log_x);
    let (y0, y1) = range(&ys, log_y);
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let mut b = ChartBuilder::on(&root);
    b.caption(title, (FontFamily::SansSerif, 22))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80);
    macro_rules! draw {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .x_labels(10)
                .y_labels(10)
                .x_label_formatter(&|v| compact(*v))
                .y_label_formatter(&|v| compact(*v))
                .draw()
                .map_err(e)?;
            for (k, s) in series.iter().enumerate() {
                let col = COLORS[(k + 2) % COLORS.len()];
                let pts: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|p| finite(p.0, log_x) && finite(p.1, log_y))
                    .collect();
                chart
                    .draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))
                    .map_err(e)?
                    .label(s.name.clone())
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], col.stroke_width(2))
                    });
                if s.markers {
                    chart
                        .draw_series(pts.iter().map(|p| Cross::new(*p, 5, col.stroke_width(2))))
                        .map_err(e)?;
                }
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font((FontFamily::SansSerif, 16))
                .draw()
                .map_err(e)?;
        }};
    }
    match (log_x, log_y) {
        (false, false) => draw!(b.build_cartesian_2d(x0..x1, y0..y1).map_err(e)?),
        (true, false) => draw!(
            b.build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(e)?
        ),
        (false, true) => draw!(
            b.build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(e)?
        ),
        (true, true) => draw!(
            b.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(e)?
        ),
    }
    root.present().map_err(e)
}

#[cfg(test)]
mod tests {
    use super::compact;

    #[test]
    fn tick_labels_are_short() {
        let labels: Vec<String> = [90.0, 1600.0, 0.05, 0.125, -2.5, 0.0, 1.25e-5, 3.0e5]
            .iter()
            .map(|&v| compact(v))
            .collect();
        assert_eq!(
            labels,
            ["90", "1600", "0.05", "0.125", "-2.5", "0", "1.25e-5", "3e5"]
        );
    }
}
