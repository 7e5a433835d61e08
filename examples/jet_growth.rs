//! One Rayleigh–Plateau run (`meniscus::validate::jet`): a periodic column perturbed at one
//! wavenumber, its perturbation's amplitude every ten steps and the fitted growth rate against
//! Rayleigh's with Weber's viscous correction.
//!
//! `cargo run --release --example jet_growth -- MODEL KR R_OVER_DX END [EPS] [no-shifting]`, e.g.
//! `cargo run --release --example jet_growth -- rbf 0.7 6 0.012`. With `JET_COLOUR` set the rbf
//! force is along the colour's gradient; with `JET_MODES` set the run prints, every 20 steps, the
//! curvature's, the pressure's and the axial velocity's modes against linear theory.

use meniscus::surface_tension::ForceDirection;
use meniscus::validate::jet::{
    JET_DENSITY, JET_EPS, JET_SIGMA, JET_VISCOSITY, JetSpec, jet_amplitude, jet_modes,
    rayleigh_omega2, run_jet, viscous_growth_rate,
};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if !(5..=7).contains(&args.len()) {
        eprintln!("usage: jet_growth MODEL KR R_OVER_DX END [EPS] [no-shifting]");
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
        eps: match args.get(5) {
            Some(a) if a != "no-shifting" => number(5),
            _ => JET_EPS,
        },
        end: number(4),
        shifting: args.last().is_none_or(|a| a != "no-shifting"),
        direction: if std::env::var_os("JET_COLOUR").is_some() {
            ForceDirection::Colour
        } else {
            ForceDirection::Fit
        },
    };
    let (k, r) = (spec.wavenumber(), spec.radius());
    let x = k * r;
    if std::env::var_os("JET_MODES").is_some() {
        // Every 20 steps: the amplitude and its rate, and the modes of the model's curvature, of
        // the pressure and of the axial velocity against linear theory at that amplitude.
        let mut sim = spec.case().build();
        let mut last: Option<(f64, f64)> = None;
        while sim.time < spec.end {
            if sim.step_count.is_multiple_of(20) {
                let a = jet_amplitude(&sim.particles, k, r) * r;
                let rate = last.map_or(f64::NAN, |(t0, a0)| (a - a0) / (sim.time - t0));
                last = Some((sim.time, a));
                let curvature = -a / (r * r) * (1.0 - x * x);
                if let Some(m) = jet_modes(&sim.particles, k, r) {
                    println!(
                        "t {:.4e} s  a/R {:.4}  da/dt {rate:.3e} m/s  curvature {:+.3} (sin {:+.3})  pressure {:+.3} of sigma kappa, {:+.3} of the model's  axial velocity {:+.3} of -da/dt",
                        sim.time,
                        a / r,
                        m.curvature.cos / curvature,
                        m.curvature.sin / curvature,
                        m.pressure.cos / (JET_SIGMA * curvature),
                        m.pressure.cos / (JET_SIGMA * m.curvature.cos),
                        m.axial_velocity.sin / -rate,
                    );
                    // v_z's sin(kz) mode in radial bins against the potential flow's.
                    let c = sim.particles.centroid();
                    let mut bins = [(0.0f64, 0.0f64); 6];
                    for (xp, v) in sim.particles.pos.iter().zip(&sim.particles.vel) {
                        let rho = (xp[0] - c[0]).hypot(xp[1] - c[1]);
                        let b = ((rho / r) / 0.25) as usize;
                        if b < 6 {
                            let s = (k * xp[2]).sin();
                            bins[b].0 += s * v[2];
                            bins[b].1 += s * s;
                        }
                    }
                    let (_, i1) = meniscus::validate::jet::bessel_i0_i1(x);
                    let profile: Vec<String> = bins
                        .iter()
                        .map(|(sv, ss)| format!("{:+.2e}", sv / ss.max(1e-300)))
                        .collect();
                    let potential: Vec<String> = bins
                        .iter()
                        .enumerate()
                        .map(|(b, _)| {
                            let rho = (b as f64 + 0.5) * 0.25 * r;
                            format!(
                                "{:+.2e}",
                                -rate * meniscus::validate::jet::bessel_i0_i1(k * rho).0 / i1
                            )
                        })
                        .collect();
                    println!(
                        "    v_z sin mode by rho/R bins of 0.25: {}   potential: {}",
                        profile.join(" "),
                        potential.join(" ")
                    );
                }
            }
            if let Err(e) = sim.step() {
                println!("stopped: {e}");
                break;
            }
        }
        return;
    }
    let run = run_jet(&spec, 0.5);
    for ((t, a), s) in run
        .time
        .iter()
        .zip(&run.amplitude)
        .zip(&run.signed)
        .step_by(10)
    {
        println!("t {t:.4e} s  a/R {a:.4}  signed {s:+.4}");
    }
    let viscous = viscous_growth_rate(x, JET_SIGMA, JET_VISCOSITY, JET_DENSITY, spec.radius());
    let inviscid = rayleigh_omega2(x, JET_SIGMA, JET_DENSITY, spec.radius())
        .max(0.0)
        .sqrt();
    println!(
        "{} k R = {x:.3}: fitted rate {:.2} 1/s, Rayleigh {inviscid:.2}, with viscosity {viscous:.2} ({:+.1}%); {} steps in {:.1} s{}",
        spec.model,
        run.rate,
        100.0 * (run.rate / viscous - 1.0),
        run.steps,
        run.wall_seconds,
        run.error
            .map(|e| format!("; stopped: {e}"))
            .unwrap_or_default()
    );
}
