//! The paper's test cases as functions that run the solver and return compared numbers, figures
//! and a report (`meniscus validate`).

use crate::Vector;
use crate::case::{self, Case};
use crate::interface::{ReconstructionParams, reconstruct};
use crate::plot::{self, Scene, Series};
use crate::run::{RunOptions, equivalent_radius, run};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One compared number of `summary.csv`.
#[derive(Clone, Debug)]
pub struct Row {
    pub study: String,
    pub model: String,
    pub case: String,
    /// `R / dx`.
    pub resolution: f64,
    pub quantity: String,
    pub simulated: f64,
    /// The analytic value (NaN where there is none, e.g. spurious currents, ideally zero).
    pub analytic: f64,
}

impl Row {
    /// `|simulated - analytic| / |analytic|` (NaN without an analytic value).
    pub fn rel_error(&self) -> f64 {
        if self.analytic == 0.0 {
            return f64::NAN;
        }
        (self.simulated - self.analytic).abs() / self.analytic.abs()
    }
}

/// What a study produced.
#[derive(Default)]
pub struct StudyOutput {
    pub rows: Vec<Row>,
    /// Markdown for the report.
    pub report: String,
    /// Figures written.
    pub figures: Vec<PathBuf>,
}

/// Options of the studies.
#[derive(Clone, Debug)]
pub struct ValidateOptions {
    pub out_dir: PathBuf,
    /// Reduced resolution, for a run of minutes.
    pub quick: bool,
}

const MODELS: [&str; 2] = ["rbf", "morris"];

fn drop_case(model: &str, shape: &str, dx: f64, end: f64, viscosity: f64) -> Case<2> {
    let text = format!(
        r#"
dimension = 2
[fluid]
density = 1000.0
viscosity = {viscosity:e}
surface_tension = 0.05
[particles]
spacing = {dx:e}
shape = {shape}
[surface_tension]
model = "{model}"
[time]
end = {end:e}
"#
    );
    case::parse(&text)
        .and_then(|c| c.validate::<2>("validate"))
        .expect("the validation cases are valid")
}

fn quiet(dir: &Path) -> RunOptions {
    RunOptions {
        out_dir: dir.to_path_buf(),
        quiet: true,
        frames: false,
    }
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
    for model in MODELS {
        let mut pts = Vec::new();
        for &ratio in ratios {
            let r = ratio * dx;
            let shape = format!("{{ kind = \"circle\", center = [0.0, 0.0], radius = {r:e} }}");
            let case = drop_case(model, &shape, dx, end, 0.3);
            let (mut samples, mut radius) = (Vec::new(), 0.0);
            let start = Instant::now();
            run(&case, &quiet(&opts.out_dir.join("runs")), |sim, _| {
                radius = equivalent_radius(sim);
                if sim.time > 2.0 * end / 3.0 {
                    samples.push(sim.center_pressure(0.5 * radius));
                }
            })
            .map_err(std::io::Error::other)?;
            let p = samples.iter().sum::<f64>() / samples.len().max(1) as f64;
            let row = Row {
                study: "laplace".into(),
                model: model.into(),
                case: "static_drop".into(),
                resolution: ratio,
                quantity: "pressure_jump".into(),
                simulated: p,
                analytic: case.sigma / radius,
            };
            let _ = writeln!(
                out.report,
                "| {model} | {ratio} | {radius:.4e} | {p:.3} | {:.3} | {:.1}% | {:.1} |",
                row.analytic,
                100.0 * row.rel_error(),
                start.elapsed().as_secs_f64()
            );
            pts.push((1.0 / radius, p));
            out.rows.push(row);
        }
        series.push(Series {
            name: model.to_string(),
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
        run(&case, &quiet(&opts.out_dir.join("runs")), |sim, _| {
            last = (sim.particles.max_speed(), sim.particles.kinetic_energy());
            hist.push((sim.time, last.0 / (case.sigma / case.viscosity)));
        })
        .map_err(std::io::Error::other)?;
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
        run(&case, &quiet(&opts.out_dir.join("runs")), |sim, _| {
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
                    let mut pts = pl.points.clone();
                    if pl.closed && !pts.is_empty() {
                        pts.push(pts[0]);
                    }
                    scene.curves.push((pts, k));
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

/// Writes `summary.csv` (header `study,model,case,resolution,quantity,simulated,analytic,rel_error`).
pub fn write_summary(path: &Path, rows: &[Row]) -> std::io::Result<()> {
    let mut s = String::from("study,model,case,resolution,quantity,simulated,analytic,rel_error\n");
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{:e},{:e},{:e}",
            r.study,
            r.model,
            r.case,
            r.resolution,
            r.quantity,
            r.simulated,
            r.analytic,
            r.rel_error()
        );
    }
    std::fs::write(path, s)
}
