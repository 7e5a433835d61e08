//! The spurious-currents study: a static drop should not move, so whatever speed it gains is error
//! of the discrete surface force, measured against the capillary velocity `sigma / mu`.

use super::{AT_REST, Row, StudyOutput, ValidateOptions, drop_case, quiet};
use crate::plot::{self, Series};
use crate::run::run;
use std::fmt::Write as _;

/// Spurious currents: static drops at R/dx = 10, 20 and 40 (10 and 20 with `--quick`), both
/// models (`rbf` with the force along the fit's normal and along the colour's gradient), to
/// `t = 2 ms`; the largest particle speed at the end and its mean over the last quarter of the run
/// ("settled"), normalised by the capillary velocity `sigma / mu`.
pub fn currents(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let dx = 6.25e-5;
    let ratios: &[f64] = if opts.quick {
        &[10.0, 20.0]
    } else {
        &[10.0, 20.0, 40.0]
    };
    let end = 2.0e-3;
    let mut out = StudyOutput::default();
    let _ = writeln!(
        out.report,
        "## Spurious currents\n\nStatic drops, dx = {dx:e} m, mu = 0.3, sigma = 0.05, to t = {end:e} s. Capillary velocity sigma/mu = {:.3} m/s. Settled: the mean of the largest speed over the last quarter of the run.\n\n| model | R/dx | max speed at the end (m/s) | settled max speed / (sigma/mu) | kinetic energy at the end (J/m) | steps |\n| --- | --- | --- | --- | --- | --- |",
        0.05 / 0.3
    );
    let mut series = Vec::new();
    for (label, model, direction) in AT_REST {
        for &ratio in ratios {
            let shape = format!(
                "{{ kind = \"circle\", center = [0.0, 0.0], radius = {:e} }}",
                ratio * dx
            );
            let mut case = drop_case(model, &shape, dx, end, 0.3);
            case.force_direction = direction;
            let scale = case.sigma / case.viscosity;
            let mut hist = Vec::new();
            let mut last = (0.0, 0.0);
            let (mut settled, mut count) = (0.0, 0usize);
            let summary = run(&case, &quiet(&opts.out_dir.join("runs")), |sim, _| {
                last = (sim.particles.max_speed(), sim.particles.kinetic_energy());
                hist.push((sim.time, last.0 / scale));
                if sim.time > 0.75 * end {
                    settled += last.0;
                    count += 1;
                }
            })
            .map_err(std::io::Error::other)?;
            out.cost.add_run(&summary);
            let settled = settled / count.max(1) as f64 / scale;
            let _ = writeln!(
                out.report,
                "| {label} | {ratio} | {:.3e} | {settled:.3e} | {:.3e} | {} |",
                last.0, last.1, summary.steps
            );
            out.rows.push(Row {
                study: "currents".into(),
                model: label.into(),
                case: "static_drop".into(),
                resolution: ratio,
                quantity: "max_speed_over_capillary_velocity".into(),
                simulated: settled,
                analytic: 0.0,
            });
            series.push(Series {
                name: format!("{label} R/dx {ratio}"),
                points: hist,
                markers: false,
            });
        }
    }
    let fig = opts.out_dir.join("currents.png");
    plot::lines(
        &fig,
        "Spurious currents, static drops",
        "t (s)",
        "max |v| / (sigma/mu)",
        &series,
        false,
        true,
    )
    .map_err(std::io::Error::other)?;
    out.figures.push(fig);
    out.report.push('\n');
    Ok(out)
}
