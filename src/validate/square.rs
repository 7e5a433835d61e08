//! The square-droplet study: the paper's first case, a square relaxing to a circle, shows the
//! interface and forces the paper's figures show and ends at a Laplace jump it can be held to.

use super::{MODELS, Row, StudyOutput, ValidateOptions, drop_case, quiet};
use crate::Vector;
use crate::interface::{ReconstructionParams, reconstruct};
use crate::plot::{self, Scene, Series};
use crate::run::{equivalent_radius, run};
use std::fmt::Write as _;
use std::time::Instant;

/// Square droplet (paper Section V-A): the interface at four times (Fig. 7), the kinetic energy
/// against time (Fig. 8), the initial forces (Fig. 6), and the final pressure jump.
pub fn square(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let dx: f64 = if opts.quick { 1.25e-4 } else { 6.25e-5 };
    let n_side = (2.1875e-3 / dx).round();
    let side = n_side * dx;
    let end = 2.1e-3;
    let times = [0.0, 7e-4, 1.4e-3, 2.1e-3];
    let mut out = StudyOutput::default();
    let r_final = side / std::f64::consts::PI.sqrt();
    let _ = writeln!(
        out.report,
        "## Square droplet\n\nSide {side:.4e} m ({n_side} particles), rho = 1000, mu = 0.3, sigma = 0.05, to t = {end:e} s. Final radius from the area R = side/sqrt(pi) = {r_final:.4e} m (R/dx = {:.1}).\n\n| model | peak KE (J/m) | final KE / peak | centre pressure at end (Pa) | sigma/R (Pa) | run time (s) |\n| --- | --- | --- | --- | --- | --- |",
        r_final / dx
    );
    let mut ke_series = Vec::new();
    for model in MODELS {
        let shape =
            format!("{{ kind = \"rectangle\", center = [0.0, 0.0], size = [{side:e}, {side:e}] }}");
        let case = drop_case(model, &shape, dx, end, 0.3);
        let mut ke = Vec::new();
        let mut snapshots: Vec<Vec<Vector<2>>> = Vec::new();
        let mut next = 0;
        let mut first_force: Option<(Vec<Vector<2>>, Vec<Vector<2>>)> = None;
        let mut p_end = 0.0;
        let start = Instant::now();
        let summary = run(&case, &quiet(&opts.out_dir.join("runs")), |sim, _| {
            ke.push((sim.time, sim.particles.kinetic_energy()));
            if next < times.len() && sim.time >= times[next] - 1e-12 {
                snapshots.push(sim.particles.pos.clone());
                next += 1;
            }
            if first_force.is_none() && sim.step_count == 1 {
                first_force = Some((
                    sim.particles.pos.clone(),
                    sim.particles.surface_accel.clone(),
                ));
            }
            p_end = sim.center_pressure(0.5 * equivalent_radius(sim));
        })
        .map_err(std::io::Error::other)?;
        out.cost.add_run(&summary);
        let peak = ke.iter().map(|k| k.1).fold(0.0, f64::max);
        let last = ke.last().map(|k| k.1).unwrap_or(0.0);
        let _ = writeln!(
            out.report,
            "| {model} | {peak:.3e} | {:.3e} | {p_end:.2} | {:.2} | {:.1} |",
            last / peak,
            0.05 / r_final,
            start.elapsed().as_secs_f64()
        );
        out.rows.push(Row {
            study: "square".into(),
            model: model.into(),
            case: "square_droplet".into(),
            resolution: r_final / dx,
            quantity: "final_over_peak_kinetic_energy".into(),
            simulated: last / peak,
            analytic: 0.0,
        });
        out.rows.push(Row {
            study: "square".into(),
            model: model.into(),
            case: "square_droplet".into(),
            resolution: r_final / dx,
            quantity: "pressure_jump".into(),
            simulated: p_end,
            analytic: 0.05 / r_final,
        });
        ke_series.push(Series {
            name: model.into(),
            points: ke,
            markers: false,
        });
        // Fig. 7: the reconstructed interface at four times.
        let mut scene = Scene {
            particles: snapshots.last().map(|s| s.as_slice()).unwrap_or(&[]),
            ..Default::default()
        };
        let params = ReconstructionParams::new(dx);
        for (k, pos) in snapshots.iter().enumerate() {
            if let Ok(rec) = reconstruct(pos, &params) {
                for pl in rec.contour(dx / 4.0).polylines {
                    scene.curves.push((pl.drawn_points(), k));
                }
            }
            scene.labels.push(format!("t = {:.1e} s", times[k]));
        }
        let fig = opts.out_dir.join(format!("square_interface_{model}.png"));
        plot::scene(
            &fig,
            &format!("square droplet, {model}: C_rbf = 0.5 (Fig. 7)"),
            &scene,
        )
        .map_err(std::io::Error::other)?;
        out.figures.push(fig);
        // Fig. 6: the initial forces.
        if let Some((pos, acc)) = first_force {
            let amax = acc.iter().map(|a| a.norm()).fold(0.0, f64::max).max(1e-30);
            let scene = Scene {
                particles: &pos,
                arrows: pos
                    .iter()
                    .zip(&acc)
                    .filter(|(_, a)| a.norm() > 0.0)
                    .map(|(x, a)| (*x, a * (3.0 * dx / amax)))
                    .collect(),
                ..Default::default()
            };
            let fig = opts.out_dir.join(format!("square_forces_{model}.png"));
            plot::scene(
                &fig,
                &format!("initial surface-tension forces, {model} (Fig. 6)"),
                &scene,
            )
            .map_err(std::io::Error::other)?;
            out.figures.push(fig);
        }
    }
    let fig = opts.out_dir.join("square_kinetic_energy.png");
    plot::lines(
        &fig,
        "square droplet kinetic energy (Fig. 8)",
        "t (s)",
        "kinetic energy (J/m)",
        &ke_series,
        false,
        false,
    )
    .map_err(std::io::Error::other)?;
    out.figures.push(fig);
    out.report.push('\n');
    Ok(out)
}
