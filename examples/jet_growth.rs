//! One Rayleigh–Plateau run (`meniscus::validate::jet`): a periodic column perturbed at one
//! wavenumber, its perturbation's amplitude every ten steps and the fitted growth rate against
//! Rayleigh's with Weber's viscous correction.
//!
//! `cargo run --release --example jet_growth -- MODEL KR R_OVER_DX END [EPS] [no-shifting]`, e.g.
//! `cargo run --release --example jet_growth -- rbf 0.7 6 0.012`.

use meniscus::validate::jet::{
    JET_DENSITY, JET_EPS, JET_SIGMA, JET_VISCOSITY, JetSpec, rayleigh_omega2, run_jet,
    viscous_growth_rate,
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
    };
    let x = spec.wavenumber() * spec.radius();
    let run = run_jet(&spec, 0.5);
    for (t, a) in run.time.iter().zip(&run.amplitude).step_by(10) {
        println!("t {t:.4e} s  a/R {a:.4}");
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
