//! Colour sampling + data points + fit + evaluation for lattice circles, both solvers.

use criterion::{Criterion, criterion_group, criterion_main};
use meniscus::Vector;
use meniscus::interface::{ReconstructionParams, SolverKind, reconstruct};
use meniscus::layout::Shape;

fn circles(c: &mut Criterion) {
    let mut group = c.benchmark_group("reconstruct_circle");
    group.sample_size(10);
    for ratio in [20.0, 40.0, 80.0, 160.0, 320.0] {
        let pts = Shape::Circle {
            center: Vector::<2>::zeros(),
            radius: ratio,
        }
        .lattice(1.0);
        for (name, solver) in [
            ("adaptive", SolverKind::default()),
            ("global", SolverKind::Global),
            ("local", SolverKind::default_local()),
        ] {
            // The dense solve is O(M^3): past R/dx = 80 one fit takes seconds.
            if name == "global" && ratio > 80.0 {
                continue;
            }
            let mut params = ReconstructionParams::new(1.0);
            params.solver = solver;
            group.bench_function(format!("{name}/R_dx_{ratio}"), |b| {
                b.iter(|| reconstruct(&pts, &params).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, circles);
criterion_main!(benches);
