//! The oscillating-drop study (paper Section V-B): its period against sigma is the paper's test
//! of the surface force in motion. The runs' specification and trace are shared with the
//! time-step study, the mode-2 runs and the tests.

use super::fit::{PeriodFit, fit_damped_sine, log_log_slope};
use super::mode2::mode2_stiffness;
use super::modes::{ReleasedDrop, mode_moment, released_drop, released_run};
use super::report::{fmt_or, pct};
use super::theory::{damped_period, mode_damped_period, oscillation_gamma, oscillation_omega};
use super::timestep::{TIMESTEP_SIGMA, TIMESTEP_U0, capillary_time};
use super::{MODELS, Row, StudyOutput, ValidateOptions, quiet};
use crate::case::{self, Case};
use crate::plot::{self, Series};
use crate::run::run;
use crate::sph::ViscousForm;
use crate::surface_tension::ForceDirection;
use crate::viscosity::ViscositySolver;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// Radius of the paper's oscillating drop, m.
pub const OSC_RADIUS: f64 = 4.8e-3;
/// Density of the paper's oscillating drop, kg/m^3.
pub const OSC_DENSITY: f64 = 1000.0;
/// `r0` of the initial field. The paper prints `r0 = 5/3e-4 m` beside `R = 4.8e-3 m`; the field's
/// radial velocity on the drop's edge is `U0 (R/r0) exp(-R/r0) cos 2 theta` (pure mode 2 for any
/// `r0`), which with the printed value is `3e-13 U0`: nothing would move. We read it as the same
/// digits one decade up, `r0 = 5/3e-3 m = R / 2.88`, whose edge velocity is `0.161 U0 cos 2 theta`.
pub const OSC_R0: f64 = 5.0e-3 / 3.0;
/// Viscosity of the linear-theory runs, Pa s: `gamma / omega <= 0.133` from sigma = 0.0125 up.
pub const OSC_VISCOSITY: f64 = 0.02;
/// The surface-tension coefficients of the period study, N/m (a factor 16).
pub const OSC_SIGMAS: [f64; 5] = [0.0125, 0.025, 0.05, 0.1, 0.2];
/// A damped-sine fit whose RMS residual exceeds this fraction of its amplitude gives no period
/// (the rbf runs fit to 6-29%; Morris runs swamped by spurious currents to 287% and more).
pub const MAX_FIT_RESIDUAL: f64 = 0.5;
/// A run whose mode-2 deformation exceeds this fraction of `R` has left linear theory (the drop
/// broke up or the surface row scattered); its period is not reported.
pub const MAX_LINEAR_AMPLITUDE: f64 = 0.3;
/// `U0` at sigma = 0.05 of the linear-theory runs; scaled with `sqrt(sigma)` so that the
/// amplitude `~ U0 / omega` is the same fraction of `R` (about 3%) at every sigma.
pub const OSC_U0_REF: f64 = 0.05;

/// One oscillating-drop run.
#[derive(Clone, Debug)]
pub struct OscillationSpec {
    /// `"rbf"`, `"morris"` or `"none"`.
    pub model: String,
    pub sigma: f64,
    pub viscosity: f64,
    pub u0: f64,
    pub r0: f64,
    pub radius: f64,
    /// `R / dx`.
    pub resolution: f64,
    pub end: f64,
    /// A fixed step (else the solver's limits).
    pub fixed_dt: Option<f64>,
    /// The capillary coefficient of the step's limit (`time.capillary`; `None` for the default;
    /// no effect with `fixed_dt`).
    pub capillary: Option<f64>,
    /// The surface force's interval in capillary limits (`time.force_interval`; `None`: every
    /// step).
    pub force_interval: Option<f64>,
    /// Particle shifting (see [`oscillation`]).
    pub shifting: bool,
    /// The discrete viscous term.
    pub viscous_form: ViscousForm,
    /// Its time integration.
    pub viscosity_solver: ViscositySolver,
    /// The `rbf` model's fit, `(surface_tension.solver, surface_tension.eta)`; `None` for the
    /// default.
    pub fit: Option<(&'static str, f64)>,
    /// Which way the `rbf` force points.
    pub force_direction: ForceDirection,
}

impl OscillationSpec {
    /// The linear-theory run of `model` at `sigma` and `R/dx = resolution`, to `periods` analytic
    /// damped periods.
    pub fn linear(model: &str, sigma: f64, resolution: f64, periods: f64) -> Self {
        Self {
            model: model.into(),
            sigma,
            viscosity: OSC_VISCOSITY,
            u0: OSC_U0_REF * (sigma / 0.05).sqrt(),
            r0: OSC_R0,
            radius: OSC_RADIUS,
            resolution,
            end: periods * damped_period(sigma, OSC_VISCOSITY, OSC_DENSITY, OSC_RADIUS),
            fixed_dt: None,
            capillary: None,
            force_interval: None,
            shifting: true,
            viscous_form: ViscousForm::Morris,
            viscosity_solver: ViscositySolver::default(),
            fit: None,
            force_direction: ForceDirection::Fit,
        }
    }

    /// The [`timestep`] study's run of `model` at `R/dx = resolution` with the fixed step `c`
    /// capillary limits: sigma = 0.05, mu = 0.02, U0 = 0.1, to two capillary times
    /// `sqrt(rho R^3 / sigma)` of the drop.
    ///
    /// [`timestep`]: super::timestep::timestep
    pub fn timestep(model: &str, resolution: f64, c: f64) -> Self {
        let sigma = TIMESTEP_SIGMA;
        let t_cap = capillary_time(OSC_DENSITY, OSC_RADIUS / resolution, sigma);
        Self {
            model: model.into(),
            sigma,
            viscosity: OSC_VISCOSITY,
            u0: TIMESTEP_U0,
            r0: OSC_R0,
            radius: OSC_RADIUS,
            resolution,
            end: 2.0 * (OSC_DENSITY * OSC_RADIUS.powi(3) / sigma).sqrt(),
            fixed_dt: Some(c * t_cap),
            capillary: None,
            force_interval: None,
            shifting: true,
            viscous_form: ViscousForm::Morris,
            viscosity_solver: ViscositySolver::default(),
            fit: None,
            force_direction: ForceDirection::Fit,
        }
    }

    /// The speed at which a run is stopped as blown up: ten capillary speeds
    /// `sqrt(sigma / (rho R))`, or five `U0` if larger (the field's peak speed is `U0 / e`).
    pub fn max_speed(&self) -> f64 {
        (10.0 * (self.sigma / (OSC_DENSITY * self.radius)).sqrt()).max(5.0 * self.u0.abs())
    }

    /// Particle spacing.
    pub fn spacing(&self) -> f64 {
        self.radius / self.resolution
    }

    /// The case.
    pub fn case(&self) -> Case<2> {
        let dx = self.spacing();
        let mut fixed = match (self.fixed_dt, self.capillary) {
            (Some(dt), _) => format!("fixed_dt = {dt:e}\n"),
            (None, Some(c)) => format!("capillary = {c:e}\n"),
            (None, None) => String::new(),
        };
        if let Some(c) = self.force_interval {
            fixed += &format!("force_interval = {c:e}\n");
        }
        let text = format!(
            r#"
dimension = 2
[fluid]
density = {rho:e}
viscosity = {mu:e}
surface_tension = {sigma:e}
[particles]
spacing = {dx:e}
shape = {{ kind = "circle", center = [0.0, 0.0], radius = {r:e} }}
[initial_velocity]
kind = "oscillation"
u0 = {u0:e}
r0 = {r0:e}
[surface_tension]
model = "{model}"
{extra}
[time]
end = {end:e}
{fixed}[numerics]
shifting = {shifting}
max_speed = {vmax:e}
viscous_form = "{form}"
viscosity_solver = "{solver}"

[output]
vtk = false
"#,
            rho = OSC_DENSITY,
            mu = self.viscosity,
            sigma = self.sigma,
            r = self.radius,
            u0 = self.u0,
            r0 = self.r0,
            model = self.model,
            extra = match self.fit {
                Some((solver, eta)) => format!("solver = \"{solver}\"\neta = {eta}"),
                None => String::new(),
            },
            end = self.end,
            shifting = self.shifting,
            vmax = self.max_speed(),
            form = match self.viscous_form {
                ViscousForm::Morris => "morris",
                ViscousForm::Monaghan => "monaghan",
                ViscousForm::Newtonian => "newtonian",
            },
            solver = match self.viscosity_solver {
                ViscositySolver::Implicit => "implicit",
                ViscositySolver::Explicit => "explicit",
            },
        );
        let mut case = case::parse(&text)
            .and_then(|c| c.validate::<2>("oscillating_drop"))
            .expect("the oscillation cases are valid");
        case.force_direction = self.force_direction;
        case
    }
}

/// The time series of one oscillating-drop run.
#[derive(Clone, Debug, Default)]
pub struct OscillationTrace {
    pub time: Vec<f64>,
    /// Centre of mass of the upper-right quadrant (`x > cx`, `y > cy`), relative to the drop's
    /// centroid.
    pub quadrant: Vec<(f64, f64)>,
    /// Mode-2 deformation `mean((x - cx)^2 - (y - cy)^2) / R^2`, equal to `a / R` for an edge
    /// `r = R + a cos 2 theta` (to first order in `a`).
    pub deformation: Vec<f64>,
    pub kinetic_energy: Vec<f64>,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
    pub steps: usize,
    pub wall_seconds: f64,
}

impl OscillationTrace {
    /// Largest `|deformation|`: the amplitude `a / R`.
    pub fn amplitude(&self) -> f64 {
        self.deformation.iter().fold(0.0, |m, d| m.max(d.abs()))
    }

    /// Largest kinetic energy over its initial value.
    pub fn peak_kinetic_energy_ratio(&self) -> f64 {
        let k0 = self.kinetic_energy.first().copied().unwrap_or(0.0);
        let peak = self.kinetic_energy.iter().cloned().fold(0.0, f64::max);
        if k0 > 0.0 { peak / k0 } else { f64::INFINITY }
    }

    /// The damped-sine fit of the quadrant's `x` centre of mass.
    pub fn period_fit(&self) -> Option<PeriodFit> {
        let x: Vec<f64> = self.quadrant.iter().map(|q| q.0).collect();
        fit_damped_sine(&self.time, &x)
    }
}

/// Runs one oscillating drop; a run that goes unstable is returned with its `error` set.
pub fn run_oscillation(spec: &OscillationSpec, dir: &Path) -> std::io::Result<OscillationTrace> {
    let case = spec.case();
    let mut tr = OscillationTrace::default();
    let r2 = spec.radius * spec.radius;
    let start = Instant::now();
    let result = run(&case, &quiet(dir), |sim, _| {
        let p = &sim.particles;
        let c = p.centroid();
        let (mut qx, mut qy, mut nq) = (0.0, 0.0, 0usize);
        for x in &p.pos {
            let (dx, dy) = (x[0] - c[0], x[1] - c[1]);
            if dx > 0.0 && dy > 0.0 {
                qx += dx;
                qy += dy;
                nq += 1;
            }
        }
        let nq = nq.max(1) as f64;
        tr.time.push(sim.time);
        tr.quadrant.push((qx / nq, qy / nq));
        tr.deformation.push(mode_moment(p, 2) / r2);
        tr.kinetic_energy.push(p.kinetic_energy());
        tr.steps = sim.step_count;
    });
    tr.wall_seconds = start.elapsed().as_secs_f64();
    match result {
        Ok(_) => {}
        Err(crate::run::RunError::Sim { error, .. }) => tr.error = Some(error.to_string()),
        Err(crate::run::RunError::Io(e)) => return Err(e),
        // The study's runs neither resume nor stop.
        Err(e) => return Err(std::io::Error::other(e.to_string())),
    }
    Ok(tr)
}

/// Oscillating drop (paper Section V-B): the quadrant's centre of mass against time (Fig. 10), the
/// period against sigma for both models (Fig. 11) with the fitted exponent, and the paper's own
/// parameters. `R/dx = 20` (10 with `--quick`), steps from the solver's limits.
pub fn oscillation(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let ratio = if opts.quick { 10.0 } else { 20.0 };
    let periods = 2.25;
    let mut out = StudyOutput::default();
    let dir = opts.out_dir.join("runs");
    let (rho, r) = (OSC_DENSITY, OSC_RADIUS);
    let g = oscillation_gamma(OSC_VISCOSITY, rho, r);
    let _ = writeln!(
        out.report,
        "## Oscillating drop\n\nCircular drop R = {r:e} m, rho = {rho}, R/dx = {ratio}, given the divergence-free mode-2 field (DESIGN.md) with r0 = 5/3e-3 m = R/{:.2}. The paper prints r0 = 5/3e-4 m; with it the radial velocity on the edge, U0 (R/r0) exp(-R/r0) cos 2 theta, is 3e-13 U0, so we read the exponent as a slip: r0 = 5/3e-3 m keeps the paper's digits and gives an edge velocity 0.161 U0 cos 2 theta, a pure mode 2. Linear-theory runs: mu = {OSC_VISCOSITY} Pa s (gamma = 4 nu/R^2 = {g:.3} 1/s), U0 = {OSC_U0_REF} sqrt(sigma/0.05) m/s so that the amplitude ~ U0/omega is the same fraction of R at every sigma; run to {periods} analytic periods; time step from the solver's limits (cfl 0.25, capillary 0.25); particle shifting on (without it the outer particle row compresses to C_sph > 0.98 within 0.01-0.05 s and the RBF reconstruction finds no interface). Period: least-squares damped sine `c + A exp(-g t) sin(w t + phi)` fitted to the quadrant's x centre of mass over the whole run; the zero-crossing period is given beside it. Amplitude: max |mean((x-cx)^2 - (y-cy)^2)| / R^2, which is a/R for an edge r = R + a cos 2 theta.\n",
        r / OSC_R0
    );
    let _ = writeln!(
        out.report,
        "| model | sigma (N/m) | gamma/omega | U0 (m/s) | amplitude a/R | period fit (s) | zero-crossing period (s) | analytic 2pi/sqrt(w^2-g^2) (s) | error | fitted damping (1/s) | steps | run time (s) | note |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    let mut t_series = Vec::new();
    let mut quad_series = Vec::new();
    let mut csv =
        String::from("run,model,sigma,time,x_quadrant,y_quadrant,deformation,kinetic_energy\n");
    let mut exponents = Vec::new();
    for model in MODELS {
        let mut pts = Vec::new();
        for &sigma in &OSC_SIGMAS {
            let spec = OscillationSpec::linear(model, sigma, ratio, periods);
            let tr = run_oscillation(&spec, &dir)?;
            out.cost.add(
                tr.steps,
                tr.time.last().copied().unwrap_or(0.0),
                tr.wall_seconds,
            );
            let lost = tr.amplitude() > MAX_LINEAR_AMPLITUDE;
            let raw_fit = if tr.error.is_none() && !lost {
                tr.period_fit()
            } else {
                None
            };
            let duration = tr.time.last().copied().unwrap_or(0.0);
            let fit =
                raw_fit.filter(|f| f.relative_residual <= MAX_FIT_RESIDUAL && f.period < duration);
            let analytic = damped_period(sigma, spec.viscosity, rho, r);
            let simulated = fit.map(|f| f.period).unwrap_or(f64::NAN);
            let row = Row {
                study: "oscillation".into(),
                model: model.into(),
                case: format!("linear_sigma_{sigma}"),
                resolution: ratio,
                quantity: "period".into(),
                simulated,
                analytic,
            };
            let note = match (&tr.error, &fit) {
                (Some(e), _) => format!("stopped: {e}"),
                (None, None) if lost => format!(
                    "lost the mode: deformation {:.2} R, not a linear oscillation",
                    tr.amplitude()
                ),
                (None, None) => match raw_fit {
                    Some(f) => format!(
                        "no period: the damped sine fits badly (period {:.3e} s over a {duration:.3e} s run, residual {:.0}% of A)",
                        f.period,
                        100.0 * f.relative_residual
                    ),
                    None => "fewer than 3 zero crossings".into(),
                },
                (None, Some(f)) => format!("fit residual {:.0}% of A", 100.0 * f.relative_residual),
            };
            eprintln!(
                "  oscillation {model} sigma {sigma}: period {simulated:.5e} s vs {analytic:.5e} s ({}), a/R {:.3}, {:.0} s",
                pct(row.rel_error()),
                tr.amplitude(),
                tr.wall_seconds
            );
            let _ = writeln!(
                out.report,
                "| {model} | {sigma} | {:.3} | {:.4} | {:.4} | {} | {} | {analytic:.4e} | {} | {} | {} | {:.0} | {note} |",
                g / oscillation_omega(sigma, rho, r),
                spec.u0,
                tr.amplitude(),
                fmt_or(simulated, 4),
                fmt_or(fit.map(|f| f.crossing_period).unwrap_or(f64::NAN), 4),
                pct(row.rel_error()),
                fmt_or(fit.map(|f| f.damping).unwrap_or(f64::NAN), 3),
                tr.steps,
                tr.wall_seconds
            );
            out.rows.push(row);
            out.rows.push(Row {
                study: "oscillation".into(),
                model: model.into(),
                case: format!("linear_sigma_{sigma}"),
                resolution: ratio,
                quantity: "amplitude_over_radius".into(),
                simulated: tr.amplitude(),
                analytic: f64::NAN,
            });
            pts.push((sigma, simulated));
            let name = format!("{model}_sigma_{sigma}");
            push_trace_csv(&mut csv, &name, model, sigma, &tr);
            if sigma == 0.05 {
                for (axis, k) in [("x", 0), ("y", 1)] {
                    quad_series.push(Series {
                        name: format!("{model} {axis}"),
                        points: tr
                            .time
                            .iter()
                            .zip(&tr.quadrant)
                            .map(|(t, q)| (*t, [q.0, q.1][k] / r))
                            .collect(),
                        markers: false,
                    });
                }
            }
        }
        let slope = log_log_slope(&pts);
        exponents.push((model, slope, pts.iter().filter(|p| p.1.is_finite()).count()));
        out.rows.push(Row {
            study: "oscillation".into(),
            model: model.into(),
            case: "linear".into(),
            resolution: ratio,
            quantity: "period_exponent".into(),
            simulated: slope,
            analytic: -0.5,
        });
        t_series.push(Series {
            name: format!("{model} (simulated)"),
            points: pts,
            markers: true,
        });
    }
    let analytic_pts: Vec<(f64, f64)> = OSC_SIGMAS
        .iter()
        .map(|&s| (s, damped_period(s, OSC_VISCOSITY, rho, r)))
        .collect();
    let analytic_slope = log_log_slope(&analytic_pts);
    t_series.push(Series {
        name: "analytic (damped)".into(),
        points: analytic_pts,
        markers: true,
    });
    let _ = writeln!(
        out.report,
        "\nExponent of T against sigma (least squares of ln T on ln sigma, over the runs that gave a period); the damped analytic periods themselves give {analytic_slope:.4} (the inviscid law -0.5):\n\n| model | exponent | vs -0.5 | periods used |\n| --- | --- | --- | --- |"
    );
    for (model, slope, used) in &exponents {
        let _ = writeln!(
            out.report,
            "| {model} | {} | {} | {used} of {} |",
            if slope.is_finite() {
                format!("{slope:.4}")
            } else {
                "-".into()
            },
            if slope.is_finite() {
                format!("{:+.4}", slope + 0.5)
            } else {
                "-".into()
            },
            OSC_SIGMAS.len()
        );
    }

    // The mode-2 stiffness of the force balance, from one step each.
    let _ = writeln!(
        out.report,
        "\nMode-2 stiffness `(omega_num / omega)^2` of the discrete force balance: one step from rest of the drop strained into the mode-2 shape, eps = 0.01 (`validate::mode2_stiffness`); 1 is linear theory, 1.1 makes the period 5% short.\n\n| model | R/dx | stiffness | vs 1 |\n| --- | --- | --- | --- |"
    );
    for model in MODELS {
        for res in [10.0, 20.0, 30.0] {
            let k = mode2_stiffness(model, res, 0.01).unwrap_or(f64::NAN);
            let _ = writeln!(
                out.report,
                "| {model} | {res} | {} | {} |",
                fmt_or(k, 4),
                if k.is_finite() {
                    format!("{:+.1}%", 100.0 * (k - 1.0))
                } else {
                    "-".into()
                }
            );
            out.rows.push(Row {
                study: "oscillation".into(),
                model: model.into(),
                case: "mode2_one_step".into(),
                resolution: res,
                quantity: "mode2_stiffness".into(),
                simulated: k,
                analytic: 1.0,
            });
        }
    }

    // The released drop: the period with no other mode and no fit.
    let eps = 0.03;
    let _ = writeln!(
        out.report,
        "\nReleased drop: strained to `x (1 + {eps})`, `y (1 - {eps})` and released from rest (`validate::released_drop`); the half period is the time between the first two zero crossings of the deformation, against `pi / sqrt(omega^2 - gamma^2)`.\n\n| model | sigma (N/m) | half period (s) | analytic (s) | error | a/R at release | most negative a/R | steps | run time (s) |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for model in MODELS {
        for &sigma in &OSC_SIGMAS {
            let analytic = 0.5 * damped_period(sigma, OSC_VISCOSITY, rho, r);
            let (sim_half, line) =
                released_cells(released_drop(model, sigma, ratio, eps), analytic);
            let _ = writeln!(out.report, "| {model} | {sigma} | {line} |");
            out.rows.push(Row {
                study: "oscillation".into(),
                model: model.into(),
                case: format!("released_sigma_{sigma}"),
                resolution: ratio,
                quantity: "half_period".into(),
                simulated: sim_half,
                analytic,
            });
        }
    }

    // Higher modes: the force on lobes, not only on the conic mode 2.
    let sigma = 0.2;
    let _ = writeln!(
        out.report,
        "\nHigher modes: the lattice deformed to `r = R (1 + {eps} cos(n theta))` by the potential-flow displacement and released from rest (`validate::released_mode`), sigma = {sigma}; the half period between the first two zero crossings of `mean Re((z - c)^n) / R^n` against `pi / sqrt(omega_n^2 - gamma_n^2)`, `omega_n^2 = n (n^2 - 1) sigma / (rho R^3)`, `gamma_n = 2 n (n - 1) nu / R^2`.\n\n| model | n | half period (s) | analytic (s) | error | a/R at release | most negative a/R | steps | run time (s) |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    // The default fit beside the paper's smoothing RBF with light smoothing (rho = 1e2 in dx
    // units, partition of unity), which follows the lobes that the conic hierarchy smooths away.
    type Fit = Option<(&'static str, f64)>;
    let variants: [(&str, &str, Fit); 3] = [
        ("rbf", "rbf", None),
        ("rbf", "rbf local rho 1e2", Some(("local", 0.99))),
        ("morris", "morris", None),
    ];
    for (model, label, fit) in variants {
        for n in [3u32, 4] {
            let analytic = 0.5 * mode_damped_period(n, sigma, OSC_VISCOSITY, rho, r);
            let mut spec = OscillationSpec::linear(model, sigma, ratio, 1.0);
            spec.fit = fit;
            let (sim_half, line) = released_cells(released_run(spec, n, eps), analytic);
            eprintln!("  mode {n} {label}: half period {sim_half:.4e} s vs {analytic:.4e} s");
            let _ = writeln!(out.report, "| {label} | {n} | {line} |");
            out.rows.push(Row {
                study: "oscillation".into(),
                model: label.replace(' ', "_"),
                case: format!("mode_{n}_sigma_{sigma}"),
                resolution: ratio,
                quantity: "half_period".into(),
                simulated: sim_half,
                analytic,
            });
        }
    }

    // The paper's own parameters.
    let sigma = 0.05;
    let mu = 0.1;
    let mut spec = OscillationSpec::linear("rbf", sigma, ratio, periods);
    spec.viscosity = mu;
    spec.u0 = 0.6;
    spec.end = periods * damped_period(sigma, mu, rho, r);
    let tr = run_oscillation(&spec, &dir)?;
    out.cost.add(
        tr.steps,
        tr.time.last().copied().unwrap_or(0.0),
        tr.wall_seconds,
    );
    let fit = if tr.error.is_none() {
        tr.period_fit()
    } else {
        None
    };
    let analytic = damped_period(sigma, mu, rho, r);
    let row = Row {
        study: "oscillation".into(),
        model: "rbf".into(),
        case: "paper_parameters".into(),
        resolution: ratio,
        quantity: "period".into(),
        simulated: fit.map(|f| f.period).unwrap_or(f64::NAN),
        analytic,
    };
    eprintln!(
        "  oscillation paper parameters rbf: period {:.5e} s vs {analytic:.5e} s, a/R {:.3}, {:.0} s",
        row.simulated,
        tr.amplitude(),
        tr.wall_seconds
    );
    let _ = writeln!(
        out.report,
        "\nPaper parameters (rbf): mu = {mu}, U0 = 0.6 m/s, sigma = {sigma}, r0 = 5/3e-3 m, gamma/omega = {:.3}; amplitude a/R = {:.3} (far from linear), period {} s (zero crossings {} s) against the linear damped {analytic:.4e} s ({}), fitted damping {} 1/s against gamma = {:.3} 1/s; {} steps, {:.0} s{}.\n",
        oscillation_gamma(mu, rho, r) / oscillation_omega(sigma, rho, r),
        tr.amplitude(),
        fmt_or(row.simulated, 4),
        fmt_or(fit.map(|f| f.crossing_period).unwrap_or(f64::NAN), 4),
        pct(row.rel_error()),
        fmt_or(fit.map(|f| f.damping).unwrap_or(f64::NAN), 3),
        oscillation_gamma(mu, rho, r),
        tr.steps,
        tr.wall_seconds,
        match &tr.error {
            Some(e) => format!("; stopped: {e}"),
            None => String::new(),
        }
    );
    out.rows.push(row);
    push_trace_csv(&mut csv, "paper_parameters", "rbf", sigma, &tr);
    let paper_series = vec![
        Series {
            name: "x".into(),
            points: tr
                .time
                .iter()
                .zip(&tr.quadrant)
                .map(|(t, q)| (*t, q.0 / r))
                .collect(),
            markers: false,
        },
        Series {
            name: "y".into(),
            points: tr
                .time
                .iter()
                .zip(&tr.quadrant)
                .map(|(t, q)| (*t, q.1 / r))
                .collect(),
            markers: false,
        },
    ];

    let csv_path = opts.out_dir.join("oscillation_quadrant.csv");
    std::fs::write(&csv_path, csv)?;
    let figs = [
        (
            "oscillation_quadrant_paper.png",
            "upper-right quadrant centre of mass, paper parameters, rbf (Fig. 10)",
            "centre of mass / R",
            paper_series,
            false,
        ),
        (
            "oscillation_quadrant.png",
            "upper-right quadrant centre of mass, sigma = 0.05, mu = 0.02",
            "centre of mass / R",
            quad_series,
            false,
        ),
        (
            "oscillation_period.png",
            "oscillation period against sigma (Fig. 11)",
            "period (s)",
            t_series,
            true,
        ),
    ];
    for (file, title, ylabel, series, log) in figs {
        let fig = opts.out_dir.join(file);
        let xlabel = if log { "sigma (N/m)" } else { "t (s)" };
        if series.iter().any(|s| !s.points.is_empty()) {
            plot::lines(&fig, title, xlabel, ylabel, &series, log, log)
                .map_err(std::io::Error::other)?;
            out.figures.push(fig);
        }
    }
    let _ = writeln!(
        out.report,
        "Time series of every run (every step): `oscillation_quadrant.csv`.\n"
    );
    Ok(out)
}

/// The simulated half period of a released run and its table cells after the first column(s):
/// half period, analytic, error, a/R at release, most negative a/R, steps, run time.
fn released_cells(result: Result<ReleasedDrop, String>, analytic: f64) -> (f64, String) {
    match result {
        Ok(rd) => (
            rd.half_period,
            format!(
                "{} | {:.4e} | {} | {:.4} | {:.4} | {} | {:.0}",
                fmt_or(rd.half_period, 4),
                analytic,
                pct((rd.half_period - analytic) / analytic),
                rd.initial,
                rd.overshoot,
                rd.steps,
                rd.wall_seconds
            ),
        ),
        Err(e) => (
            f64::NAN,
            format!("- | {analytic:.4e} | - | - | - | - | stopped: {e}"),
        ),
    }
}

fn push_trace_csv(csv: &mut String, run: &str, model: &str, sigma: f64, tr: &OscillationTrace) {
    for k in 0..tr.time.len() {
        let _ = writeln!(
            csv,
            "{run},{model},{sigma},{:e},{:e},{:e},{:e},{:e}",
            tr.time[k], tr.quadrant[k].0, tr.quadrant[k].1, tr.deformation[k], tr.kinetic_energy[k]
        );
    }
}
