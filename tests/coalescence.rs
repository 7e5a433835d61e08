//! Two drops that touch merge into one: no blow-up, one interface, the kinetic energy rings down
//! and the pressure settles at Laplace's jump of the merged drop.

use meniscus::validate::{coalescence_case, merge};
use meniscus::{ReconstructionParams, reconstruct};

/// Two drops of R/dx = 8 (merged R/dx = 11.3): the rbf run holds through the merger, ends with one
/// interface, its kinetic energy at the end below 1% of its peak, its pressure jump within 5% of
/// `sigma / R` with R from the conserved area (a lone static drop at R/dx = 10-15: +3.4 to +2.2%).
#[test]
fn touching_drops_merge_into_one_at_the_laplace_jump() {
    let dx = 6.25e-5;
    let case = coalescence_case("rbf", 8.0 * dx, dx, 1.0e-2);
    let dir = std::env::temp_dir().join("meniscus_coalescence_test");
    let m = merge(&case, &[1.0e-2], &dir).expect("the merger holds");
    let peak = m.kinetic_energy.iter().map(|k| k.1).fold(0.0, f64::max);
    let last = m.kinetic_energy.last().unwrap().1;
    let err = (m.pressure - m.laplace) / m.laplace;
    let (_, pos) = m.snapshots.last().expect("the final particles");
    let rec = reconstruct(pos, &ReconstructionParams::new(dx)).expect("reconstruction");
    eprintln!(
        "coalescence R/dx 8: {} steps, KE end/peak {:.2e}, pressure {:.2} Pa vs {:.2} Pa ({:+.2}%), largest centre pressure {:.0} Pa, {} interface(s)",
        m.steps,
        last / peak,
        m.pressure,
        m.laplace,
        100.0 * err,
        m.peak_pressure,
        rec.interfaces
    );
    assert_eq!(rec.interfaces, 1);
    assert!(last < 0.01 * peak, "kinetic energy {last} of peak {peak}");
    assert!(err.abs() < 0.05, "pressure jump error {err}");
}

/// Overlapping drops are refused with one line naming the field.
#[test]
fn overlapping_drops_are_refused() {
    let text = r#"
dimension = 2
[fluid]
density = 1000.0
viscosity = 0.1
surface_tension = 0.05
[particles]
spacing = 6.25e-5
shape = { kind = "circle", center = [0.0, 0.0], radius = 5e-4 }
also = [{ kind = "circle", center = [8e-4, 0.0], radius = 5e-4 }]
[time]
end = 1e-3
"#;
    let e = meniscus::case::parse(text)
        .and_then(|c| c.validate::<2>("overlap"))
        .expect_err("overlapping drops");
    let msg = e.to_string();
    assert!(
        msg.contains("particles.also[0] overlaps particles.shape") && !msg.contains('\n'),
        "{msg}"
    );
}
