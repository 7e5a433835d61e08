//! Rayleigh–Plateau: a liquid column in a box periodic along it, perturbed at one wavenumber,
//! grows into drops when `k R < 1` and oscillates when `k R > 1`. The perturbation's growth rate
//! against Rayleigh's relation is the 3D test of the force on an interface with both signs of
//! curvature (the column's `1/R` around it, the perturbation's along it).
//!
//! The runs and their measures; not yet a `validate` study: at R/dx 6 the rbf column's
//! perturbation grows smoothly from the lattice's 0.027 R but stalls near 0.07 R, and Morris's is
//! swamped by its spurious currents (`examples/jet_growth.rs`).

use crate::Vector;
use crate::case::{self, Case};
use crate::particles::Particles;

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
        case::parse(&text)
            .and_then(|c| c.validate::<3>("jet"))
            .expect("the jet cases are valid")
    }
}

/// The perturbation's amplitude relative to the radius: `|mean(rho^2 e^{i k z})| / R^2` over the
/// particles, `rho` the distance from the column's axis, which is `a / R` for a column
/// `r = R + a cos(k z)` to first order.
pub fn jet_amplitude(p: &Particles<3>, k: f64, radius: f64) -> f64 {
    let c = p.centroid();
    let (mut re, mut im) = (0.0, 0.0);
    for x in &p.pos {
        let d: Vector<3> = x - c;
        let r2 = d[0] * d[0] + d[1] * d[1];
        re += r2 * (k * x[2]).cos();
        im += r2 * (k * x[2]).sin();
    }
    let n = p.len().max(1) as f64;
    (re / n).hypot(im / n) / (radius * radius)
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
        let a = jet_amplitude(&sim.particles, k, r);
        out.time.push(sim.time);
        out.amplitude.push(a);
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
}
