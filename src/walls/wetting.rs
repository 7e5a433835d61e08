//! Wetting: the surface-tension models beside solid walls, and the contact angle.
//!
//! The colour of the fluid alone falls to one half on a wall's surface, so a model that sees only
//! the fluid takes the liquid-solid boundary for an interface and pulls the drop off the wall (a
//! drop on a plane balls up, towards 180 degrees). The models therefore see the fluid together
//! with images in the walls' solid ([`wetting_images`]): the boundary particles that the liquid,
//! continued through the wall, covers. Away from the contact line the continuation is the mirror
//! image, so the liquid-solid boundary is no interface. Near it the continuation is the fluid
//! reflected through the plane that holds the contact line and the interface's normal at the
//! wall's angle ([`ContactPoint`]): an interface meeting the wall at that angle continues through
//! it as itself, with no kink, and one meeting it at another angle has a kink whose curvature turns
//! the contact line towards the wall's angle. The angle is then a property of the fitted
//! interface's shape, not of an added force, so the equilibrium does not depend on how the model
//! rounds a kink, and both models (`rbf` and `morris`) see the same continuation.

use super::Walls;
use crate::Vector;
use crate::kernel::{AnyKernel, Kernel};
use crate::neighbors::{CellGrid, NeighborList};
use crate::particles::Particles;
use crate::surface_tension::{SurfaceForce, SurfaceTension, compute_beside};
use rayon::prelude::*;

/// The mirror images of the fluid particles `pos` in every wall within `reach` of them
/// ([`WallShape::mirror_images`](super::WallShape::mirror_images): each solid point beside the
/// fluid covered once, a shape's own corners included; a particle near two walls also gets its
/// image through both, so that the corner between them is filled), each kept only where it lies
/// inside a wall's solid.
pub fn mirror_particles<const D: usize>(
    walls: &Walls<D>,
    pos: &[Vector<D>],
    reach: f64,
) -> Vec<Vector<D>> {
    let images: Vec<Vec<Vector<D>>> = pos
        .par_iter()
        .map(|x| {
            let near: Vec<(usize, f64, Vector<D>)> = walls
                .walls
                .iter()
                .enumerate()
                .filter_map(|(k, w)| {
                    let d = w.shape.signed_distance(x);
                    (d >= 0.0 && d < reach).then(|| (k, d, w.shape.normal(x)))
                })
                .collect();
            let mut out = Vec::with_capacity(near.len() + 1);
            for (a, (k, d, n)) in near.iter().enumerate() {
                out.extend(walls.walls[*k].shape.mirror_images(x, reach));
                let image = x - n * (2.0 * d);
                for (_, e, m) in &near[a + 1..] {
                    out.push(image - m * (2.0 * e));
                }
            }
            out.retain(|y| walls.signed_distance(y) < 0.0);
            out
        })
        .collect();
    let mut all: Vec<Vector<D>> = images.into_iter().flatten().collect();
    // A point of a wall's medial axis (on a lattice, a row of them) is the image of one fluid
    // particle through each of its nearest faces: it is kept once.
    let quantum = 1e-9 * reach;
    all.par_sort_by_cached_key(|y| -> [i64; D] {
        std::array::from_fn(|i| (y[i] / quantum).round() as i64)
    });
    all.dedup_by(|a, b| (*a - *b).norm() < quantum);
    all
}

/// Where the liquid-gas interface meets a wall, and the reflection that continues it through the
/// wall at the wall's contact angle.
#[derive(Clone, Copy, Debug)]
pub struct ContactPoint<const D: usize> {
    /// The point on the wall's surface where the interface (the colour's half level) meets it.
    pub point: Vector<D>,
    /// The interface's outward normal at the wall's angle, `n_w cos(theta) + t sin(theta)`, with
    /// `n_w` the wall's normal (into the fluid) and `t` the direction along the wall out of the
    /// liquid.
    pub normal: Vector<D>,
    /// The normal of the plane of reflection: the interface's tangent at the wall's angle,
    /// `n_w sin(theta) - t cos(theta)`. The plane holds `point` and `normal`.
    pub tangent: Vector<D>,
    /// The wall it lies on, and that wall's normal `n_w` there (into the fluid): a boundary
    /// particle is continued through the contact points of its own face only, not through those
    /// on the far face of a thin plate.
    pub wall: usize,
    pub wall_normal: Vector<D>,
}

impl<const D: usize> ContactPoint<D> {
    /// `x` reflected through the plane through the contact point normal to `tangent`: an
    /// interface that meets the wall at the wall's angle continues through it as itself (a
    /// circular cap as its own circle), one at another angle with a kink of twice the
    /// difference.
    pub fn reflect(&self, x: &Vector<D>) -> Vector<D> {
        x - self.tangent * (2.0 * (x - self.point).dot(&self.tangent))
    }
}

/// How deep the images reach below a wall of 90 degrees, in kernel supports; the walls are
/// filled to this depth where the case has surface tension.
///
/// Why: the images end where they stop, and their lower edge is an interface of the fluid and
/// its images like any other. One support below the wall it meets the continued cap in a corner
/// a support from the contact line, and the fit there bends towards it: on a lattice half disc of
/// R/dx 20 on a wall of 90 degrees the curvature of the two rows at the wall beside the contact
/// line reads 2.1-2.9 and 1.4-1.5 times `1 / R` with images one support deep, 1.11-1.18 and
/// 1.005-1.017 with two, and the pressure there up to 4.1 times `sigma / R` where it is 1, which
/// lifted the drop's edge. A drop on a no-slip wall of 90 degrees (R/dx 22.7, t = 0.05 s) settled
/// at 92.6 degrees with one support and at 89.5 with two; on a free-slip wall (R/dx 12.6,
/// t = 0.1 s) at 96.5 and 90.3. At 90 degrees the continuation is the mirror at any depth. At
/// other angles it is the reflection through the contact point's plane, exact only for a cap at
/// the wall's angle, and two supports deep it did worse: a drop of 60 degrees (R/dx 19.7) settled
/// at 52.9 degrees (59.8 with one support), and a rectangle released on a free-slip wall of 120
/// degrees blew up at t = 0.014 s, though drops released as their caps settled nearer their
/// angles (119.2 at 120, 146.1 at 150, against 119.0 and 142.0). Why the 60-degree drop spreads
/// is not known: the points whose reflection stays in the solid, where the continuation is the
/// interface's tangent line, all lie under the drop, and bending that line with the drop's
/// curvature changed no image. So only walls of 90 degrees reach deeper.
pub const IMAGE_DEPTH: f64 = 2.0;

/// The depth below a wall of contact angle `angle` (radians) within which its boundary
/// particles may be images ([`IMAGE_DEPTH`]).
fn image_depth(angle: f64, support: f64) -> f64 {
    if (angle - std::f64::consts::FRAC_PI_2).abs() < 1e-9 {
        IMAGE_DEPTH * support
    } else {
        support
    }
}

/// The smallest tangential part of the interface's normal, `sin(theta_d)`, at which a particle's
/// interface is extended to the wall for a contact point: nearer to a film along the wall the
/// crossing is ill-conditioned.
const MIN_CROSSING_SINE: f64 = 0.3;

/// The colour `C = sum_j V W(x - x_j)` of the fluid and its mirror images, and its gradient,
/// anywhere.
struct Colour<'a, const D: usize> {
    points: Vec<Vector<D>>,
    grid: CellGrid<D>,
    kernel: &'a AnyKernel,
    volume: f64,
}

impl<'a, const D: usize> Colour<'a, D> {
    /// The colour of the fluid `pos` with its mirror images through `walls` within `reach`.
    fn of_fluid_and_mirrors(
        walls: &Walls<D>,
        pos: &[Vector<D>],
        kernel: &'a AnyKernel,
        volume: f64,
        reach: f64,
    ) -> Self {
        let mut points = pos.to_vec();
        points.extend(mirror_particles(walls, pos, reach));
        let grid = CellGrid::new(&points, kernel.support());
        Self {
            points,
            grid,
            kernel,
            volume,
        }
    }

    fn at(&self, x: &Vector<D>) -> (f64, Vector<D>) {
        let (mut c, mut g) = (0.0, Vector::<D>::zeros());
        self.grid
            .for_each_near(&self.points, x, self.kernel.support(), |_, r, dist| {
                c += self.volume * self.kernel.w(dist);
                g += r * (self.volume * self.kernel.dw_over_r(dist));
            });
        (c, g)
    }
}

/// The contact points of the fluid `pos` with `walls`, from `colour` (of the fluid and its
/// mirror images): each fluid particle within the images' depth of its nearest wall (`reach`,
/// or [`IMAGE_DEPTH`] times it on a wall of 90 degrees) where the colour has a gradient
/// of at least `0.1 / h` gives the crossing of its interface (the colour's half level, the
/// tangent plane there) with the wall's surface; the crossings within that depth of one another
/// on the same side of one contact line are averaged, weighted by `|grad C|^2`, so that each
/// contact line has one frame.
fn contact_points_of<const D: usize>(
    walls: &Walls<D>,
    pos: &[Vector<D>],
    colour: &Colour<D>,
    reach: f64,
) -> Vec<ContactPoint<D>> {
    // (crossing, outward direction along the wall, wall, weight)
    let raw: Vec<(Vector<D>, Vector<D>, usize, f64)> = pos
        .par_iter()
        .filter_map(|x| {
            let (k, d) = walls.nearest(x)?;
            let reach = image_depth(walls.walls[k].contact_angle, reach);
            if !(0.0..reach).contains(&d) {
                return None;
            }
            let (c, g) = colour.at(x);
            let gn = g.norm();
            if gn * colour.kernel.h() < 0.1 {
                return None;
            }
            let n = -g / gn;
            let shape = &walls.walls[k].shape;
            let nw = shape.normal(x);
            let cos = n.dot(&nw);
            let sin2 = 1.0 - cos * cos;
            if sin2 < MIN_CROSSING_SINE * MIN_CROSSING_SINE {
                return None;
            }
            // The half level estimated from `x`, within half a support of it: a particle farther
            // from it sees no interface but the colour's ripple beside a wall (a row of
            // particles nearer the wall than half a spacing, the convex corner of a plate), which
            // at a colour gradient of 0.1 / h to 0.2 / h puts its "interface" three or four h
            // away; particles of a real contact line put theirs within 0.7 h.
            if (c - 0.5).abs() > 0.5 * reach * gn {
                return None;
            }
            let on_interface = x + n * ((c - 0.5) / gn);
            let along = nw - n * cos;
            let crossing = on_interface - along * (shape.signed_distance(&on_interface) / sin2);
            let t = (n - nw * cos) / sin2.sqrt();
            Some((crossing, t, k, gn * gn))
        })
        .collect();
    let crossings: Vec<Vector<D>> = raw.iter().map(|r| r.0).collect();
    let reach_of = |k: usize| image_depth(walls.walls[k].contact_angle, reach);
    let largest = (0..walls.walls.len()).map(reach_of).fold(reach, f64::max);
    let grid = CellGrid::new(&crossings, largest);
    raw.par_iter()
        .map(|(c0, t0, k, _)| {
            let (mut c, mut t, mut w) = (Vector::<D>::zeros(), Vector::<D>::zeros(), 0.0);
            grid.for_each_near(&crossings, c0, reach_of(*k), |j, _, _| {
                let (c1, t1, k1, w1) = &raw[j];
                if k1 == k && t1.dot(t0) > 0.5 {
                    c += c1 * *w1;
                    t += t1 * *w1;
                    w += w1;
                }
            });
            let shape = &walls.walls[*k].shape;
            let c = c / w;
            let nw = shape.normal(&c);
            let point = c - nw * shape.signed_distance(&c);
            let t = t - nw * t.dot(&nw);
            let t = t / t.norm();
            let theta = walls.walls[*k].contact_angle;
            ContactPoint {
                point,
                normal: nw * theta.cos() + t * theta.sin(),
                tangent: nw * theta.sin() - t * theta.cos(),
                wall: *k,
                wall_normal: nw,
            }
        })
        .collect()
}

/// The contact points of the fluid `pos` with `walls` ([`wetting_images`] explains their use),
/// with `kernel` and particle volume `volume`, from the fluid particles within `reach` of a wall.
pub fn contact_points<const D: usize>(
    walls: &Walls<D>,
    pos: &[Vector<D>],
    kernel: &AnyKernel,
    volume: f64,
    reach: f64,
) -> Vec<ContactPoint<D>> {
    let colour = Colour::of_fluid_and_mirrors(walls, pos, kernel, volume, IMAGE_DEPTH * reach);
    contact_points_of(walls, pos, &colour, reach)
}

/// The particles the surface-tension models see in the walls' solid: the boundary particles
/// within `reach` of the walls' surface ([`IMAGE_DEPTH`] times `reach` on walls of 90 degrees)
/// that the liquid, continued through the wall, covers, so that the liquid-solid boundary is no
/// interface and the liquid-gas interface meets the wall at the wall's contact angle.
///
/// A boundary particle `y` is liquid where the colour of the fluid and its mirror images is at
/// least one half at its image `z`. Within twice the images' depth of a contact point
/// ([`contact_points`]) `z` is `y` reflected through the contact point's plane ([`ContactPoint::reflect`]), and where
/// that reflection stays in the solid (beside the wall, at angles below 90 degrees) `y` is liquid
/// on the liquid's side of the interface's continuation; elsewhere `z` is `y`'s mirror image
/// through its wall. At the wall's angle the interface continues through the wall without a kink
/// (a circular cap as its own circle), so the equilibrium does not depend on how the model rounds
/// one; at another angle the kink's curvature turns the contact line towards the wall's angle.
pub fn wetting_images<const D: usize>(
    walls: &Walls<D>,
    pos: &[Vector<D>],
    kernel: &AnyKernel,
    volume: f64,
    reach: f64,
) -> Vec<Vector<D>> {
    let colour = Colour::of_fluid_and_mirrors(walls, pos, kernel, volume, IMAGE_DEPTH * reach);
    let contacts = contact_points_of(walls, pos, &colour, reach);
    // A contact point continues the liquid through its wall within twice the images' depth.
    let radius_of = |wall: usize| 2.0 * image_depth(walls.walls[wall].contact_angle, reach);
    let radius = (0..walls.walls.len()).map(radius_of).fold(0.0, f64::max);
    let points: Vec<Vector<D>> = contacts.iter().map(|c| c.point).collect();
    let grid = CellGrid::new(&points, radius);
    // The nearest contact point on the boundary particle's own wall and face.
    let owner = |x: &Vector<D>, wall: usize, normal: &Vector<D>| {
        let mut best: Option<(usize, f64)> = None;
        grid.for_each_near(&points, x, radius_of(wall), |j, _, r| {
            let c = &contacts[j];
            if c.wall == wall && c.wall_normal.dot(normal) > 0.5 && best.is_none_or(|(_, b)| r < b)
            {
                best = Some((j, r));
            }
        });
        best.map(|(j, _)| &contacts[j])
    };
    walls
        .pos
        .par_iter()
        .zip(walls.depth.par_iter().zip(walls.normal.par_iter()))
        .zip(walls.owner.par_iter())
        .filter(|((y, (depth, normal)), wall)| {
            if **depth >= image_depth(walls.walls[**wall as usize].contact_angle, reach) {
                return false;
            }
            let z = match owner(y, **wall as usize, normal) {
                Some(c) => {
                    let z = c.reflect(y);
                    if walls.signed_distance(&z) < 0.0 {
                        return (*y - c.point).dot(&c.normal) < 0.0;
                    }
                    z
                }
                None => *y + *normal * (2.0 * **depth),
            };
            colour.at(&z).0 >= 0.5
        })
        .map(|((y, _), _)| *y)
        .collect()
}

/// The surface-tension force on fluid beside walls: `model` on the fluid and its images in the
/// walls ([`wetting_images`], within `reach`, the kernel support), cut back to the fluid. Without
/// an image (no fluid near a wall) it is the model on the fluid alone, with the step's neighbour
/// list `nl`.
pub fn surface_force_with_walls<const D: usize>(
    model: &mut dyn SurfaceTension<D>,
    particles: &Particles<D>,
    nl: &NeighborList<D>,
    walls: &Walls<D>,
    kernel: &AnyKernel,
    reach: f64,
    out: &mut SurfaceForce<D>,
) -> Result<(), String> {
    if model.sigma() == 0.0 {
        return model.compute(particles, nl, out);
    }
    let images = wetting_images(walls, &particles.pos, kernel, particles.volume(), reach);
    compute_beside(model, particles, nl, images, out)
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

    /// Water at rest in a tank of 60 degrees around a plate (its lower end, two convex corners,
    /// in the water): with the images the colour is one within 1% at every particle more than a
    /// support below the free surface, in the tank's concave corners and around the plate's
    /// convex ones too, and with a row moved the only contact points are on the free surface. Reflecting through the nearest face alone left the tank's corners a quarter short
    /// and counted the plate's corners twice, and the colour's ripple there made contact points
    /// a few rows deep.
    #[test]
    fn the_images_leave_no_interface_in_corners() {
        let dx = 0.05;
        let support = 3.0 * dx;
        let wall = |shape| Wall {
            shape,
            slip: Slip::NoSlip,
            contact_angle: 60f64.to_radians(),
        };
        let plate = WallShape::BoxOutside {
            min: Vector::<2>::new(0.8, 0.5),
            max: Vector::<2>::new(1.3, 2.0),
        };
        let walls = Walls::new(
            vec![
                wall(WallShape::BoxInside {
                    min: Vector::<2>::zeros(),
                    max: Vector::<2>::new(2.0, 2.0),
                }),
                wall(plate.clone()),
            ],
            &[None, None],
            dx,
            support,
        )
        .unwrap();
        let level = 1.2;
        let mut fluid: Vec<Vector<2>> = (0..40)
            .flat_map(|i| {
                (0..24).map(move |j| Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx))
            })
            .filter(|x| plate.signed_distance(x) > 0.0)
            .collect();
        let kernel = AnyKernel::new(crate::kernel::KernelKind::Quintic, dx, 2);
        let volume = dx * dx;
        let mut all = fluid.clone();
        all.extend(wetting_images(&walls, &fluid, &kernel, volume, support));
        for x in fluid.iter().filter(|x| x[1] < level - support) {
            let c: f64 = all.iter().map(|y| volume * kernel.w((x - y).norm())).sum();
            assert!((c - 1.0).abs() < 0.01, "colour {c} at {x:?}");
        }
        // The row below the plate a tenth of a spacing nearer to it, as the flow leaves it: its
        // colour rises to 1.13 with its mirror images, still no contact point.
        for x in fluid.iter_mut() {
            if plate.signed_distance(x) < 0.6 * dx && x[1] < 0.5 {
                x[1] += 0.1 * dx;
            }
        }
        let contacts = contact_points(&walls, &fluid, &kernel, volume, support);
        assert!(!contacts.is_empty());
        for c in &contacts {
            assert!((c.point[1] - level).abs() < support, "{:?}", c.point);
        }
    }

    /// The lattice particles whose centres lie inside the circle of radius `r` centred at
    /// `(0, -r cos(theta))` and above the floor: a cap of `theta`.
    fn lattice_cap(theta: f64, r: f64, dx: f64) -> Vec<Vector<2>> {
        let n = (r / dx).ceil() as i64 + 2;
        let centre = Vector::<2>::new(0.0, -r * theta.cos());
        (-n..n)
            .flat_map(|i| {
                (0..n).map(move |j| Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx))
            })
            .filter(|x| (x - centre).norm() < r)
            .collect()
    }

    /// A lattice cap of `theta` on a floor of the same angle, with the quintic kernel of `h = dx`.
    fn cap_on_floor(theta: f64, r: f64, dx: f64) -> (Walls<2>, Vec<Vector<2>>, AnyKernel) {
        let walls = floor(theta.to_degrees(), dx);
        let kernel = AnyKernel::new(crate::kernel::KernelKind::Quintic, dx, 2);
        (walls, lattice_cap(theta, r, dx), kernel)
    }

    /// On a lattice cap of 60 degrees (R/dx 25) on a wall of 60, the two contact points lie on
    /// the wall within half a spacing of the cap's crossings (its interface half a spacing outside
    /// the outer centres), their normals at 60 degrees from the wall, outward; the reflection
    /// maps the cap's circle onto itself.
    #[test]
    fn contact_points_of_a_cap_sit_at_its_crossings() {
        let (dx, theta, r) = (0.01, 60f64.to_radians(), 0.25);
        let (walls, pos, kernel) = cap_on_floor(theta, r, dx);
        let support = kernel.support();
        let points = contact_points(&walls, &pos, &kernel, dx * dx, support);
        assert!(points.len() >= 4, "{} contact points", points.len());
        let centre = Vector::<2>::new(0.0, -r * theta.cos());
        let crossing = ((r + 0.5 * dx).powi(2) - centre[1].powi(2)).sqrt();
        for c in &points {
            assert!(c.point[1].abs() < 1e-12);
            assert!(
                (c.point[0].abs() - crossing).abs() < 0.5 * dx,
                "{:?} against {crossing}",
                c.point
            );
            let side = c.point[0].signum();
            assert!((c.normal[0] - side * theta.sin()).abs() < 1e-12);
            assert!((c.normal[1] - theta.cos()).abs() < 1e-12);
            // The reflection of points on the circle through the crossing's plane stays on it.
            let on_wall = Vector::<2>::new(side * crossing, 0.0);
            let exact = ContactPoint {
                point: on_wall,
                normal: (on_wall - centre).normalize(),
                tangent: Vector::<2>::new(-(on_wall - centre)[1], (on_wall - centre)[0])
                    .normalize(),
                ..*c
            };
            for a in [0.3f64, 1.0, 2.0] {
                let x = centre + Vector::<2>::new(a.cos(), a.sin()) * (r + 0.5 * dx);
                let y = exact.reflect(&x);
                assert!(((y - centre).norm() - (r + 0.5 * dx)).abs() < 1e-12);
            }
        }
    }

    /// The images of a lattice cap of 60 degrees on a wall of 60 fill the solid below the drop
    /// and continue its circle beyond the contact line: every boundary particle within the
    /// support that lies inside the circle, more than a spacing from it, is an image, and none
    /// more than a spacing outside it.
    #[test]
    fn images_continue_the_cap_through_the_wall() {
        let (dx, theta, r) = (0.01, 60f64.to_radians(), 0.25);
        let (walls, pos, kernel) = cap_on_floor(theta, r, dx);
        let support = kernel.support();
        let images = wetting_images(&walls, &pos, &kernel, dx * dx, support);
        let centre = Vector::<2>::new(0.0, -r * theta.cos());
        let edge = r + 0.5 * dx;
        let is_image = |y: &Vector<2>| images.iter().any(|z| (z - y).norm() < 1e-9);
        let mut inside = 0;
        for (y, depth) in walls.pos.iter().zip(&walls.depth) {
            let d = (y - centre).norm() - edge;
            if *depth < support && d < -dx {
                assert!(is_image(y), "{y:?} inside the circle by {d}");
                inside += 1;
            }
            if d > dx {
                assert!(!is_image(y), "{y:?} outside the circle by {d}");
            }
        }
        assert!(inside > 100);
    }
}
