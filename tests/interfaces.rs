//! Several interfaces in one particle set: neighbouring drops, an annulus, a drop with a bubble
//! and films thinner than the kernel support, each interface reconstructed on its own.

use meniscus::Vector;
use meniscus::interface::shapes::{Boundary, PolarDrop, region_errors, region_particles};
use meniscus::{ReconstructionParams, reconstruct};

/// Two interfaces fitted, none flagged, and each with a band of more than `band` particles and an
/// error within 1% RMS and 2% at any particle.
fn assert_two_clean_interfaces(
    (errs, interfaces, flagged): &(Vec<(f64, f64, usize)>, usize, usize),
    band: usize,
) {
    assert_eq!(*interfaces, 2);
    assert_eq!(*flagged, 0);
    for e in errs {
        assert!(e.2 > band, "band of {} particles", e.2);
        assert!(e.0 < 0.01 && e.1 < 0.02, "rms {} max {}", e.0, e.1);
    }
}

/// Reconstructs the lattice filling of `parts` (dx = 1) and returns each boundary's
/// `(rms, max, count)` relative error, the number of interfaces fitted and of flagged particles.
fn measure(parts: &[Boundary]) -> (Vec<(f64, f64, usize)>, usize, usize) {
    let p = region_particles(parts, 1.0);
    let rec = reconstruct(&p, &ReconstructionParams::new(1.0)).expect("reconstruction");
    let errs = region_errors(&rec.eval_points, &rec.kappa, &rec.in_band, parts);
    let flagged = rec.unresolved.iter().filter(|&&u| u).count();
    (errs, rec.interfaces, flagged)
}

fn off(x: f64, y: f64) -> Vector<2> {
    // Off the lattice's symmetry lines, so that the two drops are not mirror images.
    Vector::<2>::new(x + 0.13, y + 0.21)
}

#[test]
fn neighbouring_drops_are_reconstructed_as_lone_drops() {
    let r = 20.0;
    let (lone, _, _) = measure(&[Boundary::drop(PolarDrop::circle(r), off(0.0, 0.0))]);
    for gap in [1.0, 2.0, 3.0, 4.0] {
        let c = r + 0.5 * gap;
        let parts = [
            Boundary::drop(PolarDrop::circle(r), off(-c, 0.0)),
            Boundary::drop(PolarDrop::circle(r), off(c, 0.0)),
        ];
        let m = measure(&parts);
        let (errs, interfaces, flagged) = &m;
        eprintln!(
            "two drops R/dx {r}, {gap} dx apart: {interfaces} interfaces, {flagged} flagged, rms {:.2}% / {:.2}% (lone drop {:.2}%), max {:.2}% / {:.2}%",
            100.0 * errs[0].0,
            100.0 * errs[1].0,
            100.0 * lone[0].0,
            100.0 * errs[0].1,
            100.0 * errs[1].1
        );
        assert_two_clean_interfaces(&m, 200);
    }
}

#[test]
fn annulus_and_bubble_have_two_interfaces_with_their_own_sign() {
    for (outer, inner, at) in [
        (30.0, 15.0, off(0.0, 0.0)),
        (40.0, 15.0, off(0.0, 0.0)),
        (30.0, 10.0, off(8.0, 5.0)),
    ] {
        let parts = [
            Boundary::drop(PolarDrop::circle(outer), off(0.0, 0.0)),
            Boundary::hole(PolarDrop::circle(inner), at),
        ];
        let m = measure(&parts);
        let (errs, interfaces, flagged) = &m;
        eprintln!(
            "drop R/dx {outer} with a hole of {inner} at {:.1},{:.1}: {interfaces} interfaces, {flagged} flagged, rms outer {:.2}% inner {:.2}%, max {:.2}% / {:.2}%",
            at.x,
            at.y,
            100.0 * errs[0].0,
            100.0 * errs[1].0,
            100.0 * errs[0].1,
            100.0 * errs[1].1
        );
        assert_two_clean_interfaces(&m, 100);
    }
}

/// A ring whose two interfaces lie within the kernel support of each other is flagged where
/// they do; a thicker one is not.
#[test]
fn interfaces_within_the_kernel_support_are_flagged() {
    let ring = |inner: f64| {
        measure(&[
            Boundary::drop(PolarDrop::circle(30.0), off(0.0, 0.0)),
            Boundary::hole(PolarDrop::circle(inner), off(0.0, 0.0)),
        ])
    };
    let (errs, interfaces, flagged) = ring(27.0);
    eprintln!(
        "ring 30/27: {interfaces} interfaces, {flagged} flagged, rms {:.2}% / {:.2}%",
        100.0 * errs[0].0,
        100.0 * errs[1].0
    );
    assert_eq!(interfaces, 2);
    assert!(flagged > 300, "{flagged} flagged");
    let (_, _, thick) = ring(20.0);
    assert_eq!(thick, 0);
}

/// A line of particles next to a drop has no interior: it is flagged, and the drop is still
/// reconstructed.
#[test]
fn a_sliver_beside_a_drop_is_flagged_and_the_drop_kept() {
    let drop = Boundary::drop(PolarDrop::circle(20.0), off(0.0, 0.0));
    let mut p = region_particles(std::slice::from_ref(&drop), 1.0);
    let sliver: Vec<Vector<2>> = (0..15)
        .map(|i| Vector::<2>::new(25.5, i as f64 - 7.0))
        .collect();
    p.extend(&sliver);
    let rec = reconstruct(&p, &ReconstructionParams::new(1.0)).expect("reconstruction");
    let n = p.len();
    let flagged_sliver = (n - sliver.len()..n).filter(|&i| rec.unresolved[i]).count();
    let in_band_sliver = (n - sliver.len()..n).filter(|&i| rec.in_band[i]).count();
    let errs = region_errors(&rec.eval_points, &rec.kappa, &rec.in_band, &[drop]);
    eprintln!(
        "drop with a sliver: {flagged_sliver} of {} sliver particles flagged, drop rms {:.2}%",
        sliver.len(),
        100.0 * errs[0].0
    );
    assert_eq!(flagged_sliver, sliver.len());
    assert_eq!(in_band_sliver, 0);
    assert!(errs[0].0 < 0.01);
}
