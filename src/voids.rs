//! Which free-surface particles face the void around the fluid, and which a hole inside it.
//!
//! Particle shifting treats the two differently (see [`crate::shifting::shift_vectors`]): the
//! rows below the outer surface must not be pushed into it, while a hole that opens inside the
//! fluid (at the stagnation point of a strong strain, say) is a lattice defect that the full
//! shift closes.

use crate::Vector;
use crate::neighbors::{CellGrid, Domain};
use std::collections::VecDeque;

/// Cell size of the occupancy grid, in particle spacings: large enough that a disordered but
/// filled region leaves few empty cells, small enough that the void beyond a surface row is one.
const CELL: f64 = 1.5;

/// `free_surface[i]` and facing the outer void: an empty cell of the occupancy grid within one
/// cell of the particle is connected, through empty cells, to the grid's edge (beyond which is
/// the void around the particles' bounding box), or in a periodic box to the largest empty region.
pub fn outer_surface<const D: usize>(
    pos: &[Vector<D>],
    free_surface: &[bool],
    spacing: f64,
    domain: &Domain<D>,
) -> Vec<bool> {
    let n = pos.len();
    if n == 0 || !free_surface.contains(&true) {
        return vec![false; n];
    }
    let grid = CellGrid::with_domain(pos, CELL * spacing, domain);
    let (dims, periodic) = (grid.dims(), grid.is_periodic());
    let cells: usize = dims.iter().product();
    // Coordinate `c + step` along axis `a`: wrapped, or `None` beyond the grid's edge.
    let offset = |c: usize, step: isize, a: usize| -> Option<usize> {
        let v = c as isize + step;
        if periodic {
            Some(v.rem_euclid(dims[a] as isize) as usize)
        } else {
            (0..dims[a] as isize).contains(&v).then_some(v as usize)
        }
    };
    let unpack = |mut k: usize| -> [usize; D] {
        std::array::from_fn(|a| {
            let c = k % dims[a];
            k /= dims[a];
            c
        })
    };
    // Label the empty regions; note which touch the grid's edge and how large each is.
    let mut label = vec![usize::MAX; cells];
    let (mut edge, mut sizes) = (Vec::new(), Vec::new());
    let mut queue = VecDeque::new();
    for start in 0..cells {
        if grid.occupied(start) || label[start] != usize::MAX {
            continue;
        }
        let id = sizes.len();
        let (mut count, mut touches) = (0usize, false);
        label[start] = id;
        queue.push_back(start);
        while let Some(k) = queue.pop_front() {
            count += 1;
            let c = unpack(k);
            for a in 0..D {
                for step in [-1, 1] {
                    let Some(v) = offset(c[a], step, a) else {
                        touches = true;
                        continue;
                    };
                    let mut d = c;
                    d[a] = v;
                    let m = grid.linear(&d);
                    if !grid.occupied(m) && label[m] == usize::MAX {
                        label[m] = id;
                        queue.push_back(m);
                    }
                }
            }
        }
        sizes.push(count);
        edge.push(touches);
    }
    let largest = sizes.iter().copied().max().unwrap_or(0);
    let open: Vec<bool> = (0..sizes.len())
        .map(|id| edge[id] || (periodic && sizes[id] == largest))
        .collect();
    (0..n)
        .map(|i| {
            if !free_surface[i] {
                return false;
            }
            let c = grid.cell_coords(&pos[i]);
            // The particle's cell and the 3^D - 1 around it; beyond the grid's edge is the void.
            (0..3usize.pow(D as u32)).any(|mut m| {
                let mut d = c;
                for a in 0..D {
                    match offset(c[a], (m % 3) as isize - 1, a) {
                        Some(v) => d[a] = v,
                        None => return true,
                    }
                    m /= 3;
                }
                let k = grid.linear(&d);
                !grid.occupied(k) && open[label[k]]
            })
        })
        .collect()
}

/// How many `free_surface` particles rim a hole inside the fluid rather than face the outer void
/// ([`outer_surface`]).
pub fn hole_rims<const D: usize>(
    pos: &[Vector<D>],
    free_surface: &[bool],
    spacing: f64,
    domain: &Domain<D>,
) -> usize {
    outer_surface(pos, free_surface, spacing, domain)
        .iter()
        .zip(free_surface)
        .filter(|(outer, fs)| **fs && !**outer)
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rims_of_a_hole_are_counted() {
        let pos = disc_with_hole(12.0, 3.0);
        let fs: Vec<bool> = pos
            .iter()
            .map(|x| x.norm() > 11.0 || x.norm() < 4.0)
            .collect();
        let rim = pos.iter().filter(|x| x.norm() < 4.0).count();
        assert!(rim > 0);
        assert_eq!(hole_rims(&pos, &fs, 1.0, &Domain::Free), rim);
        let solid = disc_with_hole(12.0, 0.0);
        let fs: Vec<bool> = solid.iter().map(|x| x.norm() > 11.0).collect();
        assert_eq!(hole_rims(&solid, &fs, 1.0, &Domain::Free), 0);
    }

    /// `outer_surface` with the union of `surface` and `rim` flagged: every `surface` particle
    /// faces the void, no `rim` particle does.
    fn check<const D: usize>(
        pos: &[Vector<D>],
        surface: &[bool],
        rim: &[bool],
        domain: &Domain<D>,
    ) {
        let fs: Vec<bool> = surface.iter().zip(rim).map(|(a, b)| *a || *b).collect();
        let outer = outer_surface(pos, &fs, 1.0, domain);
        assert!(surface.iter().zip(&outer).all(|(s, f)| !s || *f));
        assert!(rim.iter().zip(&outer).all(|(r, f)| !r || !*f));
    }

    /// A lattice disc of radius `r` spacings with a hole of radius `hole` at its centre.
    fn disc_with_hole(r: f64, hole: f64) -> Vec<Vector<2>> {
        let m = r.ceil() as i64 + 1;
        let mut pos = Vec::new();
        for i in -m..m {
            for j in -m..m {
                let x = Vector::<2>::new(i as f64 + 0.5, j as f64 + 0.5);
                if x.norm() < r && x.norm() >= hole {
                    pos.push(x);
                }
            }
        }
        pos
    }

    #[test]
    fn the_outer_row_faces_the_void_and_a_hole_does_not() {
        let pos = disc_with_hole(12.0, 3.0);
        // Flag the outer row and the hole's rim by distance.
        let outer_row: Vec<bool> = pos.iter().map(|x| x.norm() > 11.0).collect();
        let rim: Vec<bool> = pos.iter().map(|x| x.norm() < 4.0).collect();
        check(&pos, &outer_row, &rim, &Domain::Free);
    }

    #[test]
    fn in_a_periodic_box_the_largest_empty_region_is_the_outside() {
        // A slab filling x, with a free surface at y = 0 and y = 10 in a box of height 30.
        let mut pos = Vec::new();
        for i in 0..20 {
            for j in 0..10 {
                if (i as f64 + 0.5 - 10.0).hypot(j as f64 + 0.5 - 5.0) >= 2.5 {
                    pos.push(Vector::<2>::new(i as f64 + 0.5, j as f64 + 0.5));
                }
            }
        }
        let domain = Domain::Periodic {
            min: Vector::<2>::zeros(),
            max: Vector::<2>::new(20.0, 30.0),
        };
        let surface: Vec<bool> = pos.iter().map(|x| x[1] < 1.0 || x[1] > 9.0).collect();
        let rim: Vec<bool> = pos
            .iter()
            .map(|x| (x[0] - 10.0).hypot(x[1] - 5.0) < 3.5)
            .collect();
        check(&pos, &surface, &rim, &domain);
    }

    #[test]
    fn a_ball_with_a_hole_in_3d() {
        let mut pos = Vec::new();
        for i in -8i32..8 {
            for j in -8i32..8 {
                for k in -8i32..8 {
                    let x = Vector::<3>::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5);
                    if x.norm() < 7.5 && x.norm() >= 2.5 {
                        pos.push(x);
                    }
                }
            }
        }
        let shell: Vec<bool> = pos.iter().map(|x| x.norm() > 6.5).collect();
        let rim: Vec<bool> = pos.iter().map(|x| x.norm() < 3.5).collect();
        check(&pos, &shell, &rim, &Domain::Free);
    }
}
