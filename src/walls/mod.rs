//! Solid walls: fixed boundary particles that fill each wall's solid to the depth of the kernel
//! support (deeper with surface tension, [`wetting::IMAGE_DEPTH`]), their pairs with the fluid,
//! and the wall parts of the step's SPH sums.
//!
//! The fluid particles keep their own neighbour lists (the surface-tension model, the shifting and
//! every fluid sum read them unchanged); the walls add a second list per fluid particle, of the
//! boundary particles within the support ([`WallPairs`]), and its transpose, the fluid
//! neighbours of each boundary particle. What each term of the step takes from the walls:
//!
//! - the free-surface test counts the boundary particles as neighbours, so a fluid particle beside
//!   a wall is not taken for free surface; the velocity divergence sees them carrying the fluid's
//!   `v*` extended into the wall, since the wall's normal condition is the pressure rows' Neumann
//!   condition and must not be counted twice ([`sums::add_divergence`]);
//! - the pressure Poisson equation has one more unknown per boundary particle with a fluid
//!   neighbour: its row extrapolates the fluid's pressure to it with the momentum balance at the
//!   wall (Adami, Hu & Adams 2012) and the corrector's Neumann condition
//!   ([`sums::pressure_rows`]), the weights being the Laplacian's own, so that the whole matrix
//!   stays symmetric and the multigrid-preconditioned CG applies
//!   ([`crate::projection::PoissonMatrix::assemble_with_walls`]);
//! - the pressure gradient of the corrector sums the boundary particles' pressures like the
//!   fluid's, so a wall pushes back exactly as hard as the extrapolated pressure says;
//! - the viscous term (explicit or implicit) sees a no-slip wall's boundary particles with the
//!   fluid particle's velocity mirrored through the wall's surface (Morris, Fox & Zhu 1997),
//!   which puts the zero of the velocity on that surface, half a spacing in front of the first
//!   layer ([`sums::viscous_terms`]); a free-slip wall adds no viscous term (no shear stress);
//! - the surface-tension model sees the fluid with its images in the walls, which continue the
//!   liquid through each wall and its interface at the wall's contact angle ([`wetting`]).

pub mod geometry;
pub mod mesh;
pub mod pairs;
pub mod sums;
pub mod wetting;

pub use geometry::WallShape;
pub use pairs::WallPairs;

use crate::Vector;
use crate::neighbors::{CellGrid, Domain};

/// The tangential condition of a wall (`walls.slip`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Slip {
    /// The fluid's velocity is zero on the wall.
    #[default]
    NoSlip,
    /// No shear stress on the wall; only the normal velocity is held at zero.
    FreeSlip,
}

impl Slip {
    /// Its name in a case file (`walls[].slip`).
    pub fn case_name(self) -> &'static str {
        match self {
            Slip::NoSlip => "no_slip",
            Slip::FreeSlip => "free_slip",
        }
    }
}

/// One wall of a case.
#[derive(Clone, Debug, PartialEq)]
pub struct Wall<const D: usize> {
    /// Its solid.
    pub shape: WallShape<D>,
    /// Its tangential condition.
    pub slip: Slip,
    /// The equilibrium contact angle, in radians, measured through the liquid.
    pub contact_angle: f64,
}

/// The walls of a case and their boundary particles.
#[derive(Clone, Debug)]
pub struct Walls<const D: usize> {
    /// The walls.
    pub walls: Vec<Wall<D>>,
    /// Boundary-particle positions.
    pub pos: Vec<Vector<D>>,
    /// The wall each boundary particle belongs to.
    pub owner: Vec<u16>,
    /// Unit normal of the wall's surface nearest each boundary particle, pointing into the fluid.
    pub normal: Vec<Vector<D>>,
    /// Depth of each boundary particle behind the surface of the walls (their union).
    pub depth: Vec<f64>,
    /// Pressure of each boundary particle from the last projection.
    pub pressure: Vec<f64>,
    /// A cell grid over the boundary particles (they never move), cell size the kernel support.
    grid: Option<CellGrid<D>>,
    grid_cell: f64,
}

impl<const D: usize> Walls<D> {
    /// The walls filled with boundary particles of spacing `dx` to the depth `thickness` (at least
    /// the kernel support); `bounds[k]` clips wall `k` where it is infinite (a plane), e.g. to a
    /// periodic box. An error names the wall (`walls[k]`).
    pub fn new(
        walls: Vec<Wall<D>>,
        bounds: &[Option<(Vector<D>, Vector<D>)>],
        dx: f64,
        thickness: f64,
    ) -> Result<Self, String> {
        let mut pos = Vec::new();
        let mut owner = Vec::new();
        for (k, w) in walls.iter().enumerate() {
            let pts = w
                .shape
                .fill(dx, thickness, bounds.get(k).copied().flatten())
                .map_err(|e| format!("walls[{k}]: {e}"))?;
            // The union of the walls: a boundary particle of one wall inside another's solid
            // deeper than the support is never a fluid neighbour, and two walls that meet must
            // not put two particles at one place.
            for x in pts {
                let duplicate = walls[..k]
                    .iter()
                    .any(|other| other.shape.signed_distance(&x) < -0.25 * dx);
                if !duplicate {
                    pos.push(x);
                    owner.push(k as u16);
                }
            }
        }
        let normal = pos
            .iter()
            .zip(&owner)
            .map(|(x, &k)| walls[k as usize].shape.normal(x))
            .collect();
        let n = pos.len();
        let mut all = Self {
            walls,
            pos,
            owner,
            normal,
            depth: Vec::new(),
            pressure: vec![0.0; n],
            grid: None,
            grid_cell: 0.0,
        };
        all.depth = all.pos.iter().map(|x| -all.signed_distance(x)).collect();
        Ok(all)
    }

    /// Number of boundary particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True without boundary particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// The wall of boundary particle `w`.
    pub fn wall_of(&self, w: usize) -> &Wall<D> {
        &self.walls[self.owner[w] as usize]
    }

    /// The signed distance of `x` to the union of the walls (negative inside a solid).
    pub fn signed_distance(&self, x: &Vector<D>) -> f64 {
        self.walls
            .iter()
            .map(|w| w.shape.signed_distance(x))
            .fold(f64::INFINITY, f64::min)
    }

    /// The index of the wall nearest `x` (the smallest signed distance, ties to the lowest
    /// index) and that distance; `None` without walls.
    pub fn nearest(&self, x: &Vector<D>) -> Option<(usize, f64)> {
        self.walls
            .iter()
            .enumerate()
            .map(|(k, w)| (k, w.shape.signed_distance(x)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// How many of `positions` lie inside a wall's solid: particles that crossed a wall.
    pub fn count_inside(&self, positions: &[Vector<D>]) -> usize {
        use rayon::prelude::*;
        positions
            .par_iter()
            .filter(|x| self.signed_distance(x) < 0.0)
            .count()
    }

    /// Builds, once, the cell grid over the boundary particles for searches of radius `support`.
    pub(crate) fn ensure_grid(&mut self, support: f64, domain: &Domain<D>) {
        if self.grid.is_none() || self.grid_cell != support {
            self.grid = Some(CellGrid::with_domain(&self.pos, support, domain));
            self.grid_cell = support;
        }
    }

    /// The grid of [`Walls::ensure_grid`].
    pub(crate) fn grid(&self) -> &CellGrid<D> {
        self.grid.as_ref().expect("ensure_grid first")
    }
}
