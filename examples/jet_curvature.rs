//! The curvature the surface-tension model puts on a perturbed periodic column at rest
//! (`meniscus::validate::jet`): the band particles' curvature fitted by `k0 + k1 cos(k z)`
//! against the column's `1 / R` and `(eps / R) (x^2 - 1)`, `eps` the particles' own amplitude
//! and `x = k R`.
//!
//! `cargo run --release --example jet_curvature -- MODEL KR R_OVER_DX EPS [SOLVER [ETA]]`, e.g.
//! `cargo run --release --example jet_curvature -- rbf 0.7 8 0.05`.

use meniscus::validate::jet::{JetSpec, jet_amplitude};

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
    // Least squares of kappa = k0 + k1 cos(kz) + k2 sin(kz) over the particles with a curvature.
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut atb = nalgebra::Vector3::<f64>::zeros();
    let mut n = 0;
    for (i, kappa) in p.curvature.iter().enumerate() {
        if *kappa == 0.0 || !kappa.is_finite() {
            continue;
        }
        let z = p.pos[i][2];
        let row = nalgebra::Vector3::new(1.0, (k * z).cos(), (k * z).sin());
        ata += row * row.transpose();
        atb += row * *kappa;
        n += 1;
    }
    let c = ata.lu().solve(&atb).expect("the fit is regular");
    let k1 = c[1].hypot(c[2]);
    // The pressure and the axial acceleration inside, against potential flow from rest:
    // `p = p0 + P I0(k rho) cos(kz) / I0(kR)`, `a_z = (k P / rho_f) I0(k rho) sin(kz) / I0(kR)`,
    // fitted over the particles within R/2 of the axis (P the pressure's mode at the surface).
    let dt = sim.time;
    let centre = p.centroid();
    let (i0_surface, _) = meniscus::validate::jet::bessel_i0_i1(x);
    let mut pa = nalgebra::Matrix3::<f64>::zeros();
    let (mut pb, mut ab) = (
        nalgebra::Vector3::<f64>::zeros(),
        nalgebra::Vector3::<f64>::zeros(),
    );
    for i in 0..p.len() {
        let d = p.pos[i] - centre;
        let rho = d[0].hypot(d[1]);
        if rho > 0.5 * r {
            continue;
        }
        let (i0, _) = meniscus::validate::jet::bessel_i0_i1(k * rho);
        let g = i0 / i0_surface;
        let z = p.pos[i][2];
        let row = nalgebra::Vector3::new(1.0, g * (k * z).cos(), g * (k * z).sin());
        pa += row * row.transpose();
        pb += row * p.pressure[i];
        ab += row * (p.vel[i][2] / dt);
    }
    let pc = pa.lu().solve(&pb).expect("the pressure fit is regular");
    let ac = pa.lu().solve(&ab).expect("the acceleration fit is regular");
    let sigma = meniscus::validate::jet::JET_SIGMA;
    let rho_f = meniscus::validate::jet::JET_DENSITY;
    println!(
        "pressure inside: p0 = {:.3} Pa (sigma/R {:.3}), surface mode P = {:.4} Pa (cos {:+.3}, sin {:+.3} of sigma (eps/R)(1 - x^2)); axial acceleration's mode {:.4} of k P_analytic / rho (cos {:+.3}, sin {:+.3})",
        pc[0],
        sigma / r,
        pc[1].hypot(pc[2]),
        pc[1] / (sigma * eps / r * (1.0 - x * x)),
        pc[2] / (sigma * eps / r * (1.0 - x * x)),
        ac[1].hypot(ac[2]) / (k * sigma * eps / r * (1.0 - x * x) / rho_f),
        ac[1] / (k * sigma * eps / r * (1.0 - x * x) / rho_f),
        ac[2] / (k * sigma * eps / r * (1.0 - x * x) / rho_f),
    );
    let analytic = eps / r * (x * x - 1.0).abs();
    println!(
        "{} k R = {x:.3}, R/dx = {}, particles' amplitude {eps:.4} R ({:.3} dx): {n} band particles, k0 R = {:.4}, k1 = {:.4} of (eps/R)(1 - x^2) = {:.3e} 1/m (cos {:+.3}, sin {:+.3} of it)",
        spec.model,
        spec.resolution,
        eps * spec.resolution,
        c[0] * r,
        k1 / analytic,
        analytic,
        c[1] / analytic,
        c[2] / analytic,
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
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut atb = nalgebra::Vector3::<f64>::zeros();
    for p in pts {
        let r = (p[0] - cx).hypot(p[1] - cy);
        let row = nalgebra::Vector3::new(1.0, (k * p[2]).cos(), (k * p[2]).sin());
        ata += row * row.transpose();
        atb += row * r;
    }
    let c = ata.lu().solve(&atb).unwrap_or_default();
    (c[0], c[1].hypot(c[2]))
}
