//! The 3D studies: a sphere's Laplace jump, its l = 2 oscillation released from rest against
//! Lamb's period, and a cube relaxing to a sphere (Akinci et al. 2013's test), each with both
//! models on the same runs.

use super::fit::log_log_slope;
use super::laplace::static_jump;
use super::modes::{ReleasedDrop, run_to_second_crossing};
use super::oscillation::{OSC_DENSITY, OSC_RADIUS, OSC_SIGMAS, OSC_VISCOSITY};
use super::report::{fmt_or, pct};
use super::theory::{sphere_mode_damped_period, sphere_mode_gamma, sphere_mode_omega};
use super::{Row, StudyOutput, ValidateOptions, quiet};
use crate::Vector;
use crate::case::{self, Case};
use crate::particles::Particles;
use crate::plot::{self, Series};
use crate::run::{equivalent_radius, run};
use crate::surface_tension::ForceDirection;
use std::fmt::Write as _;
use std::time::Instant;

/// One 3D run of the paper's fluid (rho = 1000) filling `shape` (a case file's inline table).
#[derive(Clone, Debug)]
pub struct SphereRun {
    /// `"rbf"`, `"morris"` or `"none"`.
    pub model: String,
    /// `surface_tension.chi`: `"auto"` or `"interface"`.
    pub chi: String,
    pub sigma: f64,
    pub viscosity: f64,
    pub spacing: f64,
    pub shape: String,
    pub end: f64,
    /// Particle shifting (on for the moving drops, as in the 2D oscillation study).
    pub shifting: bool,
    /// Which way the `rbf` force points.
    pub force_direction: ForceDirection,
}

impl SphereRun {
    /// A ball of radius `radius` at the origin.
    pub fn ball(model: &str, sigma: f64, viscosity: f64, radius: f64, spacing: f64) -> Self {
        Self {
            model: model.into(),
            chi: "auto".into(),
            sigma,
            viscosity,
            spacing,
            shape: format!(
                "{{ kind = \"circle\", center = [0.0, 0.0, 0.0], radius = {radius:e} }}"
            ),
            end: 0.0,
            shifting: false,
            force_direction: ForceDirection::Fit,
        }
    }

    /// The speed at which a run is stopped as blown up: ten capillary speeds
    /// `sqrt(sigma / (rho L))` of the shape's spacing-scaled size `L = 10 dx`.
    pub fn max_speed(&self) -> f64 {
        10.0 * (self.sigma / (OSC_DENSITY * 10.0 * self.spacing)).sqrt()
    }

    /// The case.
    pub fn case(&self) -> Case<3> {
        let text = format!(
            r#"
dimension = 3
[fluid]
density = {rho:e}
viscosity = {mu:e}
surface_tension = {sigma:e}
[particles]
spacing = {dx:e}
shape = {shape}
[surface_tension]
model = "{model}"
chi = "{chi}"
[time]
end = {end:e}
[numerics]
shifting = {shifting}
max_speed = {vmax:e}
[output]
vtk = false
"#,
            rho = OSC_DENSITY,
            mu = self.viscosity,
            sigma = self.sigma,
            dx = self.spacing,
            shape = self.shape,
            model = self.model,
            chi = self.chi,
            end = self.end,
            shifting = self.shifting,
            vmax = self.max_speed(),
        );
        let mut case = case::parse(&text)
            .and_then(|c| c.validate::<3>("sphere"))
            .expect("the sphere cases are valid");
        case.force_direction = self.force_direction;
        case
    }
}

/// `mean((z - cz)^2 - ((x - cx)^2 + (y - cy)^2) / 2)` over the particles about their centroid:
/// `(3/5) eps R^2` for a ball whose edge is `r = R (1 + eps P2(cos theta))`.
pub fn p2_moment(p: &Particles<3>) -> f64 {
    let c = p.centroid();
    p.pos
        .iter()
        .map(|x| {
            let d = x - c;
            d[2] * d[2] - 0.5 * (d[0] * d[0] + d[1] * d[1])
        })
        .sum::<f64>()
        / p.len().max(1) as f64
}

/// Strains the particles by the incompressible, irrotational displacement
/// `eps grad(r^2 P2(cos theta)) / 2 = eps (-x/2, -y/2, z)` about the origin, which moves a
/// sphere's edge at `R` to `R (1 + eps P2(cos theta))` and keeps the volume to second order.
pub fn deform_into_p2(p: &mut Particles<3>, eps: f64) {
    for x in p.pos.iter_mut() {
        *x = Vector::<3>::new(
            x[0] * (1.0 - 0.5 * eps),
            x[1] * (1.0 - 0.5 * eps),
            x[2] * (1.0 + eps),
        );
    }
}

/// A sphere of `R = 4.8e-3` m (the 2D study's drop), `mu = 0.02`, shifting on, strained into the
/// l = 2 shape ([`deform_into_p2`]) and released from rest, run to the second zero crossing of
/// its deformation [`p2_moment`] (less the lattice's own). The time between the crossings is
/// Lamb's half period `pi / sqrt(omega^2 - gamma^2)`, `omega^2 = 8 sigma / (rho R^3)`,
/// `gamma = 5 nu / R^2`. `Err` when the run stops.
pub fn released_sphere(
    model: &str,
    sigma: f64,
    resolution: f64,
    eps: f64,
) -> Result<ReleasedDrop, String> {
    released_sphere_along(model, ForceDirection::Fit, sigma, resolution, eps)
}

/// [`released_sphere`] with the `rbf` force along `direction`.
pub fn released_sphere_along(
    model: &str,
    direction: ForceDirection,
    sigma: f64,
    resolution: f64,
    eps: f64,
) -> Result<ReleasedDrop, String> {
    let r = OSC_RADIUS;
    let mut spec = SphereRun::ball(model, sigma, OSC_VISCOSITY, r, r / resolution);
    spec.shifting = true;
    spec.force_direction = direction;
    let half = 0.5 * sphere_mode_damped_period(2, sigma, OSC_VISCOSITY, OSC_DENSITY, r);
    if !half.is_finite() {
        return Err(format!("l = 2 is overdamped at sigma = {sigma}"));
    }
    spec.end = 4.0 * half;
    let mut sim = spec.case().build();
    let base = p2_moment(&sim.particles);
    deform_into_p2(&mut sim.particles, eps);
    let deformation = |p: &Particles<3>| (p2_moment(p) - base) / (0.6 * r * r);
    run_to_second_crossing(&mut sim, deformation, 2, half, spec.end)
}

/// The 3D Laplace study's runs, `(label, model, chi, direction)`: each model at `chi = "auto"`,
/// and `rbf` also with Eq. 5's `chi` and with its force along the colour's gradient.
const RUNS: [(&str, &str, &str, ForceDirection); 4] = [
    ("rbf", "rbf", "auto", ForceDirection::Fit),
    ("morris", "morris", "auto", ForceDirection::Fit),
    ("rbf", "rbf", "interface", ForceDirection::Fit),
    ("rbf_colour", "rbf", "auto", ForceDirection::Colour),
];

/// The Laplace jump of static spheres against `2 sigma / R`, `R` from the drop's volume; the
/// pressure is the mean within `R/2` of the centroid over the last third of the run.
pub fn laplace_3d(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let dx = 1.0e-4;
    let ratios: &[f64] = if opts.quick {
        &[6.0, 10.0, 15.0]
    } else {
        &[6.0, 10.0, 15.0, 20.0]
    };
    let (sigma, mu, end) = (0.05, 0.3, 3.0e-4);
    let mut out = StudyOutput::default();
    let mut series = Vec::new();
    let _ = writeln!(
        out.report,
        "## Laplace pressure jump of a sphere (3D)\n\nStatic lattice spheres, rho = 1000, mu = {mu}, sigma = {sigma}, dx = {dx:e} m, run to t = {end:e} s; pressure averaged within R/2 of the centroid over t > {:.1e} s; R from the drop's volume. `chi = \"auto\"` is 2 in 3D; `\"interface\"` is Eq. 5's, from the reconstructed surface's area.\n\n| model | chi | R/dx | particles | simulated (Pa) | 2 sigma/R (Pa) | error | steps | run time (s) |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        2.0 * end / 3.0
    );
    for (label, model, chi, direction) in RUNS {
        let mut pts = Vec::new();
        for &ratio in ratios {
            let mut spec = SphereRun::ball(model, sigma, mu, ratio * dx, dx);
            spec.chi = chi.into();
            spec.force_direction = direction;
            spec.end = end;
            let case = spec.case();
            let start = Instant::now();
            let jump = static_jump(&case, &opts.out_dir.join("runs"))?;
            out.cost.add_run(&jump.summary);
            let (p, radius, n, summary) =
                (jump.pressure, jump.radius, jump.particles, jump.summary);
            let row = Row {
                study: "laplace_3d".into(),
                model: label.into(),
                case: format!("static_sphere_chi_{chi}"),
                resolution: ratio,
                quantity: "pressure_jump".into(),
                simulated: p,
                analytic: 2.0 * sigma / radius,
            };
            let secs = start.elapsed().as_secs_f64();
            eprintln!(
                "  laplace_3d {label} chi {chi} R/dx {ratio}: {p:.2} Pa vs {:.2} ({}), {secs:.0} s",
                row.analytic,
                pct(row.rel_error())
            );
            let _ = writeln!(
                out.report,
                "| {label} | {chi} | {ratio} | {n} | {p:.2} | {:.2} | {} | {} | {secs:.1} |",
                row.analytic,
                pct(row.rel_error()),
                summary.steps
            );
            pts.push((1.0 / radius, p));
            out.rows.push(row);
        }
        series.push(Series {
            name: format!("{label}, chi {chi}"),
            points: pts,
            markers: true,
        });
    }
    let analytic: Vec<(f64, f64)> = series[0]
        .points
        .iter()
        .map(|(k, _)| (*k, 2.0 * sigma * k))
        .collect();
    series.push(Series {
        name: "2 sigma / R".into(),
        points: analytic,
        markers: true,
    });
    let fig = opts.out_dir.join("laplace_3d.png");
    plot::lines(
        &fig,
        "Laplace pressure jump of a sphere",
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

/// The l = 2 oscillation of a sphere released from rest ([`released_sphere`], eps = 0.03) at the
/// 2D study's five sigma values, R/dx = 12 (8 with `--quick`): the half period against Lamb's,
/// and the exponent of the period against sigma.
pub fn oscillation_3d(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let ratio = if opts.quick { 8.0 } else { 12.0 };
    let eps = 0.03;
    let (rho, r) = (OSC_DENSITY, OSC_RADIUS);
    let mut out = StudyOutput::default();
    let _ = writeln!(
        out.report,
        "## Oscillation of a sphere, l = 2 (3D)\n\nLattice sphere R = {r:e} m, R/dx = {ratio}, rho = {rho}, mu = {OSC_VISCOSITY} Pa s (gamma = 5 nu/R^2 = {:.3} 1/s), shifting on, strained to r = R (1 + {eps} P2(cos theta)) and released from rest; half period between the first two zero crossings of the deformation, against Lamb's pi / sqrt(omega^2 - gamma^2), omega^2 = 8 sigma / (rho R^3).\n\n| model | sigma (N/m) | gamma/omega | half period (s) | analytic (s) | error | overshoot / initial | steps | run time (s) | note |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        sphere_mode_gamma(2, OSC_VISCOSITY, rho, r)
    );
    let mut series = Vec::new();
    let mut exponents = Vec::new();
    for model in ["rbf", "morris"] {
        let mut pts = Vec::new();
        for &sigma in &OSC_SIGMAS {
            let analytic = 0.5 * sphere_mode_damped_period(2, sigma, OSC_VISCOSITY, rho, r);
            let gw =
                sphere_mode_gamma(2, OSC_VISCOSITY, rho, r) / sphere_mode_omega(2, sigma, rho, r);
            let (simulated, row_text) = match released_sphere(model, sigma, ratio, eps) {
                Ok(d) => {
                    out.cost.add(d.steps, d.time, d.wall_seconds);
                    let note = if d.half_period.is_finite() {
                        String::new()
                    } else {
                        "fewer than two zero crossings".into()
                    };
                    (
                        d.half_period,
                        format!(
                            "{} | {analytic:.4e} | {} | {:.2} | {} | {:.0} | {note}",
                            fmt_or(d.half_period, 4),
                            pct((d.half_period - analytic) / analytic),
                            d.overshoot / d.initial,
                            d.steps,
                            d.wall_seconds
                        ),
                    )
                }
                Err(e) => (
                    f64::NAN,
                    format!("– | {analytic:.4e} | – | – | – | – | stopped: {e}"),
                ),
            };
            eprintln!("  oscillation_3d {model} sigma {sigma}: {row_text}");
            let _ = writeln!(out.report, "| {model} | {sigma} | {gw:.3} | {row_text} |");
            out.rows.push(Row {
                study: "oscillation_3d".into(),
                model: model.into(),
                case: format!("released_sphere_sigma_{sigma}"),
                resolution: ratio,
                quantity: "half_period".into(),
                simulated,
                analytic,
            });
            pts.push((sigma, simulated));
        }
        let slope = log_log_slope(&pts);
        exponents.push((model, slope));
        out.rows.push(Row {
            study: "oscillation_3d".into(),
            model: model.into(),
            case: "released_sphere".into(),
            resolution: ratio,
            quantity: "period_exponent".into(),
            simulated: slope,
            analytic: -0.5,
        });
        series.push(Series {
            name: format!("{model} (simulated)"),
            points: pts,
            markers: true,
        });
    }
    let analytic_pts: Vec<(f64, f64)> = OSC_SIGMAS
        .iter()
        .map(|&s| {
            (
                s,
                0.5 * sphere_mode_damped_period(2, s, OSC_VISCOSITY, rho, r),
            )
        })
        .collect();
    let analytic_slope = log_log_slope(&analytic_pts);
    series.push(Series {
        name: "Lamb (damped)".into(),
        points: analytic_pts,
        markers: true,
    });
    let _ = writeln!(
        out.report,
        "\nExponent of the half period against sigma (least squares of ln T on ln sigma); Lamb's damped periods give {analytic_slope:.4} (the inviscid law -0.5):\n\n| model | exponent |\n| --- | --- |"
    );
    for (model, slope) in &exponents {
        let _ = writeln!(out.report, "| {model} | {slope:.3} |");
    }
    let fig = opts.out_dir.join("oscillation_3d.png");
    plot::lines(
        &fig,
        "Sphere, l = 2: half period against sigma",
        "sigma (N/m)",
        "half period (s)",
        &series,
        true,
        true,
    )
    .map_err(std::io::Error::other)?;
    out.figures.push(fig);
    out.report.push('\n');
    Ok(out)
}

/// A lattice cube of side `side` relaxing to a sphere under surface tension (Akinci et al. 2013's
/// test), rho = 1000, mu = 0.05, sigma = 0.05, dx = 1e-4 m, to t = 20 ms (three damping times of
/// the final sphere's l = 2 mode): the pressure jump over the last quarter of the run against
/// `2 sigma / R` with `R` from the volume, and the reconstructed surface's area every 2% of the
/// run, which should fall from the cube's toward `4 pi R^2`.
pub fn cube_3d(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let dx = 1.0e-4;
    let cells = if opts.quick { 12.0 } else { 20.0 };
    let side = cells * dx;
    let (sigma, mu, end) = (0.05, 0.05, 2.0e-2);
    let mut out = StudyOutput::default();
    let _ = writeln!(
        out.report,
        "## A cube relaxing to a sphere (3D)\n\nLattice cube of side {cells} dx = {side:e} m, rho = 1000, mu = {mu}, sigma = {sigma}, dx = {dx:e} m, no shifting, run to t = {end:e} s. Jump: mean pressure within R/2 of the centroid over t > {:.1e} s against 2 sigma / R, R from the volume. Area: the reconstructed surface (`Reconstruction::area`) every 2% of the run; its largest rise between two samples is given relative to the area.\n\n| model | particles | jump (Pa) | 2 sigma/R (Pa) | error | area at t = 0 (6 L^2) | final area (4 pi R^2) | largest rise | final kinetic energy / peak | steps | run time (s) |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        0.75 * end
    );
    let mut area_series = Vec::new();
    let mut jump_series = Vec::new();
    for model in ["rbf", "morris"] {
        let spec = SphereRun {
            model: model.into(),
            chi: "auto".into(),
            sigma,
            viscosity: mu,
            spacing: dx,
            shape: format!(
                "{{ kind = \"rectangle\", center = [0.0, 0.0, 0.0], size = [{side:e}, {side:e}, {side:e}] }}"
            ),
            end,
            shifting: false,
            force_direction: ForceDirection::Fit,
        };
        let case = spec.case();
        let (mut samples, mut radius, mut n) = (Vec::new(), 0.0, 0);
        let (mut areas, mut jumps) = (Vec::new(), Vec::new());
        let (mut ke_peak, mut ke_last) = (0.0f64, 0.0);
        let mut next_area = 0.0;
        let start = Instant::now();
        let result = run(&case, &quiet(&opts.out_dir.join("runs")), |sim, _| {
            radius = equivalent_radius(sim);
            n = sim.particles.len();
            let p = sim.center_pressure(0.5 * radius);
            jumps.push((sim.time, p));
            if sim.time > 0.75 * end {
                samples.push(p);
            }
            ke_last = sim.particles.kinetic_energy();
            ke_peak = ke_peak.max(ke_last);
            if sim.time >= next_area {
                next_area += 0.02 * end;
                if let Ok(rec) =
                    crate::interface::reconstruct(&sim.particles.pos, &case.reconstruction)
                {
                    areas.push((sim.time, rec.area()));
                }
            }
        });
        let secs = start.elapsed().as_secs_f64();
        let analytic = 2.0 * sigma / radius;
        let (note, steps) = match &result {
            Ok(s) => {
                out.cost.add_run(s);
                (String::new(), s.steps)
            }
            Err(e) => (format!(" (stopped: {e})"), 0),
        };
        let p = if result.is_ok() {
            samples.iter().sum::<f64>() / samples.len().max(1) as f64
        } else {
            f64::NAN
        };
        let rise = areas
            .windows(2)
            .map(|w| (w[1].1 - w[0].1) / w[0].1)
            .fold(f64::NEG_INFINITY, f64::max);
        let (a0, a1) = (
            areas.first().map(|a| a.1).unwrap_or(f64::NAN),
            areas.last().map(|a| a.1).unwrap_or(f64::NAN),
        );
        let sphere_area = 4.0 * std::f64::consts::PI * radius * radius;
        let row = Row {
            study: "cube_3d".into(),
            model: model.into(),
            case: "cube".into(),
            resolution: cells,
            quantity: "pressure_jump".into(),
            simulated: p,
            analytic,
        };
        eprintln!(
            "  cube_3d {model}: jump {p:.2} Pa vs {analytic:.2} ({}), area {a0:.4e} -> {a1:.4e} (sphere {sphere_area:.4e}), largest rise {:+.3}%, {secs:.0} s{note}",
            pct(row.rel_error()),
            100.0 * rise
        );
        let _ = writeln!(
            out.report,
            "| {model} | {n} | {} | {analytic:.2} | {} | {a0:.4e} ({:.4e}) | {a1:.4e} ({sphere_area:.4e}) | {:+.3}% | {:.2e} | {steps} | {secs:.0}{note} |",
            fmt_or(p, 2),
            pct(row.rel_error()),
            6.0 * side * side,
            100.0 * rise,
            ke_last / ke_peak.max(f64::MIN_POSITIVE),
        );
        out.rows.push(row);
        out.rows.push(Row {
            study: "cube_3d".into(),
            model: model.into(),
            case: "cube".into(),
            resolution: cells,
            quantity: "final_area".into(),
            simulated: a1,
            analytic: sphere_area,
        });
        out.rows.push(Row {
            study: "cube_3d".into(),
            model: model.into(),
            case: "cube".into(),
            resolution: cells,
            quantity: "largest_area_rise".into(),
            simulated: rise,
            analytic: f64::NAN,
        });
        area_series.push(Series {
            name: model.to_string(),
            points: areas.iter().map(|(t, a)| (*t, a / sphere_area)).collect(),
            markers: true,
        });
        jump_series.push(Series {
            name: model.to_string(),
            points: jumps.iter().map(|(t, p)| (*t, p / analytic)).collect(),
            markers: false,
        });
    }
    for (series, name, title, y) in [
        (
            &mut area_series,
            "cube_3d_area.png",
            "Cube to sphere: surface area",
            "area / 4 pi R^2",
        ),
        (
            &mut jump_series,
            "cube_3d_pressure.png",
            "Cube to sphere: centre pressure",
            "pressure / (2 sigma / R)",
        ),
    ] {
        series.push(Series {
            name: "sphere".into(),
            points: vec![(0.0, 1.0), (end, 1.0)],
            markers: false,
        });
        let fig = opts.out_dir.join(name);
        plot::lines(&fig, title, "t (s)", y, series, false, false)
            .map_err(std::io::Error::other)?;
        out.figures.push(fig);
    }
    out.report.push('\n');
    Ok(out)
}
