//! The largest stable time step: how far past the capillary limit each surface-tension model can
//! step the oscillating drop, the cost that decides which model is cheaper to run.

use super::oscillation::{
    OSC_DENSITY, OSC_RADIUS, OSC_VISCOSITY, OscillationSpec, run_oscillation,
};
use super::{Row, StudyOutput, ValidateOptions};
use std::fmt::Write as _;

/// The capillary time-step limit with coefficient 1, `sqrt(rho h^3 / (2 pi sigma))`.
pub fn capillary_time(rho: f64, h: f64, sigma: f64) -> f64 {
    (rho * h.powi(3) / (2.0 * std::f64::consts::PI * sigma)).sqrt()
}

/// sigma of the [`timestep`] study.
pub const TIMESTEP_SIGMA: f64 = 0.05;
/// `U0` of the [`timestep`] study.
pub const TIMESTEP_U0: f64 = 0.1;

/// The multiples of the capillary limit that [`timestep`] tries, in order.
pub const TIMESTEP_MULTIPLES: [f64; 11] =
    [0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0];

/// Largest stable time step of each model, as a multiple `c` of the capillary limit: the
/// oscillating drop (sigma = 0.05, mu = 0.02, U0 = 0.1) with `fixed_dt = c t_cap` for two capillary
/// times `sqrt(rho R^3 / sigma)` of the drop. Stable: the run finishes (no instability stop) and
/// the kinetic energy never exceeds twice its initial value (the energy of the drop can only fall).
/// Each model stops at its first unstable `c`.
pub fn timestep(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let ratio = if opts.quick { 10.0 } else { 20.0 };
    let (sigma, mu, u0) = (TIMESTEP_SIGMA, OSC_VISCOSITY, TIMESTEP_U0);
    let t_cap = capillary_time(OSC_DENSITY, OSC_RADIUS / ratio, sigma);
    let end = OscillationSpec::timestep("none", ratio, 1.0).end;
    let dir = opts.out_dir.join("runs");
    let mut out = StudyOutput::default();
    let _ = writeln!(
        out.report,
        "## Largest stable time step\n\nOscillating drop R = {OSC_RADIUS:e} m, R/dx = {ratio} (h = dx), sigma = {sigma}, mu = {mu}, U0 = {u0}, r0 = 5/3e-3 m, particle shifting on, `fixed_dt = c t_cap` with t_cap = sqrt(rho h^3/(2 pi sigma)) = {t_cap:.3e} s, run to 2 sqrt(rho R^3/sigma) = {end:.3e} s. Stable: no instability stop and max KE <= 2 KE(0). Each model stops at its first unstable c (`none`: no surface tension, the same field, as a reference).\n\n| model | c | steps | max KE / KE(0) | outcome | run time (s) |\n| --- | --- | --- | --- | --- | --- |"
    );
    let mut summary = Vec::new();
    for model in ["rbf", "morris", "none"] {
        let mut best = f64::NAN;
        let mut first_bad = f64::NAN;
        for &c in &TIMESTEP_MULTIPLES {
            let tr = run_oscillation(&OscillationSpec::timestep(model, ratio, c), &dir)?;
            out.cost.add(
                tr.steps,
                tr.time.last().copied().unwrap_or(0.0),
                tr.wall_seconds,
            );
            let ke = tr.peak_kinetic_energy_ratio();
            let stable = tr.error.is_none() && ke <= 2.0;
            let outcome = match &tr.error {
                Some(e) => format!("unstable: {e}"),
                None if !stable => "unstable: kinetic energy grew".into(),
                None => "stable".into(),
            };
            eprintln!(
                "  timestep {model} c = {c}: {outcome} (KE/KE0 {ke:.2}, {:.0} s)",
                tr.wall_seconds
            );
            let _ = writeln!(
                out.report,
                "| {model} | {c} | {} | {ke:.3} | {outcome} | {:.1} |",
                tr.steps, tr.wall_seconds
            );
            if stable {
                best = c;
            } else {
                first_bad = c;
                break;
            }
        }
        summary.push((model, best, first_bad));
        out.rows.push(Row {
            study: "timestep".into(),
            model: model.into(),
            case: "oscillating_drop".into(),
            resolution: ratio,
            quantity: "max_stable_dt_over_capillary".into(),
            simulated: best,
            analytic: f64::NAN,
        });
    }
    let _ = writeln!(
        out.report,
        "\n| model | largest stable c | first unstable c |\n| --- | --- | --- |"
    );
    for (model, best, bad) in summary {
        let _ = writeln!(
            out.report,
            "| {model} | {} | {} |",
            if best.is_finite() {
                format!("{best}")
            } else {
                "none of the list".into()
            },
            if bad.is_finite() {
                format!("{bad}")
            } else {
                "none up to 16".into()
            },
        );
    }
    out.report.push('\n');
    Ok(out)
}
