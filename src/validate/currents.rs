//! The spurious-currents study: a static drop should not move, so whatever speed it gains is error
//! of the discrete surface force, measured against the capillary velocity `sigma / mu`.

use super::{MODELS, Row, StudyOutput, ValidateOptions, drop_case, quiet};
use crate::plot::{self, Series};
use crate::run::run;
use std::fmt::Write as _;

/// Spurious currents: a static drop at R/dx = 20 (10 with `--quick`); max |v| and kinetic energy
/// at the end, with max |v| normalised by the capillary velocity `sigma / mu`.
pub fn currents(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let dx = 6.25e-5;
    let ratio = if opts.quick { 10.0 } else { 20.0 };
    let end = 5.0e-4;
    let mut out = StudyOutput::default();
    let _ = writeln!(
        out.report,
        "## Spurious currents\n\nStatic drop R/dx = {ratio}, mu = 0.3, sigma = 0.05, to t = {end:e} s. Capillary velocity sigma/mu = {:.3} m/s.\n\n| model | max speed (m/s) | max speed / (sigma/mu) | kinetic energy (J/m) |\n| --- | --- | --- | --- |",
        0.05 / 0.3
    );
    let mut series = Vec::new();
    for model in MODELS {
        let shape = format!(
            "{{ kind = \"circle\", center = [0.0, 0.0], radius = {:e} }}",
            ratio * dx
        );
        let case = drop_case(model, &shape, dx, end, 0.3);
        let mut hist = Vec::new();
        let mut last = (0.0, 0.0);
        let summary = run(&case, &quiet(&opts.out_dir.join("runs")), |sim, _| {
            last = (sim.particles.max_speed(), sim.particles.kinetic_energy());
            hist.push((sim.time, last.0 / (case.sigma / case.viscosity)));
        })
        .map_err(std::io::Error::other)?;
        out.cost.add_run(&summary);
        let scale = case.sigma / case.viscosity;
        let _ = writeln!(
            out.report,
            "| {model} | {:.3e} | {:.3e} | {:.3e} |",
            last.0,
            last.0 / scale,
            last.1
        );
        out.rows.push(Row {
            study: "currents".into(),
            model: model.into(),
            case: "static_drop".into(),
            resolution: ratio,
            quantity: "max_speed_over_capillary_velocity".into(),
            simulated: last.0 / scale,
            analytic: 0.0,
        });
        series.push(Series {
            name: model.into(),
            points: hist,
            markers: false,
        });
    }
    let fig = opts.out_dir.join("currents.png");
    plot::lines(
        &fig,
        "Spurious currents, static drop",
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
