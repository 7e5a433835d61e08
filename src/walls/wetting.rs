//! Wetting: the surface-tension models beside solid walls, and the contact angle.
//!
//! Two parts, each with its reason:
//!
//! - **Mirror particles.** The colour of the fluid alone falls to one half on the wall's surface,
//!   so a model that sees only the fluid takes the liquid-solid boundary for an interface and
//!   pulls the drop off the wall (a drop on a plane balls up, towards 180 degrees). The models
//!   therefore see the fluid together with its mirror image through each wall's surface within
//!   the kernel support ([`mirror_particles`]): the liquid-solid boundary is then no interface,
//!   and the liquid-gas interface continues through the wall as its mirror image. Where it meets
//!   the wall at `theta_d` the mirrored set has a kink, whose curvature pulls the contact line
//!   inward along the wall with `sigma cos(theta_d)` per unit length of contact line: the pull of
//!   the liquid-gas interface on the contact line, so that the mirror alone is a wall of 90
//!   degrees.
//! - **Young's force.** The solid's own share, `sigma_sg - sigma_sl = sigma cos(theta)` per unit
//!   length of contact line along the wall, outward ([`add_contact_line_force`]), makes the balance
//!   at the contact line Young's, `cos(theta_d) = cos(theta)`. It is spread over the contact line
//!   by the colour gradient's tangential part and a weight in the distance to the wall that
//!   integrates to one, so that its total does not depend on the resolution or on the angle at
//!   which the interface meets the wall.

use super::Walls;
use crate::Vector;
use crate::neighbors::NeighborList;
use crate::particles::Particles;
use crate::surface_tension::{SurfaceForce, SurfaceTension};
use rayon::prelude::*;

/// The mirror images of the fluid particles `pos` through the surface of every wall within
/// `reach` of them (a particle near two walls also gets its image through both, so that a
/// corner is filled), each kept only where it lies inside a wall's solid.
pub fn mirror_particles<const D: usize>(
    walls: &Walls<D>,
    pos: &[Vector<D>],
    reach: f64,
) -> Vec<Vector<D>> {
    let images: Vec<Vec<Vector<D>>> = pos
        .par_iter()
        .map(|x| {
            let near: Vec<(f64, Vector<D>)> = walls
                .walls
                .iter()
                .filter_map(|w| {
                    let d = w.shape.signed_distance(x);
                    (d >= 0.0 && d < reach).then(|| (d, w.shape.normal(x)))
                })
                .collect();
            let mut out = Vec::with_capacity(near.len() + 1);
            for (a, (d, n)) in near.iter().enumerate() {
                let image = x - n * (2.0 * d);
                out.push(image);
                for (e, m) in &near[a + 1..] {
                    out.push(image - m * (2.0 * e));
                }
            }
            out.retain(|y| walls.signed_distance(y) < 0.0);
            out
        })
        .collect();
    images.into_iter().flatten().collect()
}

/// The weight in the distance `d` to the wall that spreads the contact line's force over the
/// fluid: `2 (L - d) / L^2` within `L` of the wall, which integrates to one over `d > 0` and
/// whose midpoint sum over particle rows a spacing apart is one too when `L` is a whole number of
/// spacings.
fn contact_weight(d: f64, width: f64) -> f64 {
    if (0.0..width).contains(&d) {
        2.0 * (width - d) / (width * width)
    } else {
        0.0
    }
}

/// Young's force at the contact line (the module's second part), added to `force`: on every
/// band particle (one with a normal) within `width` of a wall, the acceleration
/// `chi sigma cos(theta) w(d_i) t_i / rho`, with `t_i` the tangential part of `-grad C` at the
/// particle (along the wall, out of the liquid), `d_i` its distance to the nearest wall, `theta`
/// that wall's contact angle and `w` of width `width`. Across the contact line
/// `int |dC/dt| dt` is one whatever the angle of the interface, so the force per unit length of
/// contact line is `sigma cos(theta)`; `chi` is the one-phase correction of the CSF force, since
/// the fluid carries only its own side of the colour's gradient.
///
/// The part of that acceleration along the particle's normal also enters its jump (`-chi sigma
/// cos(theta) w |n_t|^2`, `n_t` the normal's tangential part), so that the surface pressure of
/// the projection balances it as it balances the curvature's force. Without that, the force on
/// the contact line's free-surface particles, where the pressure is held, meets nothing that
/// holds it: a drop of 60 degrees sheds single particles along the wall from its contact lines.
pub fn add_contact_line_force<const D: usize>(
    walls: &Walls<D>,
    pos: &[Vector<D>],
    sigma: f64,
    rho: f64,
    width: f64,
    force: &mut SurfaceForce<D>,
) {
    let chi = force.chi;
    let SurfaceForce {
        accel,
        jump,
        normal,
        colour_gradient,
        ..
    } = force;
    accel
        .par_iter_mut()
        .zip(jump.par_iter_mut())
        .zip(
            pos.par_iter()
                .zip(normal.par_iter().zip(colour_gradient.par_iter())),
        )
        .for_each(|((a, j), (x, (nrm, g)))| {
            if nrm.norm_squared() < 0.25 {
                return;
            }
            let nearest = walls
                .walls
                .iter()
                .map(|w| (w.shape.signed_distance(x), w))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let Some((d, wall)) = nearest else {
                return;
            };
            let weight = contact_weight(d, width);
            let cos = wall.contact_angle.cos();
            if weight == 0.0 || cos.abs() < 1e-12 {
                return;
            }
            let nw = wall.shape.normal(x);
            let t = -g + nw * g.dot(&nw);
            let nt = nrm - nw * nrm.dot(&nw);
            let scale = chi * sigma * cos * weight;
            *a += t * (scale / rho);
            *j -= scale * nt.norm_squared();
        });
}

/// The surface-tension force on fluid beside walls: `model` on the fluid and its mirror
/// particles ([`mirror_particles`], within `reach`, the kernel support), cut back to the fluid,
/// plus Young's force at the contact line ([`add_contact_line_force`], spread over `width`).
/// Without a mirror particle (no fluid near a wall) it is the model on the fluid alone, with the
/// step's neighbour list `nl`.
pub fn surface_force_with_walls<const D: usize>(
    model: &mut dyn SurfaceTension<D>,
    particles: &Particles<D>,
    nl: &NeighborList<D>,
    walls: &Walls<D>,
    reach: f64,
    width: f64,
    out: &mut SurfaceForce<D>,
) -> Result<(), String> {
    let mirrors = mirror_particles(walls, &particles.pos, reach);
    if mirrors.is_empty() || model.sigma() == 0.0 {
        return model.compute(particles, nl, out);
    }
    let n = particles.len();
    let mut pos = Vec::with_capacity(n + mirrors.len());
    pos.extend_from_slice(&particles.pos);
    pos.extend(mirrors);
    let with_mirrors = Particles {
        pos,
        mass: particles.mass,
        rho0: particles.rho0,
        ..Particles::default()
    };
    // The step's list is of the fluid alone; the models search the mirrored set themselves.
    model.compute(&with_mirrors, nl, out)?;
    out.truncate(n);
    add_contact_line_force(
        walls,
        &particles.pos,
        model.sigma(),
        particles.rho0,
        width,
        out,
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walls::{Slip, Wall, WallShape};

    fn floor(angle_deg: f64, dx: f64) -> Walls<2> {
        let wall = Wall {
            shape: WallShape::Plane {
                point: Vector::<2>::zeros(),
                normal: Vector::<2>::new(0.0, 1.0),
            },
            slip: Slip::NoSlip,
            contact_angle: angle_deg.to_radians(),
        };
        let bounds = [Some((
            Vector::<2>::new(-1.0, -1.0),
            Vector::<2>::new(1.0, 0.0),
        ))];
        Walls::new(vec![wall], &bounds, dx, 3.0 * dx).unwrap()
    }

    #[test]
    fn mirrors_fill_the_support_below_the_fluid_and_nothing_else() {
        let dx = 0.05;
        let walls = floor(90.0, dx);
        let fluid: Vec<Vector<2>> = (0..10)
            .flat_map(|i| {
                (0..10).map(move |j| Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx))
            })
            .collect();
        let m = mirror_particles(&walls, &fluid, 3.0 * dx);
        // three rows of ten within the support, each mirrored below the floor
        assert_eq!(m.len(), 30);
        assert!(m.iter().all(|y| y[1] < 0.0 && y[1] > -3.0 * dx));
    }

    #[test]
    fn the_weight_sums_to_one_over_rows() {
        let dx = 0.1;
        for rows in [2, 3, 4] {
            let width = rows as f64 * dx;
            let s: f64 = (0..rows + 2)
                .map(|k| contact_weight((k as f64 + 0.5) * dx, width) * dx)
                .sum();
            assert!((s - 1.0).abs() < 1e-12, "{rows} rows: {s}");
        }
    }
}
