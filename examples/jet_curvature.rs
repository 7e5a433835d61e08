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
    };
    let (k, r) = (spec.wavenumber(), spec.radius());
    let x = k * r;
    let mut case = spec.case();
    match args.get(5).map(String::as_str) {
        None | Some("adaptive") => {}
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
