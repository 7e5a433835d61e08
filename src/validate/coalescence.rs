//! Coalescence: two drops that touch merge into one. The neck between them widens, the merged drop
//! rings down to a circle of the two drops' area, and its pressure settles at Laplace's jump; the
//! reconstruction follows the one interface with its concave neck through the merger.

use super::{MODELS, Row, StudyOutput, ValidateOptions, drops_case, quiet};
use crate::Vector;
use crate::case::Case;
use crate::interface::{ReconstructionParams, reconstruct};
use crate::plot::{self, Scene, Series};
use crate::run::{equivalent_radius, run};
use std::fmt::Write as _;
use std::time::Instant;

/// Viscosity of the coalescence runs, Pa s (the fluid is otherwise [`super::drop_case`]'s: rho = 1000,
/// sigma = 0.05).
pub const COALESCENCE_VISCOSITY: f64 = 0.1;

/// The case of two drops of radius `radius` (m) on lattices of spacing `dx`, touching at the
/// origin (their nearest particles one spacing apart), at rest, run to `end`.
pub fn coalescence_case(model: &str, radius: f64, dx: f64, end: f64) -> Case<2> {
    let drop =
        |x: f64| format!("{{ kind = \"circle\", center = [{x:e}, 0.0], radius = {radius:e} }}");
    drops_case(
        model,
        &[&drop(-radius), &drop(radius)],
        dx,
        end,
        COALESCENCE_VISCOSITY,
    )
}

/// What a coalescence run gives.
#[derive(Clone, Debug, Default)]
pub struct Merger {
    /// `(t, kinetic energy)` per step.
    pub kinetic_energy: Vec<(f64, f64)>,
    /// Mean centre pressure over the last fifth of the run, and `sigma / R` with `R` from the
    /// conserved area.
    pub pressure: f64,
    pub laplace: f64,
    /// Largest centre pressure magnitude over the run.
    pub peak_pressure: f64,
    /// Particle positions at the snapshot times.
    pub snapshots: Vec<(f64, Vec<Vector<2>>)>,
    pub steps: usize,
    pub wall_seconds: f64,
}

/// Runs [`coalescence_case`] and records the kinetic energy, the settled pressure jump and the
/// particles at `times`. `Err` when the run stops.
pub fn merge(case: &Case<2>, times: &[f64], dir: &std::path::Path) -> Result<Merger, String> {
    let mut m = Merger::default();
    let (mut sum, mut count) = (0.0, 0usize);
    let mut radius = 0.0;
    let mut next = 0;
    let start = Instant::now();
    let end = case.end_time;
    let summary = run(case, &quiet(dir), |sim, _| {
        m.kinetic_energy
            .push((sim.time, sim.particles.kinetic_energy()));
        radius = equivalent_radius(sim);
        let p = sim.center_pressure(0.5 * radius);
        m.peak_pressure = m.peak_pressure.max(p.abs());
        if sim.time > 0.8 * end {
            sum += p;
            count += 1;
        }
        if next < times.len() && sim.time >= times[next] - 1e-12 {
            m.snapshots.push((sim.time, sim.particles.pos.clone()));
            next += 1;
        }
    })
    .map_err(|e| e.to_string())?;
    m.steps = summary.steps;
    m.pressure = sum / count.max(1) as f64;
    m.laplace = case.sigma / radius;
    m.wall_seconds = start.elapsed().as_secs_f64();
    Ok(m)
}

/// Coalescence: two drops of R/dx = 10 each (8 with `--quick`) touching at rest, both models;
/// the interfaces through the merger, the kinetic energy and the final pressure jump.
pub fn coalescence(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let dx = 6.25e-5;
    let ratio = if opts.quick { 8.0 } else { 10.0 };
    let radius = ratio * dx;
    let end = 1.0e-2;
    let times = [0.0, 1.0e-3, 2.5e-3, 5.0e-3, 1.0e-2];
    let case = coalescence_case("rbf", radius, dx, end);
    let (rho, mu, sigma) = (case.density, case.viscosity, case.sigma);
    let mut out = StudyOutput::default();
    let _ = writeln!(
        out.report,
        "## Coalescence\n\nTwo drops of R = {radius:e} m (R/dx = {ratio}) at rest, touching (nearest particles one spacing apart), rho = {rho}, mu = {mu}, sigma = {sigma}, to t = {end:e} s. The merged drop's radius from the conserved area is sqrt(2) R; its pressure jump is the mean centre pressure over the last fifth of the run.\n\n| model | peak KE (J/m) | final KE / peak | largest centre pressure (Pa) | pressure jump (Pa) | sigma/R (Pa) | error | steps | run time (s) |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    let mut ke_series = Vec::new();
    for model in MODELS {
        let case = coalescence_case(model, radius, dx, end);
        let m = merge(&case, &times, &opts.out_dir.join("runs")).map_err(std::io::Error::other)?;
        out.cost.add(m.steps, end, m.wall_seconds);
        let peak = m.kinetic_energy.iter().map(|k| k.1).fold(0.0, f64::max);
        let last = m.kinetic_energy.last().map(|k| k.1).unwrap_or(0.0);
        let err = (m.pressure - m.laplace) / m.laplace;
        let _ = writeln!(
            out.report,
            "| {model} | {peak:.3e} | {:.2e} | {:.0} | {:.2} | {:.2} | {:+.1}% | {} | {:.0} |",
            last / peak,
            m.peak_pressure,
            m.pressure,
            m.laplace,
            100.0 * err,
            m.steps,
            m.wall_seconds
        );
        for (quantity, simulated, analytic) in [
            ("pressure_jump", m.pressure, m.laplace),
            ("final_over_peak_kinetic_energy", last / peak, 0.0),
        ] {
            out.rows.push(Row {
                study: "coalescence".into(),
                model: model.into(),
                case: "two_drops".into(),
                resolution: ratio,
                quantity: quantity.into(),
                simulated,
                analytic,
            });
        }
        ke_series.push(Series {
            name: model.into(),
            points: m.kinetic_energy.clone(),
            markers: false,
        });
        let mut scene = Scene {
            particles: m.snapshots.last().map(|s| s.1.as_slice()).unwrap_or(&[]),
            ..Default::default()
        };
        let params = ReconstructionParams::new(dx);
        for (k, (t, pos)) in m.snapshots.iter().enumerate() {
            let interfaces = match reconstruct(pos, &params) {
                Ok(rec) => {
                    for pl in rec.contour(dx / 4.0).polylines {
                        scene.curves.push((pl.drawn_points(), k));
                    }
                    rec.interfaces
                }
                Err(_) => 0,
            };
            scene
                .labels
                .push(format!("t = {t:.1e} s ({interfaces} interface)"));
        }
        let fig = opts
            .out_dir
            .join(format!("coalescence_interface_{model}.png"));
        plot::scene(&fig, &format!("coalescence, {model}: C_rbf = 0.5"), &scene)
            .map_err(std::io::Error::other)?;
        out.figures.push(fig);
    }
    let fig = opts.out_dir.join("coalescence_kinetic_energy.png");
    plot::lines(
        &fig,
        "coalescence: kinetic energy",
        "t (s)",
        "kinetic energy (J/m)",
        &ke_series,
        false,
        true,
    )
    .map_err(std::io::Error::other)?;
    out.figures.push(fig);
    out.report.push('\n');
    Ok(out)
}
