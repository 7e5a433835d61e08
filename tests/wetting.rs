//! Wetting (`meniscus::walls::wetting`): the surface-tension models beside a wall see the fluid
//! with its images in the wall, so the liquid-solid boundary is no interface, and a drop on a
//! plane relaxes to the cap of the wall's contact angle.

use meniscus::Vector;
use meniscus::interface::{self, Reconstruction, ReconstructionParams};
use meniscus::kernel::{AnyKernel, Kernel};
use meniscus::validate::sessile::{CapInterface, SessileSpec, measure_cap, run_sessile};
use meniscus::walls::Slip;
use meniscus::walls::wetting::{mirror_particles, wetting_images};

/// A rectangle of fluid on the floor: with its mirror particles, and with the images the models
/// see, no particle of the bottom rows away from the two ends is in the interface's band, while
/// without them the bottom row is (the colour of the fluid alone falls to one half on the wall).
#[test]
fn the_mirror_removes_the_liquid_solid_interface() {
    let spec = SessileSpec::new(60.0, "rbf", 1e-4, 600.0, 1e-3);
    let case = spec.case::<2>();
    let walls = case.walls.clone().unwrap();
    let sim = case.build();
    let pos = sim.particles.pos.clone();
    let params = ReconstructionParams::new(spec.dx);
    let half = pos.iter().map(|x| x[0].abs()).fold(0.0, f64::max);
    let bottom: Vec<usize> = (0..pos.len())
        .filter(|&i| pos[i][1] < 2.0 * spec.dx && pos[i][0].abs() < half - 4.0 * spec.dx)
        .collect();
    assert!(bottom.len() > 20);
    let alone = interface::reconstruct(&pos, &params).unwrap();
    let flagged = bottom.iter().filter(|&&i| alone.in_band[i]).count();
    assert!(flagged > bottom.len() / 3, "{flagged} of {}", bottom.len());

    let kernel = AnyKernel::new(params.kernel, params.h, 2);
    let support = kernel.support();
    let images = [
        mirror_particles(&walls, &pos, support),
        wetting_images(&walls, &pos, &kernel, spec.dx * spec.dx, support),
    ];
    for (name, extra) in ["mirror", "images"].iter().zip(images) {
        assert!(extra.iter().all(|y| y[1] < 0.0 && y[1] > -support));
        let mut all = pos.clone();
        all.extend(extra);
        let rec = interface::reconstruct(&all, &params).unwrap();
        let flagged = bottom.iter().filter(|&&i| rec.in_band[i]).count();
        assert_eq!(
            flagged, 0,
            "bottom-row particles in the band with the {name}"
        );
    }
}

/// The measure of the study on lattice caps of the study's angles (the measure, not the solver):
/// the angle of the fitted circle within 2.5 degrees; from 60 degrees up the circle's R within 4%;
/// from 60 to 120 degrees the angle from height and base within 2.5 degrees.
#[test]
fn lattice_caps_measure_their_angles() {
    let dx = 1e-4;
    for angle in [30.0f64, 60.0, 90.0, 120.0, 150.0] {
        let theta = angle.to_radians();
        let r = if angle < 45.0 { 80.0 } else { 25.0 } * dx;
        let yc = -r * theta.cos();
        let n = 90;
        let pos: Vec<Vector<2>> = (-n..n)
            .flat_map(|i| {
                (0..n).map(move |j| Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx))
            })
            .filter(|x| (x - Vector::<2>::new(0.0, yc)).norm() < r)
            .collect();
        let spec = SessileSpec::new(angle, "rbf", dx, pos.len() as f64, 1e-3);
        let case = spec.case::<2>();
        let s = measure_cap(&pos, case.walls.as_ref().unwrap(), &case.reconstruction).unwrap();
        println!(
            "lattice cap {angle}: from H, B {:.2}, fitted {:.2}, R {:.4}",
            s.angle_shape,
            s.angle_fit,
            s.radius_fit / r
        );
        // At 30 degrees the mirrored lens's kink, rounded by the colour over a kernel support,
        // moves the interface's crossing of the wall inward, and the arc above the support is
        // short: 32.3 degrees from H and B, 30.5 from the circle fitted above the support,
        // whose R is 2.2% short.
        // On lattice caps of R/dx = 25 the measure itself is off by up to 2.5 degrees (60
        // degrees: 57.5 from H and B, 58.6 fitted, R 3% long), so it cannot tell the study's
        // bound of 2 degrees apart; the bounds here are the measure's own.
        assert!((s.angle_fit - angle).abs() < 2.5, "{angle}: {s:?}");
        // At 150 degrees the base is 12 spacings: 147.1 from H and B, 149.1 fitted.
        if angle > 45.0 {
            assert!((s.radius_fit / r - 1.0).abs() < 0.04, "{angle}: {s:?}");
        }
        if angle > 45.0 && angle < 135.0 {
            assert!((s.angle_shape - angle).abs() < 2.5, "{angle}: {s:?}");
        }
    }
}

/// The final (from H and B, fitted) angles and the most particles in the wall of `spec`'s run.
fn settle<const D: usize>(spec: SessileSpec) -> (f64, f64, usize)
where
    Reconstruction<D>: CapInterface<D>,
{
    let dir = std::env::temp_dir().join(format!(
        "meniscus_wetting_{D}d_{}_{}_{}_{:?}",
        spec.angle, spec.released_as, spec.cells, spec.slip
    ));
    let r = run_sessile::<D>(&spec, &dir).unwrap();
    let s = r.shape.unwrap();
    println!(
        "{D}D, {} degrees (released as {}, {:?}), R/dx {:.1}: from H, B {:.2}, fitted {:.2}, R {:.4}, p R / sigma {:.3}, {} steps",
        spec.angle,
        spec.released_as,
        spec.slip,
        r.radius / spec.dx,
        s.angle_shape,
        s.angle_fit,
        s.radius_fit / r.radius,
        r.pressure * r.radius / meniscus::validate::sessile::SIGMA,
        r.steps
    );
    (s.angle_shape, s.angle_fit, r.in_walls)
}

/// Drops on no-slip walls of 60 and 120 degrees (R/dx 20 and 10), released as rectangles of
/// the cap's base, settle within 3 degrees of the wall's angle by their height and base, and no
/// particle enters the wall. Measured 59.8 and 119.0; the measure itself reads lattice caps of
/// this size up to 2 degrees off (`lattice_caps_measure_their_angles`), so the bound is the
/// measure's error and one degree.
#[test]
fn drops_settle_at_the_walls_contact_angle() {
    let (a60, _, w60) = settle::<2>(SessileSpec::new(60.0, "rbf", 2e-4, 240.0, 0.1));
    let (a120, _, w120) = settle::<2>(SessileSpec::new(120.0, "rbf", 2e-4, 240.0, 0.1));
    assert_eq!((w60, w120), (0, 0));
    assert!((a60 - 60.0).abs() < 3.0, "60: {a60}");
    assert!((a120 - 120.0).abs() < 3.0, "120: {a120}");
}

/// The contact line moves to the wall's angle: a drop released as the half disc's rectangle on a
/// free-slip wall of 60 degrees spreads from 90 degrees to within 4 degrees of 60 in 0.1 s
/// (measured 57.3), no particle in the wall.
#[test]
fn a_released_drop_spreads_to_the_walls_angle() {
    let spec = SessileSpec {
        released_as: 90.0,
        slip: Slip::FreeSlip,
        ..SessileSpec::new(60.0, "rbf", 2e-4, 240.0, 0.1)
    };
    let (a, _, in_walls) = settle::<2>(spec);
    assert_eq!(in_walls, 0);
    assert!((a - 60.0).abs() < 4.0, "{a}");
}

/// A drop on a no-slip wall of 90 degrees, released as a rectangle of the half disc's base,
/// relaxes to the half disc: its angle within 2 degrees of 90 (the bound), no particle in
/// the wall. Measured 88.2 degrees at R/dx 12.6 and 89.5 at R/dx 22.7 (t = 0.05 s); with the
/// images one support deep 91.8 and 92.6 ([`meniscus::walls::wetting::IMAGE_DEPTH`]).
#[test]
fn a_drop_on_a_wall_of_ninety_degrees_is_a_half_disc() {
    for (dx, cells) in [(2e-4, 240.0), (1e-4, 800.0)] {
        let (a, _, in_walls) = settle::<2>(SessileSpec::new(90.0, "rbf", dx, cells, 0.05));
        assert_eq!(in_walls, 0);
        assert!((a - 90.0).abs() < 2.0, "{a}");
    }
}

/// The measure on 3D lattice caps (the measure, not the solver). At 90 degrees the angle from the
/// volume on the base is within 1 degree at R/dx 6 (the 3D test's size; 90.18) and 10 (89.91);
/// at R/dx 10 the fitted sphere's within 2 degrees at 60, 90 and 120 (59.18, 90.23, 118.34).
/// Printed, not held: the height and base (85.9 at R/dx 6, 90 degrees; 63.2 and 115.9 at R/dx
/// 10), and any measure of a cap three spacings high (R/dx 6, 60 degrees: the mirrored lens's
/// kink moves the wall crossing inward, the base reads 10% short, and no arc lies a support up).
#[test]
fn lattice_caps_3d_measure_their_angles() {
    let dx = 1e-4;
    for (r_dx, angle, held) in [
        (6.0, 60.0f64, false),
        (6.0, 90.0, true),
        (6.0, 120.0, false),
        (10.0, 60.0, true),
        (10.0, 90.0, true),
        (10.0, 120.0, true),
    ] {
        let theta = angle.to_radians();
        let r = r_dx * dx;
        let zc = -r * theta.cos();
        let n = 2 * r_dx as i64 + 2;
        let pos: Vec<Vector<3>> = (-n..n)
            .flat_map(|i| (-n..n).flat_map(move |j| (0..n).map(move |k| (i, j, k))))
            .map(|(i, j, k)| Vector::<3>::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * dx)
            .filter(|x| (x - Vector::<3>::new(0.0, 0.0, zc)).norm() < r)
            .collect();
        let spec = SessileSpec::new(angle, "rbf", dx, pos.len() as f64, 1e-3);
        let case = spec.case::<3>();
        let s = measure_cap(&pos, case.walls.as_ref().unwrap(), &case.reconstruction).unwrap();
        println!(
            "3D lattice cap R/dx {r_dx}, {angle}: from H, B {:.2}, from V, B {:.2}, fitted {:.2}, R {:.4}",
            s.angle_shape,
            s.angle_volume,
            s.angle_fit,
            s.radius_fit / r
        );
        if held {
            if angle == 90.0 {
                assert!(
                    (s.angle_volume - angle).abs() < 1.0,
                    "{r_dx} {angle}: {s:?}"
                );
            }
            if r_dx == 10.0 {
                assert!((s.angle_fit - angle).abs() < 2.0, "{r_dx} {angle}: {s:?}");
            }
        }
    }
}

/// A 3D drop on a no-slip wall of 90 degrees, released as a box of the hemisphere's base and
/// volume (R/dx 6), settles within 3 degrees of the wall's angle (the 3D bound) by the
/// angle of its volume on its base (the measure good to 1 degree on lattice caps of this size),
/// its pressure within 5% of `2 sigma / R`, no particle in the wall. Measured 90.32 degrees and
/// 1.039 (84.65 from height and base, which read 85.9 on the lattice hemisphere).
#[test]
fn a_3d_drop_settles_at_the_walls_angle() {
    let spec = SessileSpec::new(90.0, "rbf", 3e-4, 450.0, 0.1);
    let dir = std::env::temp_dir().join("meniscus_wetting_3d_90");
    let r = run_sessile::<3>(&spec, &dir).unwrap();
    let s = r.shape.unwrap();
    let jump = r.pressure * r.radius / (2.0 * meniscus::validate::sessile::SIGMA);
    println!(
        "3D, 90 degrees, R/dx {:.1}: from H, B {:.2}, from V, B {:.2}, fitted {:.2}, R {:.4}, p / (2 sigma / R) {jump:.3}, {} steps",
        r.radius / spec.dx,
        s.angle_shape,
        s.angle_volume,
        s.angle_fit,
        s.radius_fit / r.radius,
        r.steps
    );
    assert_eq!(r.in_walls, 0);
    assert!((s.angle_volume - 90.0).abs() < 3.0, "{s:?}");
    assert!((jump - 1.0).abs() < 0.05, "{jump}");
}

/// A lattice half disc of R/dx 20 at rest on a no-slip wall of 90 degrees, one step: where the
/// images are the mirror, the fluid with its images is a lattice disc, so the curvature beside
/// the contact line is within 25% of `1 / R` on the row at the wall and 5% on the next, and the
/// step lifts the drop by little. Measured 1.11-1.18 and 1.005-1.017 times `1 / R` (2.1-2.9
/// and 1.4-1.5 with images one support deep), the vertical acceleration summed over the drop 3.9
/// `sigma / (rho R dx)` (24.9), no particle in the wall.
#[test]
fn a_half_disc_at_rest_has_its_curvature_at_the_contact_line() {
    let (dx, r_dx) = (1e-4, 20.0);
    let r = r_dx * dx;
    let spec = SessileSpec::new(
        90.0,
        "rbf",
        dx,
        0.5 * std::f64::consts::PI * r_dx * r_dx,
        0.05,
    );
    let mut sim = spec.case::<2>().build();
    let pos = interface::shapes::lattice_particles::<2>(|x| x[1] > 0.0 && x.norm() < r, r, dx);
    let vel = vec![Vector::<2>::zeros(); pos.len()];
    sim.particles = meniscus::particles::Particles::new(pos, vel, 1000.0, dx);
    let info = sim.step().unwrap();
    assert_eq!(info.in_walls, 0);
    let scale = meniscus::validate::sessile::SIGMA / (1000.0 * r * dx);
    let lift: f64 = sim.particles.vel.iter().map(|v| v[1]).sum::<f64>() / info.dt / scale;
    let mut worst = [0.0f64; 2];
    for (x, k) in sim.particles.pos.iter().zip(&sim.particles.curvature) {
        if x[1] < 2.0 * dx && x[0].abs() > r - 2.0 * dx {
            println!(
                "({:.2}, {:.2}) dx: kappa R = {:.3}",
                x[0] / dx,
                x[1] / dx,
                k * r
            );
            let row = (x[1] / dx) as usize;
            worst[row] = worst[row].max((k * r - 1.0).abs());
        }
    }
    println!(
        "largest error {:.3} (row at the wall), {:.3} (next); vertical acceleration over the drop {lift:.2} sigma / (rho R dx)",
        worst[0], worst[1]
    );
    assert!(worst[0] < 0.25 && worst[1] < 0.05, "{worst:?}");
    assert!(lift.abs() < 8.0, "{lift}");
}
