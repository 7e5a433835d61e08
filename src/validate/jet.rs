//! Rayleigh–Plateau: a liquid column in a box periodic along it, perturbed at one wavenumber,
//! grows into drops when `k R < 1` and oscillates when `k R > 1`. The perturbation's growth rate
//! against Rayleigh's relation is the 3D test of the force on an interface with both signs of
//! curvature (the column's `1/R` around it, the perturbation's along it).
//!
//! `meniscus validate jet` ([`jet`]): the growth rate at `k R` = 0.5, 0.7 and 0.9 and the
//! frequency of the stable column at 1.2, with the rbf force along the fit's normal, along the
//! colour's gradient, and Morris's (`examples/jet_growth.rs` runs one column and prints its
//! modes).

use super::report::pct;
use super::{Row, StudyOutput, ValidateOptions};
use crate::Vector;
use crate::case::{self, Case};
use crate::particles::Particles;
use crate::plot::{self, Series};
use crate::surface_tension::ForceDirection;
use std::fmt::Write as _;

use std::time::Instant;

/// Density of the jet, kg/m^3.
pub const JET_DENSITY: f64 = 1000.0;
/// Surface tension of the jet, N/m.
pub const JET_SIGMA: f64 = 0.05;
/// Viscosity of the jet, Pa s: Ohnesorge number `mu / sqrt(rho sigma R)` 0.01 at R = 8e-4 m.
pub const JET_VISCOSITY: f64 = 0.002;
/// Particle spacing of the jet, m.
pub const JET_SPACING: f64 = 1.0e-4;
/// The perturbation's amplitude at release, a fraction of the radius.
pub const JET_EPS: f64 = 0.05;
/// The growth is fitted while the amplitude is below this fraction of the radius (linear theory).
pub const JET_FIT_LIMIT: f64 = 0.3;

/// The modified Bessel functions `I0(x)` and `I1(x)` by their power series (enough terms for
/// 1e-15 at `x <= 5`).
pub fn bessel_i0_i1(x: f64) -> (f64, f64) {
    let q = 0.25 * x * x;
    let (mut t0, mut t1) = (1.0, 0.5 * x);
    let (mut i0, mut i1) = (t0, t1);
    for k in 1..60 {
        let k = k as f64;
        t0 *= q / (k * k);
        t1 *= q / (k * (k + 1.0));
        i0 += t0;
        i1 += t1;
    }
    (i0, i1)
}

/// Rayleigh's growth rate of an inviscid column, `omega^2 = sigma / (rho R^3) x I1(x)/I0(x)
/// (1 - x^2)`, `x = k R`; negative `omega^2` (returned as it is) for a stable, oscillating
/// column (`x > 1`).
pub fn rayleigh_omega2(x: f64, sigma: f64, rho: f64, radius: f64) -> f64 {
    let (i0, i1) = bessel_i0_i1(x);
    sigma / (rho * radius.powi(3)) * x * i1 / i0 * (1.0 - x * x)
}

/// The growth rate with viscosity, the positive root of `omega^2 + 3 nu k^2 omega =
/// omega_R^2` (Weber's long-wave correction added to Rayleigh's `omega_R`; 0 when stable).
pub fn viscous_growth_rate(x: f64, sigma: f64, mu: f64, rho: f64, radius: f64) -> f64 {
    let w2 = rayleigh_omega2(x, sigma, rho, radius);
    if w2 <= 0.0 {
        return 0.0;
    }
    let b = 3.0 * mu / rho * (x / radius).powi(2);
    0.5 * (-b + (b * b + 4.0 * w2).sqrt())
}

/// The angular frequency of a stable column (`x > 1`) with viscosity: the imaginary part of the
/// roots of `omega^2 + 3 nu k^2 omega = omega_R^2` ([`viscous_growth_rate`]'s relation), 0 when
/// the column is unstable or overdamped.
pub fn viscous_frequency(x: f64, sigma: f64, mu: f64, rho: f64, radius: f64) -> f64 {
    let w2 = rayleigh_omega2(x, sigma, rho, radius);
    let b = 3.0 * mu / rho * (x / radius).powi(2);
    (-w2 - 0.25 * b * b).max(0.0).sqrt()
}

/// One jet: a column of `R = resolution dx` along z in a periodic box one wavelength long,
/// `2 pi R / x` rounded to whole spacings.
#[derive(Clone, Debug)]
pub struct JetSpec {
    pub model: String,
    /// `k R` asked for; the run's is [`JetSpec::wavenumber`] `R`.
    pub x: f64,
    /// `R / dx`.
    pub resolution: f64,
    pub eps: f64,
    pub end: f64,
    /// Particle shifting.
    pub shifting: bool,
    /// Which way the `rbf` force points.
    pub direction: ForceDirection,
}

impl JetSpec {
    pub fn radius(&self) -> f64 {
        self.resolution * JET_SPACING
    }

    /// The box length along the jet, whole spacings.
    pub fn wavelength(&self) -> f64 {
        let cells = (2.0 * std::f64::consts::PI * self.resolution / self.x).round();
        cells * JET_SPACING
    }

    /// The run's wavenumber `k = 2 pi / wavelength`.
    pub fn wavenumber(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.wavelength()
    }

    /// The case: the column, the box twelve spacings wider than it on each side, free surface.
    pub fn case(&self) -> Case<3> {
        let (r, l, dx) = (self.radius(), self.wavelength(), JET_SPACING);
        let half = r + 12.0 * dx;
        let half = (half / dx).round() * dx;
        let vmax = 10.0 * (JET_SIGMA / (JET_DENSITY * r)).sqrt();
        let text = format!(
            r#"
dimension = 3
[fluid]
density = {JET_DENSITY:e}
viscosity = {JET_VISCOSITY:e}
surface_tension = {JET_SIGMA:e}
[particles]
spacing = {dx:e}
shape = {{ kind = "cylinder", center = [0.0, 0.0, 0.0], radius = {r:e}, axis = "z", length = {l:e}, amplitude = {eps:e}, wavelength = {l:e} }}
[domain]
kind = "periodic"
min = [{mh:e}, {mh:e}, {ml:e}]
max = [{half:e}, {half:e}, {hl:e}]
[surface_tension]
model = "{model}"
[time]
end = {end:e}
[numerics]
shifting = {shifting}
max_speed = {vmax:e}
[output]
vtk = false
"#,
            eps = self.eps,
            mh = -half,
            ml = -0.5 * l,
            hl = 0.5 * l,
            model = self.model,
            end = self.end,
            shifting = self.shifting,
        );
        let mut case = case::parse(&text)
            .and_then(|c| c.validate::<3>("jet"))
            .expect("the jet cases are valid");
        case.force_direction = self.direction;
        case
    }
}

/// The perturbation's amplitude relative to the radius: `|mean(rho^2 e^{i k z})| / R^2` over the
/// particles, `rho` the distance from the column's axis, which is `a / R` for a column
/// `r = R + a cos(k z)` to first order.
pub fn jet_amplitude(p: &Particles<3>, k: f64, radius: f64) -> f64 {
    let (re, im) = jet_phasor(p, k, radius);
    re.hypot(im)
}

/// `mean(rho^2 e^{i k z}) / R^2` of [`jet_amplitude`] as `(re, im)`: its real part is the signed
/// amplitude of the `cos(k z)` the column is released with.
pub fn jet_phasor(p: &Particles<3>, k: f64, radius: f64) -> (f64, f64) {
    let c = p.centroid();
    let (mut re, mut im) = (0.0, 0.0);
    for x in &p.pos {
        let d: Vector<3> = x - c;
        let r2 = d[0] * d[0] + d[1] * d[1];
        re += r2 * (k * x[2]).cos();
        im += r2 * (k * x[2]).sin();
    }
    let n = p.len().max(1) as f64 * radius * radius;
    (re / n, im / n)
}

/// A mode `c cos(k z) + s sin(k z)` fitted by least squares, with the fit's constant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mode {
    pub mean: f64,
    pub cos: f64,
    pub sin: f64,
}

impl Mode {
    /// Fits `y = mean + g (cos cos(kz) + sin sin(kz))` over `(z, g, y)`; `None` when singular.
    pub fn fit(samples: impl Iterator<Item = (f64, f64, f64)>, k: f64) -> Option<Self> {
        let mut ata = nalgebra::Matrix3::<f64>::zeros();
        let mut atb = nalgebra::Vector3::<f64>::zeros();
        for (z, g, y) in samples {
            let row = nalgebra::Vector3::new(1.0, g * (k * z).cos(), g * (k * z).sin());
            ata += row * row.transpose();
            atb += row * y;
        }
        let c = ata.lu().solve(&atb)?;
        Some(Self {
            mean: c[0],
            cos: c[1],
            sin: c[2],
        })
    }

    /// The mode's amplitude.
    pub fn amplitude(&self) -> f64 {
        self.cos.hypot(self.sin)
    }
}

/// The column's modes at wavenumber `k`, each against its linear theory (potential flow in the
/// column, Rayleigh): the model's curvature over the band particles, whose mode is
/// `(a/R^2)(1 - x^2)` (minus: largest at the neck); the pressure inside (within `R/2` of the
/// axis), `P I0(k rho) / I0(k R)` with `P = -sigma (a/R^2) (1 - x^2)` the surface's mode; the
/// axial velocity inside, `-(da/dt) I0(k rho) / I1(k R)` times `sin(kz)` where `a cos(kz)` is
/// the surface. The pressure's and velocity's modes are returned at the surface
/// (`I0(k rho) / I0(k R)` and `I0(k rho) / I1(k R)` factored out).
#[derive(Clone, Copy, Debug, Default)]
pub struct JetModes {
    pub curvature: Mode,
    pub pressure: Mode,
    pub axial_velocity: Mode,
}

/// [`JetModes`] of the particles (a column along z, `radius` its unperturbed radius).
pub fn jet_modes(p: &Particles<3>, k: f64, radius: f64) -> Option<JetModes> {
    let c = p.centroid();
    let x = k * radius;
    let (i0_surface, i1_surface) = bessel_i0_i1(x);
    let axial = |i: usize| {
        let d: Vector<3> = p.pos[i] - c;
        let rho = d[0].hypot(d[1]);
        (rho <= 0.5 * radius).then(|| bessel_i0_i1(k * rho).0)
    };
    let curvature = Mode::fit(
        (0..p.len())
            .filter(|&i| p.curvature[i] != 0.0 && p.curvature[i].is_finite())
            .map(|i| (p.pos[i][2], 1.0, p.curvature[i])),
        k,
    )?;
    let pressure = Mode::fit(
        (0..p.len()).filter_map(|i| axial(i).map(|g| (p.pos[i][2], g / i0_surface, p.pressure[i]))),
        k,
    )?;
    let axial_velocity = Mode::fit(
        (0..p.len()).filter_map(|i| axial(i).map(|g| (p.pos[i][2], g / i1_surface, p.vel[i][2]))),
        k,
    )?;
    Some(JetModes {
        curvature,
        pressure,
        axial_velocity,
    })
}

/// The growth rate `omega` of `a(t) = a0 cosh(omega t)` (a column released from rest) fitted to
/// `ln a` by least squares over golden-section steps in `omega` (`a0` fitted for each).
pub fn fit_cosh_growth(t: &[f64], a: &[f64]) -> Option<f64> {
    if t.len() < 5 {
        return None;
    }
    let residual = |w: f64| {
        let d: Vec<f64> = t
            .iter()
            .zip(a)
            .map(|(t, a)| a.ln() - (w * t).cosh().ln())
            .collect();
        let m = d.iter().sum::<f64>() / d.len() as f64;
        d.iter().map(|x| (x - m).powi(2)).sum::<f64>()
    };
    let t_end = t.last().copied()?;
    let (mut lo, mut hi) = (0.0, 50.0 / t_end.max(f64::MIN_POSITIVE));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..200 {
        let (m1, m2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if residual(m1) < residual(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    Some(0.5 * (lo + hi))
}

/// One jet's run: the amplitude over time and the fitted growth rate.
#[derive(Clone, Debug, Default)]
pub struct JetRun {
    pub time: Vec<f64>,
    pub amplitude: Vec<f64>,
    /// The signed amplitude ([`jet_phasor`]'s real part).
    pub signed: Vec<f64>,
    /// Fitted over the samples below [`JET_FIT_LIMIT`]; NaN without enough of them.
    pub rate: f64,
    pub error: Option<String>,
    pub steps: usize,
    pub wall_seconds: f64,
}

/// Runs `spec` until the amplitude passes `stop` (a fraction of R) or the case's end.
pub fn run_jet(spec: &JetSpec, stop: f64) -> JetRun {
    let case = spec.case();
    let mut sim = case.build();
    let (k, r) = (spec.wavenumber(), spec.radius());
    let mut out = JetRun::default();
    let start = Instant::now();
    loop {
        let (re, im) = jet_phasor(&sim.particles, k, r);
        let a = re.hypot(im);
        out.time.push(sim.time);
        out.amplitude.push(a);
        out.signed.push(re);
        if a > stop || sim.time >= spec.end {
            break;
        }
        if let Err(e) = sim.step() {
            out.error = Some(e.to_string());
            break;
        }
    }
    out.steps = sim.step_count;
    out.wall_seconds = start.elapsed().as_secs_f64();
    let (t, a): (Vec<f64>, Vec<f64>) = out
        .time
        .iter()
        .zip(&out.amplitude)
        .filter(|(_, a)| **a < JET_FIT_LIMIT)
        .map(|(t, a)| (*t, *a))
        .unzip();
    out.rate = fit_cosh_growth(&t, &a).unwrap_or(f64::NAN);
    out
}

/// The time of the first sign change of `x` after its start, linearly interpolated.
pub fn first_zero(t: &[f64], x: &[f64]) -> Option<f64> {
    let first = *x.first()?;
    (1..t.len().min(x.len())).find_map(|i| {
        (x[i].signum() != first.signum())
            .then(|| t[i - 1] + (t[i] - t[i - 1]) * x[i - 1] / (x[i - 1] - x[i]))
    })
}

/// `k R` of the study's unstable columns.
pub const JET_UNSTABLE: [f64; 3] = [0.5, 0.7, 0.9];
/// `k R` of the study's stable column.
pub const JET_STABLE: f64 = 1.2;
/// `R / dx` of the study.
pub const JET_RESOLUTION: f64 = 6.0;

/// The study: each unstable `k R` of [`JET_UNSTABLE`] (0.7 only with `--quick`) grown from rest
/// to [`JET_FIT_LIMIT`] and its growth rate fitted, and the stable column of [`JET_STABLE`]
/// through its first zero (a quarter period), with the rbf force along the fit's normal, along
/// the colour's gradient, and Morris's.
pub fn jet(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let mut out = StudyOutput::default();
    let unstable: &[f64] = if opts.quick { &[0.7] } else { &JET_UNSTABLE };
    let resolution = JET_RESOLUTION;
    let radius = resolution * JET_SPACING;
    let _ = writeln!(
        out.report,
        "## Rayleigh–Plateau (3D)\n\nA periodic column of R = {radius:e} m (R/dx = {resolution}), rho = {JET_DENSITY}, mu = {JET_VISCOSITY}, sigma = {JET_SIGMA} (Ohnesorge number {:.3}), one wavelength long, released from rest as `r = R (1 + {JET_EPS} cos kz)`. Unstable columns: `a0 cosh(omega t)` fitted to the amplitude (`|mean(rho^2 e^(ikz))| / R^2`) below {JET_FIT_LIMIT} R, against Rayleigh's rate with Weber's viscous correction. The stable column: its signed amplitude's first zero, a quarter period, against the viscous relation's frequency.\n\n| k R | model | amplitude at release / R | largest amplitude / R | growth rate or frequency (1/s) | theory (1/s) | error | steps | run time (s) | stopped |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
        JET_VISCOSITY / (JET_DENSITY * JET_SIGMA * radius).sqrt()
    );
    let mut rate_series: Vec<Series> = Vec::new();
    let mut trace_series: Vec<Series> = Vec::new();
    let time_scale = (JET_DENSITY * radius.powi(3) / JET_SIGMA).sqrt();
    for (label, model, direction) in super::AT_REST {
        let mut rates = Vec::new();
        let runs: Vec<(f64, bool)> = unstable
            .iter()
            .map(|&x| (x, false))
            .chain([(JET_STABLE, true)])
            .collect();
        for (x_asked, stable) in runs {
            let probe = JetSpec {
                model: model.into(),
                x: x_asked,
                resolution,
                eps: JET_EPS,
                end: 0.0,
                shifting: true,
                direction,
            };
            let x = probe.wavenumber() * radius;
            let (theory, end) = if stable {
                let w = viscous_frequency(x, JET_SIGMA, JET_VISCOSITY, JET_DENSITY, radius);
                (w, 1.6 * 0.5 * std::f64::consts::PI / w)
            } else {
                let w = viscous_growth_rate(x, JET_SIGMA, JET_VISCOSITY, JET_DENSITY, radius);
                // Long enough for the lattice's amplitude (about half of eps at R/dx 6) to
                // reach the fit's limit at 0.8 times the theory's rate.
                let grow = (2.0 * JET_FIT_LIMIT / JET_EPS).acosh() / (0.8 * w);
                (w, grow.min(40.0 * time_scale))
            };
            let spec = JetSpec { end, ..probe };
            let run = run_jet(&spec, if stable { f64::INFINITY } else { JET_FIT_LIMIT });
            let simulated = if stable {
                first_zero(&run.time, &run.signed)
                    .map_or(f64::NAN, |t0| 0.5 * std::f64::consts::PI / t0)
            } else {
                run.rate
            };
            let error = simulated / theory - 1.0;
            let stopped = match &run.error {
                Some(e) => format!("blew up: {e}"),
                None if !stable && run.amplitude.last().is_some_and(|a| *a < JET_FIT_LIMIT) => {
                    format!("end, a = {:.3} R", run.amplitude.last().unwrap_or(&0.0))
                }
                None if stable && !simulated.is_finite() => "end, no zero crossing".into(),
                None => "".into(),
            };
            let _ = writeln!(
                out.report,
                "| {x:.3} | {label} | {:.4} | {:.4} | {} | {theory:.2} | {} | {} | {:.0} | {stopped} |",
                run.amplitude.first().copied().unwrap_or(f64::NAN),
                run.amplitude.iter().copied().fold(f64::NAN, f64::max),
                if simulated.is_finite() {
                    format!("{simulated:.2}")
                } else {
                    "-".into()
                },
                if simulated.is_finite() {
                    format!("{:+.1}%", 100.0 * error)
                } else {
                    "-".into()
                },
                run.steps,
                run.wall_seconds
            );
            eprintln!(
                "  jet {label} k R = {x:.3}: {simulated:.2} 1/s against {theory:.2} ({}), {} steps in {:.0} s",
                pct(error),
                run.steps,
                run.wall_seconds
            );
            out.cost.add(
                run.steps,
                run.time.last().copied().unwrap_or(0.0),
                run.wall_seconds,
            );
            out.rows.push(Row {
                study: "jet".into(),
                model: label.into(),
                case: format!("kR_{x:.3}"),
                resolution,
                quantity: if stable {
                    "frequency".into()
                } else {
                    "growth_rate".into()
                },
                simulated,
                analytic: theory,
            });
            if !stable {
                rates.push((x, simulated * time_scale));
            }
            if (x_asked - 0.7).abs() < 1e-9 {
                let a0 = run.amplitude.first().copied().unwrap_or(f64::NAN);
                trace_series.push(Series {
                    name: label.into(),
                    points: run
                        .time
                        .iter()
                        .zip(&run.amplitude)
                        .map(|(t, a)| (*t, *a))
                        .collect(),
                    markers: false,
                });
                if label == "rbf" {
                    let t_end = run.time.last().copied().unwrap_or(0.0);
                    trace_series.push(Series {
                        name: "a0 cosh(omega t), theory".into(),
                        points: (0..=50)
                            .map(|i| {
                                let t = t_end * i as f64 / 50.0;
                                (t, a0 * (theory * t).cosh())
                            })
                            .collect(),
                        markers: false,
                    });
                }
            }
        }
        rate_series.push(Series {
            name: label.into(),
            points: rates,
            markers: true,
        });
    }
    rate_series.push(Series {
        name: "Rayleigh with Weber's viscous correction".into(),
        points: (1..100)
            .map(|i| {
                let x = i as f64 / 100.0;
                let w = viscous_growth_rate(x, JET_SIGMA, JET_VISCOSITY, JET_DENSITY, radius);
                (x, w * time_scale)
            })
            .collect(),
        markers: false,
    });
    for (series, name, title, x_label, y_label) in [
        (
            &rate_series,
            "jet_growth_rates.png",
            "Rayleigh-Plateau: growth rate",
            "k R",
            "omega sqrt(rho R^3 / sigma)",
        ),
        (
            &trace_series,
            "jet_amplitude.png",
            "Rayleigh-Plateau: amplitude at k R = 0.7",
            "t (s)",
            "a / R",
        ),
    ] {
        let fig = opts.out_dir.join(name);
        plot::lines(
            &fig,
            title,
            x_label,
            y_label,
            series,
            false,
            name == "jet_amplitude.png",
        )
        .map_err(std::io::Error::other)?;
        out.figures.push(fig);
    }
    out.report.push('\n');
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The series against tabulated values (Abramowitz and Stegun 9.8): I0(1) = 1.2660658778,
    /// I1(1) = 0.5651591040; Rayleigh's fastest mode at x = 0.697, omega = 0.3433 sqrt(sigma/(rho R^3)).
    #[test]
    fn bessel_and_rayleigh_match_their_tables() {
        let (i0, i1) = bessel_i0_i1(1.0);
        assert!((i0 - 1.266_065_877_8).abs() < 1e-9 && (i1 - 0.565_159_104_0).abs() < 1e-9);
        let best = (1..1000)
            .map(|i| i as f64 / 1000.0)
            .max_by(|a, b| {
                rayleigh_omega2(*a, 1.0, 1.0, 1.0).total_cmp(&rayleigh_omega2(*b, 1.0, 1.0, 1.0))
            })
            .unwrap();
        assert!((best - 0.697).abs() < 2e-3, "{best}");
        assert!((rayleigh_omega2(best, 1.0, 1.0, 1.0).sqrt() - 0.3433).abs() < 1e-3);
        assert!(rayleigh_omega2(1.2, 1.0, 1.0, 1.0) < 0.0);
    }

    /// The fit recovers the rate of an exact `a0 cosh(w t)`.
    #[test]
    fn the_cosh_fit_recovers_its_rate() {
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 1e-3).collect();
        let a: Vec<f64> = t.iter().map(|t| 0.05 * (80.0 * t).cosh()).collect();
        let w = fit_cosh_growth(&t, &a).unwrap();
        assert!((w / 80.0 - 1.0).abs() < 1e-6, "{w}");
    }

    /// The quarter period of a sampled cosine, and a stable column's frequency from the
    /// viscous relation (its inviscid limit is Rayleigh's `sqrt(-omega^2)`).
    #[test]
    fn the_first_zero_and_the_stable_frequency() {
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 1e-3).collect();
        let x: Vec<f64> = t.iter().map(|t| 0.1 * (30.0 * t).cos()).collect();
        let t0 = first_zero(&t, &x).unwrap();
        assert!(
            (t0 - 0.5 * std::f64::consts::PI / 30.0).abs() < 1e-4,
            "{t0}"
        );
        assert_eq!(first_zero(&t[..3], &x[..3]), None);
        let w = viscous_frequency(1.2, 1.0, 0.0, 1.0, 1.0);
        assert!((w * w + rayleigh_omega2(1.2, 1.0, 1.0, 1.0)).abs() < 1e-12);
        assert!(viscous_frequency(1.2, 1.0, 0.5, 1.0, 1.0) < w);
        assert_eq!(viscous_frequency(0.7, 1.0, 0.0, 1.0, 1.0), 0.0);
    }
}
