//! One full projection step of a free 2D drop: without surface tension at 10k and 40k particles,
//! with each surface-tension model side by side at 10k, 40k and 160k, and the square droplet;
//! in 3D each model side by side on a cube of 4,096 particles and a ball of 100,000.

use criterion::{Criterion, criterion_group, criterion_main};
use meniscus::case;

#[path = "../tests/common/mod.rs"]
mod common;

/// The allocator the `meniscus` binary runs with.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn drop_case(particles: usize) -> meniscus::case::Case<2> {
    drop_case_with(particles, "none", false)
}

/// The free drop of `particles` particles with the surface-tension `model` (sigma = 0.05 N/m
/// unless `"none"`), at a fixed step of 1 us when `fixed`, so that every model takes the same
/// steps.
fn drop_case_with(particles: usize, model: &str, fixed: bool) -> meniscus::case::Case<2> {
    let radius = 4.8e-3;
    let spacing = radius * (std::f64::consts::PI / particles as f64).sqrt();
    let text = format!(
        r#"
dimension = 2
[fluid]
density = 1000.0
viscosity = 0.1
surface_tension = {sigma}
[particles]
spacing = {spacing:e}
shape = {{ kind = "circle", center = [0.0, 0.0], radius = {radius:e} }}
[surface_tension]
model = "{model}"
[initial_velocity]
kind = "oscillation"
u0 = 0.6
r0 = 1.6e-3
[time]
end = 1.0
{fixed}
"#,
        sigma = if model == "none" { 0.0 } else { 0.05 },
        fixed = if fixed { "fixed_dt = 1e-6" } else { "" },
    );
    case::parse(&text).unwrap().validate::<2>("bench").unwrap()
}

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step_2d_free_drop");
    group.sample_size(10);
    for n in [10_000, 40_000] {
        let case = drop_case(n);
        let mut sim = case.build();
        // A few steps first, so that the pressure solve is warm-started as in a run.
        for _ in 0..3 {
            sim.step().unwrap();
        }
        let label = format!("{}", sim.particles.len());
        group.throughput(criterion::Throughput::Elements(sim.particles.len() as u64));
        group.bench_function(label, |b| b.iter(|| sim.step().unwrap()));
    }
    group.finish();
}

/// The square droplet (paper Section V-A) at R/dx = 20 and 40, one step with each model, side by
/// side: the cost of the RBF reconstruction against Morris CSF and no surface tension.
fn step_by_model(c: &mut Criterion) {
    let mut group = c.benchmark_group("step_square_droplet");
    group.sample_size(10);
    for ratio in [20.0, 40.0] {
        let dx = 6.25e-5;
        let side = (ratio * std::f64::consts::PI.sqrt()).round() * dx;
        for model in ["none", "morris", "rbf"] {
            let case = common::droplet_case(model, dx, &common::square(side), 1.0);
            let mut sim = case.build();
            for _ in 0..3 {
                sim.step().unwrap();
            }
            group.bench_function(format!("R_dx_{ratio}/{model}"), |b| {
                b.iter(|| sim.step().unwrap())
            });
        }
    }
    group.finish();
}

/// The surface-tension path's cost: one step of the free drop with none / morris / rbf side by
/// side, at 10k, 40k and 160k particles.
fn step_surface_tension(c: &mut Criterion) {
    let mut group = c.benchmark_group("step_2d_drop_surface_tension");
    group.sample_size(10);
    for n in [10_000, 40_000, 160_000] {
        for model in ["none", "morris", "rbf"] {
            let mut sim = drop_case_with(n, model, true).build();
            for _ in 0..3 {
                sim.step().unwrap();
            }
            group.throughput(criterion::Throughput::Elements(sim.particles.len() as u64));
            group.bench_function(format!("{n}/{model}"), |b| b.iter(|| sim.step().unwrap()));
        }
    }
    group.finish();
}

/// A 3D liquid body (a cube or a ball, spacing 1e-4 m) with the surface-tension `model`, at a
/// fixed step of 1 us so that every model takes the same steps.
fn body_3d(shape: &str, model: &str) -> meniscus::case::Case<3> {
    let text = format!(
        r#"
dimension = 3
[fluid]
density = 1000.0
viscosity = 0.3
surface_tension = {sigma}
[particles]
spacing = 1.0e-4
shape = {shape}
[surface_tension]
model = "{model}"
[time]
end = 1.0
fixed_dt = 1e-6
"#,
        sigma = if model == "none" { 0.0 } else { 0.05 },
    );
    case::parse(&text).unwrap().validate::<3>("bench").unwrap()
}

/// The 3D surface-tension path: one step with none / morris / rbf side by side, on the cube of
/// 16^3 = 4,096 particles relaxing to a sphere and on a ball of about 100,000 particles
/// (R/dx = 29).
fn step_3d_surface_tension(c: &mut Criterion) {
    let mut group = c.benchmark_group("step_3d_surface_tension");
    group.sample_size(10);
    let shapes = [
        (
            "cube_4096",
            r#"{ kind = "rectangle", center = [0.0, 0.0, 0.0], size = [1.6e-3, 1.6e-3, 1.6e-3] }"#,
        ),
        (
            "ball_100k",
            r#"{ kind = "circle", center = [0.0, 0.0, 0.0], radius = 2.88e-3 }"#,
        ),
    ];
    for (name, shape) in shapes {
        for model in ["none", "morris", "rbf"] {
            let mut sim = body_3d(shape, model).build();
            for _ in 0..3 {
                sim.step().unwrap();
            }
            group.throughput(criterion::Throughput::Elements(sim.particles.len() as u64));
            group.bench_function(format!("{name}/{model}"), |b| {
                b.iter(|| sim.step().unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(
    benches,
    step,
    step_by_model,
    step_surface_tension,
    step_3d_surface_tension
);
criterion_main!(benches);
