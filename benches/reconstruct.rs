//! Reconstruction of lattice circles, R/dx 20 to 640: the whole `reconstruct` (colour sampling +
//! data points + fit + evaluation) and the fit stage alone against the number of data points `M`,
//! for each solver.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use meniscus::Vector;
use meniscus::interface::{ReconstructionParams, SolverKind, fit_data, reconstruct};
use meniscus::layout::Shape;

/// The allocator the `meniscus` binary runs with.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

type Solver = (&'static str, fn() -> SolverKind);

const SOLVERS: [Solver; 3] = [
    ("adaptive", SolverKind::default),
    ("global", || SolverKind::Global),
    ("local", SolverKind::default_local),
];

/// The dense solve is O(M^3): past R/dx = 80 one fit takes seconds.
fn skip(name: &str, ratio: f64) -> bool {
    name == "global" && ratio > 80.0
}

fn circle(ratio: f64) -> Vec<Vector<2>> {
    Shape::Circle {
        center: Vector::<2>::zeros(),
        radius: ratio,
    }
    .lattice(1.0)
}

fn whole(c: &mut Criterion) {
    let mut group = c.benchmark_group("reconstruct_circle");
    group.sample_size(10);
    for ratio in [20.0, 40.0, 80.0, 160.0, 320.0, 640.0] {
        let pts = circle(ratio);
        for (name, solver) in SOLVERS {
            if skip(name, ratio) {
                continue;
            }
            let mut params = ReconstructionParams::new(1.0);
            params.solver = solver();
            group.bench_function(format!("{name}/R_dx_{ratio}"), |b| {
                b.iter(|| reconstruct(&pts, &params).unwrap())
            });
        }
    }
    group.finish();
}

fn fit_only(c: &mut Criterion) {
    let mut group = c.benchmark_group("fit_circle");
    group.sample_size(10);
    for ratio in [20.0, 40.0, 80.0, 160.0, 320.0, 640.0] {
        let pts = circle(ratio);
        let rec = reconstruct(&pts, &ReconstructionParams::new(1.0)).unwrap();
        let m = rec.data_points.len();
        for (name, solver) in SOLVERS {
            if skip(name, ratio) {
                continue;
            }
            let mut params = ReconstructionParams::new(1.0);
            params.solver = solver();
            group.bench_with_input(BenchmarkId::new(name, format!("M_{m}")), &rec, |b, rec| {
                b.iter(|| fit_data(&rec.data_points, &rec.data_values, &params).unwrap())
            });
        }
    }
    group.finish();
}

/// The reconstruction as the solver calls it: the colour at the particles from a neighbour list,
/// the solver's tangential spacing of 0.5 dx, the default fit.
fn with_neighbors(c: &mut Criterion) {
    use meniscus::interface::{Placement, reconstruct_with_neighbors};
    use meniscus::kernel::{AnyKernel, KernelKind};
    use meniscus::neighbors::{Domain, NeighborList};
    let mut group = c.benchmark_group("reconstruct_with_neighbors");
    group.sample_size(10);
    for ratio in [20.0, 40.0, 113.0] {
        let pts = circle(ratio);
        let kernel = AnyKernel::new(KernelKind::Quintic, 1.0, 2);
        let nl = NeighborList::build(&pts, &kernel, &Domain::Free);
        let params = ReconstructionParams {
            placement: Placement::Normal {
                tangential_spacing: 0.5,
                offset: 0.5,
                sampled_values: false,
            },
            ..ReconstructionParams::new(1.0)
        };
        group.bench_function(format!("N_{}", pts.len()), |b| {
            b.iter(|| reconstruct_with_neighbors(&pts, &nl, &params).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, whole, fit_only, with_neighbors);
criterion_main!(benches);
