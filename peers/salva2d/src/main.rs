//! The free 2D drop of meniscus's `benches/step.rs` (`drop_case_with`) run with the peer code
//! salva2d 0.9 (DFSPH, Akinci et al. 2013 surface tension, XSPH viscosity, rayon), for the
//! comparison in `docs/performance.md` (`scripts/compare_salva2d.sh` runs both codes).
//!
//! ```text
//! salva2d_drop [N] [STEPS] [--end SECONDS] [--dt SECONDS] [--trace EVERY] [--sigma N_PER_M]
//! ```
//!
//! `N` particles (default 40000) on the lattice meniscus fills the circle with; `STEPS` steps
//! (default 100), or as many as reach `--end`. The step is salva's own rule unless `--dt` is
//! given (see [`time_step`]). One line on stdout, `key=value` pairs, for the script to read;
//! `--trace EVERY` also writes `t deformation` to stderr every EVERY steps; `--sigma` sets the
//! surface tension Akinci's coefficient is mapped from (default 0.05 N/m, see [`akinci_gamma`]).
//!
//! salva2d is single precision only: `salva2d::math::Real` is `f32`, with no feature to change
//! it. The case is set up in `f64` and rounded once.

use std::f64::consts::PI;
use std::process::ExitCode;
use std::time::Instant;

use salva2d::kernel::{CubicSplineKernel, Kernel};
use salva2d::math::{Point, Real, Vector};
use salva2d::object::Fluid;
use salva2d::solver::{Akinci2013SurfaceTension, DFSPHSolver, XSPHViscosity};
use salva2d::LiquidWorld;

/// The drop's radius, m.
const RADIUS: f64 = 4.8e-3;
/// Rest density, kg/m^3.
const DENSITY: f64 = 1000.0;
/// Dynamic viscosity, Pa s.
const VISCOSITY: f64 = 0.1;
/// Surface-tension coefficient, N/m.
const SIGMA: f64 = 0.05;
/// `U0` of the mode-2 oscillation field, m/s.
const U0: f64 = 0.6;
/// `r0` of the mode-2 oscillation field, m.
const R0: f64 = 1.6e-3;
/// salva's kernel radius is `2 * smoothing_factor * particle_radius`; with the particle radius
/// half a spacing, 2 (salva's examples) puts the cubic spline's support at two spacings.
const SMOOTHING_FACTOR: Real = 2.0;
/// The CFL coefficient of salva's `TimestepManager` (`cfl_coeff`), which 0.9 does not apply.
const CFL: f64 = 0.4;
/// Points of the Simpson quadratures below.
const QUADRATURE_INTERVALS: usize = 20_000;

fn main() -> ExitCode {
    match Args::parse(std::env::args().skip(1)) {
        Ok(args) => {
            run(&args);
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("salva2d_drop: {message}");
            eprintln!(
                "usage: salva2d_drop [N] [STEPS] [--end SECONDS] [--dt SECONDS] [--trace EVERY] [--sigma N_PER_M]"
            );
            ExitCode::from(2)
        }
    }
}

/// The command line.
struct Args {
    particles: usize,
    steps: usize,
    end: Option<f64>,
    dt: Option<f64>,
    trace: Option<usize>,
    sigma: f64,
}

impl Args {
    fn parse(mut it: impl Iterator<Item = String>) -> Result<Self, String> {
        let mut args = Args {
            particles: 40_000,
            steps: 100,
            end: None,
            dt: None,
            trace: None,
            sigma: SIGMA,
        };
        let mut positional = 0;
        while let Some(a) = it.next() {
            let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value"));
            match a.as_str() {
                "--end" => args.end = Some(number(&value("--end")?)?),
                "--dt" => args.dt = Some(number(&value("--dt")?)?),
                "--trace" => args.trace = Some(count(&value("--trace")?)?),
                "--sigma" => args.sigma = number(&value("--sigma")?)?,
                _ if a.starts_with('-') => return Err(format!("unknown option {a}")),
                _ => {
                    match positional {
                        0 => args.particles = count(&a)?,
                        1 => args.steps = count(&a)?,
                        _ => return Err(format!("unexpected argument {a}")),
                    }
                    positional += 1;
                }
            }
        }
        Ok(args)
    }
}

fn number(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok(v),
        _ => Err(format!("{s}: expected a positive number")),
    }
}

fn count(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(v) if v > 0 => Ok(v),
        _ => Err(format!("{s}: expected a positive whole number")),
    }
}

/// The lattice meniscus fills a circle with (`layout::Shape::lattice`): points at
/// `(k - (n - 1) / 2) dx` per axis, `n = 2 (ceil(R / dx) + 1)`, kept within the radius; so
/// both codes start from the same particles.
fn lattice(dx: f64) -> Vec<[f64; 2]> {
    let n = 2 * ((RADIUS / dx).ceil() as usize + 1);
    let offset = 0.5 * (n as f64 - 1.0);
    let mut out = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let p = [(i as f64 - offset) * dx, (j as f64 - offset) * dx];
            if p[0].hypot(p[1]) <= RADIUS {
                out.push(p);
            }
        }
    }
    out
}

/// The divergence-free mode-2 field of meniscus's `initial_velocity.kind = "oscillation"`
/// (`case.rs`), about the drop's centre.
fn oscillation(p: [f64; 2]) -> [f64; 2] {
    let [x, y] = p;
    let r = x.hypot(y);
    if r == 0.0 {
        return [0.0, 0.0];
    }
    let e = (-r / R0).exp();
    [
        U0 * (x / R0) * (1.0 - y * y / (R0 * r)) * e,
        -U0 * (y / R0) * (1.0 - x * x / (R0 * r)) * e,
    ]
}

/// Simpson's rule of `f` over `[0, b]`.
fn simpson(b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let n = QUADRATURE_INTERVALS;
    let step = b / n as f64;
    let inner: f64 = (1..n)
        .map(|k| f(k as f64 * step) * if k % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (f(0.0) + inner + f(b)) * step / 3.0
}

/// The second moment `M2 = int r^2 W dA` of salva's 2D cubic spline of support `support`.
///
/// XSPH adds `eps sum_j V_j W_ij (v_j - v_i)` to a velocity each step; for a smooth field that
/// sum tends to `(M2 / 4) lap v`, so the kinematic viscosity it carries is
/// `nu = eps M2 / (4 dt)`.
fn kernel_second_moment(support: f64) -> f64 {
    simpson(support, |r| {
        2.0 * PI * r.powi(3) * CubicSplineKernel::scalar_apply(r as Real, support as Real) as f64
    })
}

/// salva's 2D Akinci cohesion kernel (`akinci2013_surface_tension.rs`, private there), in `f64`.
fn cohesion_kernel(r: f64, h: f64) -> f64 {
    let normalizer = 32.0 / (PI * h.powi(8));
    let c = if r <= 0.5 * h {
        2.0 * (h - r).powi(3) * r.powi(3) - h.powi(6) / 64.0
    } else if r <= h {
        (h - r).powi(3) * r.powi(3)
    } else {
        0.0
    };
    normalizer * c
}

/// Akinci's `gamma` for the surface tension `sigma`.
///
/// salva's cohesion accelerates `i` by `-gamma m_j C(r) r_ij / r`, the force of the pair
/// potential `phi(r) = -gamma m_i m_j int_r^h C`. Splitting a bulk of density `rho` along a line
/// costs `sigma = -n^2 int_0^h r^2 phi dr` per unit length of each new surface, which is
/// `gamma rho^2 / 3 int_0^h C(s) s^3 ds`; this inverts it. Akinci's second term, the pull
/// `-gamma (n_i - n_j)` of the scaled colour gradients, has no such energy and is not counted:
/// `gamma` is not in SI units, and the mapping fixes the cohesion's share only.
fn akinci_gamma(sigma: f64, density: f64, support: f64) -> f64 {
    let moment = simpson(support, |s| cohesion_kernel(s, support) * s.powi(3));
    3.0 * sigma / (density * density * moment)
}

/// salva's step for the drop: `LiquidWorld::step(dt)` takes one substep of the whole `dt` in
/// 0.9 (`TimestepManager::compute_substep` returns the step; its CFL rule is commented out), so
/// the step is chosen here. It is the smaller of that CFL rule, `0.4 * 2 r / |v|max` at the
/// initial speeds (the drop only slows), and `M2 / (4 nu)`, the largest step at which XSPH's
/// coefficient (at most 1, a full averaging) still carries the viscosity.
fn time_step(dx: f64, max_speed: f64, m2: f64) -> f64 {
    let nu = VISCOSITY / DENSITY;
    let cfl = CFL * dx / max_speed;
    let viscous = m2 / (4.0 * nu);
    cfl.min(viscous)
}

/// The drop's deformation `(Ixx - Iyy) / (Ixx + Iyy)` about its centroid: zero for a circle,
/// the sign of the mode-2 elongation otherwise.
fn deformation(points: &[Point<Real>]) -> f64 {
    let n = points.len() as f64;
    let (cx, cy) = points.iter().fold((0.0, 0.0), |(x, y), p| {
        (x + p.x as f64 / n, y + p.y as f64 / n)
    });
    let (ixx, iyy) = points.iter().fold((0.0, 0.0), |(a, b), p| {
        let (dx, dy) = (p.x as f64 - cx, p.y as f64 - cy);
        (a + dx * dx, b + dy * dy)
    });
    (ixx - iyy) / (ixx + iyy)
}

fn run(args: &Args) {
    let dx = RADIUS * (PI / args.particles as f64).sqrt();
    let points = lattice(dx);
    let velocities: Vec<[f64; 2]> = points.iter().map(|&p| oscillation(p)).collect();
    let max_speed = velocities
        .iter()
        .map(|v| v[0].hypot(v[1]))
        .fold(0.0, f64::max);

    let particle_radius = 0.5 * dx;
    let support = 2.0 * SMOOTHING_FACTOR as f64 * particle_radius;
    let m2 = kernel_second_moment(support);
    // salva's steps are f32: the step the run takes is the rounded one.
    let dt = args.dt.unwrap_or_else(|| time_step(dx, max_speed, m2)) as Real;
    let dt64 = dt as f64;
    let steps = match args.end {
        Some(end) => (end / dt64).ceil() as usize,
        None => args.steps,
    };
    let nu = VISCOSITY / DENSITY;
    let epsilon = 4.0 * nu * dt64 / m2;
    if epsilon > 1.0 + 1e-6 {
        eprintln!("salva2d_drop: XSPH coefficient {epsilon:.3} capped at 1: viscosity below mu");
    }
    let gamma = akinci_gamma(args.sigma, DENSITY, support);

    let mut world = LiquidWorld::new(
        DFSPHSolver::<CubicSplineKernel, CubicSplineKernel>::new(),
        particle_radius as Real,
        SMOOTHING_FACTOR,
    );
    let positions = points
        .iter()
        .map(|p| Point::new(p[0] as Real, p[1] as Real))
        .collect();
    let mut fluid = Fluid::new(positions, particle_radius as Real, DENSITY as Real);
    fluid.velocities = velocities
        .iter()
        .map(|v| Vector::new(v[0] as Real, v[1] as Real))
        .collect();
    // salva gives a particle 0.8 of a spacing squared, so that a lattice sits below the rest
    // density; a full `dx^2` gives meniscus's particle mass, and the lattice's kernel sum is
    // then the rest density to 0.1% (its cubic spline at two spacings).
    let volume = (dx * dx) as Real;
    fluid.volumes.iter_mut().for_each(|v| *v = volume);
    fluid
        .nonpressure_forces
        .push(Box::new(XSPHViscosity::new(epsilon.min(1.0) as Real, 0.0)));
    fluid
        .nonpressure_forces
        .push(Box::new(Akinci2013SurfaceTension::new(gamma as Real, 0.0)));
    let _ = world.add_fluid(fluid);

    let gravity = Vector::zeros();
    let mut substeps = 0;
    let mut taken = 0;
    let start = Instant::now();
    for step in 0..steps {
        world.step(dt, &gravity);
        substeps += world.counters.nsubsteps;
        taken += 1;
        let fluid = &world.fluids().as_slice()[0];
        if let Some(every) = args.trace {
            if (step + 1) % every == 0 {
                let t = (step + 1) as f64 * dt64;
                eprintln!("{t:.6e} {:.6e}", deformation(&fluid.positions));
            }
        }
        if fluid
            .velocities
            .iter()
            .any(|v| !v.x.is_finite() || !v.y.is_finite())
        {
            break;
        }
    }
    let wall = start.elapsed().as_secs_f64();

    let fluid = &world.fluids().as_slice()[0];
    let n = fluid.num_particles();
    let end_speed = fluid
        .velocities
        .iter()
        .map(|v| v.norm() as f64)
        .fold(0.0, f64::max);
    let sim_time = taken as f64 * dt64;
    println!(
        "salva2d particles={n} steps={taken} substeps={substeps} dt={dt64:.4e} t={sim_time:.4e} \
         wall_s={wall:.3} particle_steps_per_s={:.4e} wall_s_per_sim_s={:.4e} \
         xsph={epsilon:.4} gamma={gamma:.4e} max_speed0={max_speed:.4} max_speed={end_speed:.4} \
         deformation={:.4e} finite={}",
        (n * substeps) as f64 / wall,
        wall / sim_time,
        deformation(&fluid.positions),
        end_speed.is_finite(),
    );
}
