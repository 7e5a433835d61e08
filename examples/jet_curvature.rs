//! The curvature the surface-tension model puts on a perturbed periodic column at rest
//! (`meniscus::validate::jet`): the band particles' curvature fitted by `k0 + k1 cos(k z)`
//! against the column's `1 / R` and `(eps / R) (x^2 - 1)`, `eps` the particles' own amplitude
//! and `x = k R`.
//!
//! `cargo run --release --example jet_curvature -- MODEL KR R_OVER_DX EPS [SOLVER [ETA]]`, e.g.
//! `cargo run --release --example jet_curvature -- rbf 0.7 8 0.05`.

use meniscus::validate::jet::{JetSpec, Mode, jet_amplitude, jet_modes};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if !(5..=7).contains(&args.len()) {
        eprintln!("usage: jet_curvature MODEL KR R_OVER_DX EPS [adaptive|global|local [ETA]]");
        std::process::exit(2);
    }
    let number = |k: usize| -> f64 {
        args[k].parse().unwrap_or_else(|_| {
            eprintln!("argument {k} = {:?}: not a number", args[k]);
            std::process::exit(2)
        })
    };
    let spec = JetSpec {
        model: args[1].clone(),
        x: number(2),
        resolution: number(3),
        eps: number(4),
        end: 1e-9,
        shifting: false,
        direction: meniscus::surface_tension::ForceDirection::Fit,
    };
    let (k, r) = (spec.wavenumber(), spec.radius());
    let x = k * r;
    let mut case = spec.case();
    match args.get(5).map(String::as_str) {
        None | Some("adaptive") => {
            // JET_ADAPTIVE="tolerance max_radius min_radius": the hierarchy's scales (a probe).
            if let Ok(v) = std::env::var("JET_ADAPTIVE") {
                let v: Vec<f64> = v.split_whitespace().map(|x| x.parse().unwrap()).collect();
                let a = meniscus::interface::AdaptiveParams {
                    tolerance: v[0],
                    max_radius: v[1],
                    min_radius: v[2],
                    ..Default::default()
                };
                case.reconstruction.solver = meniscus::interface::SolverKind::Adaptive(a);
            }
        }
        Some("global") => case.reconstruction.solver = meniscus::interface::SolverKind::Global,
        Some("local") => {
            case.reconstruction.solver = meniscus::interface::SolverKind::Local(Default::default())
        }
        Some(other) => {
            eprintln!("solver {other:?}: adaptive, global or local");
            std::process::exit(2)
        }
    }
    if args.len() == 7 {
        case.reconstruction.eta = number(6);
    }
    let mut sim = case.build();
    // Where the interface is: the C_sph = C_I points and the fit's foot points, reconstructed
    // with the periodic images as the force sees them, fitted by `r0 + r1 cos(kz)`.
    {
        use meniscus::kernel::Kernel;
        let pos = &sim.particles.pos;
        let margin = meniscus::periodic_images::MARGIN_SUPPORTS * sim.kernel.support();
        let mut all = pos.clone();
        all.extend(meniscus::periodic_images::periodic_images(
            pos,
            &sim.domain,
            margin,
        ));
        let rec = meniscus::interface::reconstruct(&all, &case.reconstruction).expect("fits");
        let level: Vec<_> = rec
            .data_points
            .iter()
            .zip(&rec.data_values)
            .filter(|(x, v)| (**v - 0.5).abs() < 1e-9 && x[2].abs() < 0.5 * spec.wavelength())
            .map(|(x, _)| *x)
            .collect();
        let feet: Vec<_> = (0..pos.len())
            .filter(|&i| rec.in_band[i] && rec.c_rbf[i] < 0.9)
            .map(|i| rec.eval_points[i])
            .collect();
        // The normals' axial components against the surface's `a k sin(kz)` (the fit's unit
        // normal, the colour's unit direction, and the colour's gradient weighted as the force).
        let mut sums = [[0.0f64; 2]; 3];
        for i in (0..pos.len()).filter(|&i| rec.in_band[i]) {
            let s = (k * pos[i][2]).sin();
            let g = rec.grad_c_sph[i];
            let gn = g.norm().max(1e-300);
            for (m, v) in [rec.normal[i][2], -g[2] / gn, -g[2] * r]
                .into_iter()
                .enumerate()
            {
                sums[m][0] += s * v;
                sums[m][1] += s * s;
            }
        }
        let ak = jet_amplitude(&sim.particles, k, r) * r * k;
        println!(
            "axial normal's sin(kz) mode over a k: fit {:+.3}, colour direction {:+.3}",
            sums[0][0] / sums[0][1] / ak,
            sums[1][0] / sums[1][1] / ak,
        );
        for (name, pts) in [("C_sph = C_I points", &level), ("C_rbf feet", &feet)] {
            let c = radial_mode(pts, k);
            println!(
                "{name}: {} points, r0 / R = {:.4}, r1 / R = {:.4}",
                pts.len(),
                c.0 / r,
                c.1 / r
            );
        }
    }
    let eps = jet_amplitude(&sim.particles, k, r);
    // One step of 1e-11 s: its force is evaluated at the initial positions.
    sim.step().expect("one step runs");
    let p = &sim.particles;
    let n = p
        .curvature
        .iter()
        .filter(|k| **k != 0.0 && k.is_finite())
        .count();
    let modes = jet_modes(p, k, r).expect("the fits are regular");
    let kappa = modes.curvature;
    // The pressure and the axial acceleration inside, against potential flow from rest:
    // `p = p0 + P I0(k rho) cos(kz) / I0(kR)`, `a_z = (k P / rho_f) I0(k rho) sin(kz) / I0(kR)`
    // (P the pressure's mode at the surface). After one step from rest the velocity is the
    // acceleration times the step; its mode comes with `I1(kR)` factored out, rescaled here to
    // `I0(kR)`.
    let (i0, i1) = meniscus::validate::jet::bessel_i0_i1(x);
    let pressure = modes.pressure;
    let accel = |c: f64| c * i0 / i1 / sim.time;
    let (ac_cos, ac_sin) = (
        accel(modes.axial_velocity.cos),
        accel(modes.axial_velocity.sin),
    );
    let sigma = meniscus::validate::jet::JET_SIGMA;
    let rho_f = meniscus::validate::jet::JET_DENSITY;
    let p_analytic = sigma * eps / r * (1.0 - x * x);
    let a_analytic = k * p_analytic / rho_f;
    println!(
        "pressure inside: p0 = {:.3} Pa (sigma/R {:.3}), surface mode P = {:.4} Pa (cos {:+.3}, sin {:+.3} of sigma (eps/R)(1 - x^2)); axial acceleration's mode {:.4} of k P_analytic / rho (cos {:+.3}, sin {:+.3})",
        pressure.mean,
        sigma / r,
        pressure.amplitude(),
        pressure.cos / p_analytic,
        pressure.sin / p_analytic,
        ac_cos.hypot(ac_sin) / a_analytic,
        ac_cos / a_analytic,
        ac_sin / a_analytic,
    );
    let analytic = eps / r * (x * x - 1.0).abs();
    println!(
        "{} k R = {x:.3}, R/dx = {}, particles' amplitude {eps:.4} R ({:.3} dx): {n} band particles, k0 R = {:.4}, k1 = {:.4} of (eps/R)(1 - x^2) = {:.3e} 1/m (cos {:+.3}, sin {:+.3} of it)",
        spec.model,
        spec.resolution,
        eps * spec.resolution,
        kappa.mean * r,
        kappa.amplitude() / analytic,
        analytic,
        kappa.cos / analytic,
        kappa.sin / analytic,
    );
}

/// `(r0, |r1|)` of `r = r0 + r1 cos(k z + phase)` by least squares over `pts` (the axis at the
/// points' mean `x, y`).
fn radial_mode(pts: &[meniscus::Vector<3>], k: f64) -> (f64, f64) {
    let n = pts.len().max(1) as f64;
    let (cx, cy) = (
        pts.iter().map(|p| p[0]).sum::<f64>() / n,
        pts.iter().map(|p| p[1]).sum::<f64>() / n,
    );
    let samples = pts
        .iter()
        .map(|p| (p[2], 1.0, (p[0] - cx).hypot(p[1] - cy)));
    Mode::fit(samples, k).map_or((0.0, 0.0), |m| (m.mean, m.amplitude()))
}
