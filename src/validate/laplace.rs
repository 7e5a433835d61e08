//! The Laplace study: a static drop's pressure jump is the one number linear theory fixes exactly
//! (`sigma / R`), so it is the first check that the surface force has the right size.

use super::{AT_REST, Row, StudyOutput, ValidateOptions, drop_case, quiet};
use crate::plot::{self, Series};
use crate::run::{equivalent_radius, run};
use std::fmt::Write as _;
use std::time::Instant;

/// A static drop's run: its centre pressure and radius, and what the run cost.
pub struct StaticJump {
    /// Mean pressure within `R/2` of the centroid over the last third of the run.
    pub pressure: f64,
    /// The equivalent radius of the drop's area (volume in 3D).
    pub radius: f64,
    /// Particles.
    pub particles: usize,
    pub summary: crate::run::RunSummary,
}

/// Runs the static drop `case` to its end and measures its jump ([`StaticJump`]).
pub fn static_jump<const D: usize>(
    case: &crate::case::Case<D>,
    dir: &std::path::Path,
) -> std::io::Result<StaticJump> {
    let end = case.end_time;
    let (mut samples, mut radius, mut particles) = (Vec::new(), 0.0, 0);
    let summary = run(case, &quiet(dir), |sim, _| {
        radius = equivalent_radius(sim);
        particles = sim.particles.len();
        if sim.time > 2.0 * end / 3.0 {
            samples.push(sim.center_pressure(0.5 * radius));
        }
    })
    .map_err(std::io::Error::other)?;
    Ok(StaticJump {
        pressure: samples.iter().sum::<f64>() / samples.len().max(1) as f64,
        radius,
        particles,
        summary,
    })
}

/// Laplace: the steady pressure jump of static drops of several radii against `sigma / R`, with
/// `R` from the drop's area; the pressure is the mean within `R/2` of the centroid over the last
/// third of the run.
pub fn laplace(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let dx = 6.25e-5;
    let ratios: &[f64] = if opts.quick {
        &[10.0, 15.0, 20.0]
    } else {
        &[10.0, 15.0, 20.0, 30.0, 40.0]
    };
    let end = 3.0e-4;
    let mut out = StudyOutput::default();
    let mut series = Vec::new();
    let _ = writeln!(
        out.report,
        "## Laplace pressure jump\n\nStatic circular drops, rho = 1000, mu = 0.3, sigma = 0.05, dx = {dx:e} m, run to t = {end:e} s; pressure averaged over t > {:.1e} s.\n\n| model | R/dx | R (m) | simulated (Pa) | sigma/R (Pa) | error | run time (s) |\n| --- | --- | --- | --- | --- | --- | --- |",
        2.0 * end / 3.0
    );
    for (label, model, direction) in AT_REST {
        let mut pts = Vec::new();
        for &ratio in ratios {
            let r = ratio * dx;
            let shape = format!("{{ kind = \"circle\", center = [0.0, 0.0], radius = {r:e} }}");
            let mut case = drop_case(model, &shape, dx, end, 0.3);
            case.force_direction = direction;
            let start = Instant::now();
            let jump = static_jump(&case, &opts.out_dir.join("runs"))?;
            out.cost.add_run(&jump.summary);
            let (p, radius) = (jump.pressure, jump.radius);
            let row = Row {
                study: "laplace".into(),
                model: label.into(),
                case: "static_drop".into(),
                resolution: ratio,
                quantity: "pressure_jump".into(),
                simulated: p,
                analytic: case.sigma / radius,
            };
            let _ = writeln!(
                out.report,
                "| {label} | {ratio} | {radius:.4e} | {p:.3} | {:.3} | {:.1}% | {:.1} |",
                row.analytic,
                100.0 * row.rel_error(),
                start.elapsed().as_secs_f64()
            );
            pts.push((1.0 / radius, p));
            out.rows.push(row);
        }
        series.push(Series {
            name: label.to_string(),
            points: pts,
            markers: true,
        });
    }
    let analytic: Vec<(f64, f64)> = series[0]
        .points
        .iter()
        .map(|(k, _)| (*k, 0.05 * k))
        .collect();
    series.push(Series {
        name: "sigma / R".into(),
        points: analytic,
        markers: true,
    });
    let fig = opts.out_dir.join("laplace.png");
    plot::lines(
        &fig,
        "Laplace pressure jump (Fig. 9)",
        "1/R (1/m)",
        "pressure jump (Pa)",
        &series,
        false,
        false,
    )
    .map_err(std::io::Error::other)?;
    out.figures.push(fig);
    out.report.push('\n');
    Ok(out)
}
