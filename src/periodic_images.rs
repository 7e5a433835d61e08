//! The surface-tension force in a periodic box: the models see the particles and their periodic
//! images near each face, so that an interface crossing a face (a liquid jet along a periodic
//! axis, a drop drifting across the box) is reconstructed whole rather than as two open pieces.
//!
//! The reconstruction searches its own neighbours in free space; within `margin` of a face it
//! would see the interface end there. With the images the fit at every particle of the box sees
//! the interface continue over the face, as the fluid does.

use crate::Vector;
use crate::neighbors::{Domain, NeighborList};
use crate::particles::Particles;
use crate::surface_tension::{SurfaceForce, SurfaceTension, compute_beside};

/// The images' reach beyond each face, in kernel supports: the colour's support, the data
/// points' and a fit's patch of a few spacings beyond it. A static column through a periodic box
/// (R/dx 6 and 10, rbf) has its jump `sigma / R` within +4.2% and +2.3% with 3 supports, +3.0%
/// and +3.6% with 2; without images it is +34.6% at R/dx 6.
pub const MARGIN_SUPPORTS: f64 = 3.0;

/// The periodic images of `positions` that lie within `margin` outside the box of `domain`:
/// each particle shifted by the box length along every combination of axes near whose faces it
/// lies (faces, edges and corners). None in free space.
pub fn periodic_images<const D: usize>(
    positions: &[Vector<D>],
    domain: &Domain<D>,
    margin: f64,
) -> Vec<Vector<D>> {
    let Domain::Periodic { min, max } = domain else {
        return Vec::new();
    };
    let len = max - min;
    let mut out = Vec::new();
    for x in positions {
        // Per axis, the shifts that bring the particle within the margin outside the box.
        let shifts: [[i8; 2]; D] = std::array::from_fn(|a| {
            let low = x[a] - min[a] < margin;
            let high = max[a] - x[a] < margin;
            [if low { 1 } else { 0 }, if high { -1 } else { 0 }]
        });
        if shifts.iter().all(|s| s == &[0, 0]) {
            continue;
        }
        // Every combination of one choice per axis (no shift, or a shift the axis allows).
        let mut combos: Vec<Vector<D>> = vec![Vector::<D>::zeros()];
        for a in 0..D {
            let mut next = Vec::with_capacity(combos.len() * 3);
            for c in &combos {
                next.push(*c);
                for &s in shifts[a].iter().filter(|s| **s != 0) {
                    let mut d = *c;
                    d[a] += s as f64 * len[a];
                    next.push(d);
                }
            }
            combos = next;
        }
        out.extend(combos.iter().skip(1).map(|d| x + d));
    }
    out
}

/// The surface-tension force in a periodic `domain`: `model` on the particles and their images
/// within `margin` of the faces ([`periodic_images`]), cut back to the particles. Without an
/// image (no fluid near a face, or free space) it is the model on the particles alone, with the
/// step's neighbour list `nl`.
pub fn surface_force_periodic<const D: usize>(
    model: &mut dyn SurfaceTension<D>,
    particles: &Particles<D>,
    nl: &NeighborList<D>,
    domain: &Domain<D>,
    margin: f64,
    out: &mut SurfaceForce<D>,
) -> Result<(), String> {
    if model.sigma() == 0.0 {
        return model.compute(particles, nl, out);
    }
    let images = periodic_images(&particles.pos, domain, margin);
    compute_beside(model, particles, nl, images, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A particle near a face has one image, near an edge three, near a corner seven; one in the
    /// middle none; every image lies within the margin outside the box.
    #[test]
    fn images_cover_faces_edges_and_corners() {
        let domain = Domain::<3>::Periodic {
            min: Vector::<3>::zeros(),
            max: Vector::<3>::new(10.0, 10.0, 10.0),
        };
        let count = |x: [f64; 3]| {
            let im = periodic_images(&[Vector::<3>::from(x)], &domain, 1.0);
            for y in &im {
                let outside = (0..3).any(|a| y[a] < 0.0 || y[a] >= 10.0);
                let near = (0..3).all(|a| y[a] > -1.0 && y[a] < 11.0);
                assert!(outside && near, "{y:?}");
            }
            im.len()
        };
        assert_eq!(count([5.0, 5.0, 5.0]), 0);
        assert_eq!(count([0.5, 5.0, 5.0]), 1);
        assert_eq!(count([0.5, 9.5, 5.0]), 3);
        assert_eq!(count([0.5, 9.5, 0.2]), 7);
        assert!(periodic_images(&[Vector::<3>::zeros()], &Domain::Free, 1.0).is_empty());
    }
}
