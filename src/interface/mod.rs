//! Interface reconstruction by a smoothing RBF fit of the SPH colour function (paper Sections III
//! and IV).
//!
//! Data flow of [`reconstruct`]: particles -> `C_sph` and its gradient at the particles
//! ([`color`]) -> band of particles with a large colour gradient -> data points near
//! `C_sph = C_I` ([`data_points`]) -> smoothing cubic RBF fit, global ([`rbf`]) or partition of
//! unity ([`local`]) -> outward normal and total curvature at the band particles, at the particle
//! or at the closest interface point ([`curvature`], Eq. 4). [`contour`] extracts the 2D level set;
//! [`shapes`] builds lattice drops and runs the smoothing study.

pub mod adaptive;
pub mod color;
pub mod components;
pub mod contour;
pub mod curvature;
pub mod data_points;
pub mod isosurface;
pub mod local;
pub mod noise;
pub mod options;
pub mod rbf;
pub mod shapes;
pub mod spectral;

#[cfg(test)]
mod tests;

pub use adaptive::AdaptiveParams;
pub use color::{C_INTERFACE, ColorSampler};
pub use contour::{Contour, Polyline, marching_squares};
pub use curvature::{EvalAt, normal_and_curvature, project_to_level};
pub use data_points::Placement;
pub use isosurface::{Triangulation, extrapolated_area, isosurface_following, isosurface_near};
pub use local::{LocalParams, PartitionOfUnity};
pub use options::{ReconstructOptions, SolverChoice};
pub use rbf::{CubicRbf, FieldEval, RhoChoice, eta_from_rho, rho_from_eta};

use crate::Vector;
use crate::kernel::{AnyKernel, Kernel, KernelKind};
use crate::neighbors::NeighborList;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a reconstruction could not be made.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum InterfaceError {
    #[error("too few particles: {got} (need at least {need})")]
    TooFewParticles { got: usize, need: usize },
    #[error("no interface found: no particle has |grad C_sph| above the band threshold")]
    NoInterface,
    #[error("too few RBF data points: {got} (need at least {need})")]
    TooFewDataPoints { got: usize, need: usize },
    #[error("RBF data points lie on one hyperplane: the linear polynomial is not determined")]
    DegenerateDataPoints,
    #[error("invalid parameter `{name}` = {value}: allowed {allowed}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        allowed: &'static str,
    },
    #[error("invalid input: {0}")]
    InvalidInput(&'static str),
    #[error(
        "no particle is inside the fluid (largest C_sph {max_colour:.3}, below {NO_INTERIOR_COLOUR}): the set is thinner than the kernel support, so it has no interface to reconstruct"
    )]
    NoInterior { max_colour: f64 },
    #[error("the RBF system could not be solved (non-finite solution)")]
    SolveFailed,
}

/// Which solver fits the RBF.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverKind {
    /// One dense fit of all data points ([`CubicRbf`]) with `rho` from `eta`: `O(M^3)`.
    Global,
    /// Partition of unity of small fits ([`PartitionOfUnity`]) with `rho` from `eta`: `O(M)` for
    /// a fixed patch size.
    Local(LocalParams),
    /// The default: least-squares conics (the `rho -> infinity` limit of the quadratic-tail fit)
    /// over a hierarchy of scales, each used only where it fits the data within a tolerance
    /// ([`adaptive`]); `eta` and `smoothing` are not used. `O(M)`.
    Adaptive(AdaptiveParams),
}

impl Default for SolverKind {
    fn default() -> Self {
        SolverKind::Adaptive(AdaptiveParams::default())
    }
}

impl SolverKind {
    /// [`SolverKind::Local`] with the default patch layout.
    pub fn default_local() -> Self {
        SolverKind::Local(LocalParams::default())
    }
}

/// How the smoothing of each fit is set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SmoothingRule {
    /// `rho = eta / (1 - eta)` from [`ReconstructionParams::eta`].
    #[default]
    Fixed,
    /// Generalised cross-validation per fit over `[rho_min, rho_max]` (scaled coordinates).
    ///
    /// Measured: on lattice drops it always picks `rho_min`, because the `C_sph` samples are
    /// exact (the error to smooth away is the lattice's geometry, not noise in values); kept as
    /// an option, not a default.
    Gcv { rho_min: f64, rho_max: f64 },
    /// The discrepancy principle per fit (per patch for [`SolverKind::Local`]): the `rho` at which
    /// the fit's RMS residual at its data points, as a distance, equals the data's scatter about a
    /// smooth interface, `noise` (units of `dx`), or, when `noise` is 0, the scatter estimated from
    /// the interface points ([`noise::estimate_noise`]) times [`noise::DISCREPANCY_FACTOR`].
    Discrepancy { noise: f64 },
}

/// Default smoothing of the RBF solvers ([`SolverKind::Global`], [`SolverKind::Local`]; the
/// default [`SolverKind::Adaptive`] uses its conic limit and not `eta`): `eta` in coordinates
/// scaled by `dx`, `rho = eta / (1 - eta) = 1e7`, with
/// the quadratic polynomial tail ([`DEFAULT_POLY_DEGREE`]).
///
/// With the paper's linear tail the smoothing pulls the field toward a plane, which flattens the
/// interface: the best `rho` then grows like `(R/dx)^3` and no single value serves varying
/// curvature (ellipse 2:1: 19.9% at `rho = 1e6`). With a quadratic tail the heavy-smoothing
/// limit is the least-squares conic, so a circle or an ellipse is not biased and `rho` can be
/// large enough to average the lattice staircase. Measured (global solver, tangential spacing
/// 1 dx, interface evaluation), RMS curvature error: circles R/dx 10/20/40/160: 0.10/0.24/0.05/
/// 0.41% (jitter 0.1 dx: 0.11/0.26/0.06%); 2:1 ellipse (a = 40 dx) 0.61% of mean |kappa| (placement
/// offset 0.1 dx; with the present default 0.5 dx: 0.18/0.26/0.05%, ellipse 0.66%).
/// Known cost: on the three-lobed drop (R/dx 25) this limit is wrong, about 60% (the best with
/// the linear tail is about 11%). `rho_input = 1e7 dx^3`.
pub const DEFAULT_ETA: f64 = 1.0 - 1.0e-7;

/// Default band threshold, in units of `1/h`: a particle is in the band when
/// `|grad C_sph| h > DEFAULT_BAND_THRESHOLD` and it lies within [`DEFAULT_BAND_DEPTH`] of the
/// reconstructed interface. On a lattice drop (quintic kernel, `h = dx`) `|grad C_sph| h` is up to
/// 0.53 on the outer particle row, up to 0.18 on the next and below 0.02 on the third; a uniform
/// jitter of `+-0.1 dx` raises it to 0.14-0.17 deep inside the drop, which the depth limit keeps
/// out, so the threshold only spares the reconstruction the particles whose kernel does not
/// reach the surface.
///
/// Why so low: the band must hold the whole tail of the delta function `|grad C_sph|`, or the
/// force of a uniform curvature does work on a divergence-free deformation. On a drop strained
/// to `x (1 + eps)`, `y (1 - eps)` (the mode-2 flow's shape), `sum_band V |grad C_sph| n . u` for
/// the strain `u = (x, -y)`, zero in the continuum, is 0.21 `eps pi R^2` at R/dx 10 to 40 with
/// the threshold at 0.05 (the third row cut off, where a strain moves the cut), 0.024-0.04 at
/// 0.01 and 0.017 / 0.008 at R/dx 20 / 40 with 0.001, as with every particle. That spurious work
/// makes the mode-2 force 11% too stiff at R/dx 20 and 30 ([`crate::validate::mode2_stiffness`]:
/// 1.071 / 1.110 / 1.114 at R/dx 10 / 20 / 30 with 0.05, 0.976 / 0.998 / 0.998 with 0.001), so
/// that every oscillation period comes out short. The band must hold the second row at least: the
/// symmetric pressure gradient pushes every particle whose kernel the surface cuts outward by
/// `2 p grad C_sph / rho`, and the surface pressure of the projection (see `solver`) balances
/// that push against the force only where the force acts. Measured with the first row alone
/// (threshold 0.25): a drop at rest at mu = 0.02, sigma = 0.2, R/dx = 10 blows up within 0.05 s.
pub const DEFAULT_BAND_THRESHOLD: f64 = 0.001;

/// Default band depth, in units of `h`: band particles lie at most this far from the
/// `C_rbf = C_I` level set (the Newton projection's length), two particle rows and a half.
pub const DEFAULT_BAND_DEPTH: f64 = 2.5;

/// The threshold on `|grad C_sph| h` above which the SPH colour gradient gives a valid normal
/// for the Morris model: the outer row or two, which carry most of the CSF weight.
pub const MORRIS_NORMAL_THRESHOLD: f64 = 0.25;

/// Default degree of the polynomial tail (see [`CubicRbf::fit_poly`]).
pub const DEFAULT_POLY_DEGREE: usize = 2;

/// Parameters of [`reconstruct`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReconstructionParams {
    /// Particle spacing `dx` (nominal volume `dx^D`; unit of the scaled fit coordinates).
    pub spacing: f64,
    /// Smoothing length `h`.
    pub h: f64,
    pub kernel: KernelKind,
    /// Smoothing parameter of the paper (Section III-B) in `dx`-scaled coordinates, in `[0, 1)`;
    /// `rho_scaled = eta / (1 - eta)`, `rho_input = rho_scaled dx^3` (see [`rbf`]).
    pub eta: f64,
    /// Fixed `eta`, or `rho` chosen per fit (per patch for [`SolverKind::Local`]) from the data.
    pub smoothing: SmoothingRule,
    pub placement: Placement,
    pub solver: SolverKind,
    pub eval_at: EvalAt,
    /// Band threshold on `|grad C_sph| h` (dimensionless, units of `1/h` on the gradient).
    pub band_threshold: f64,
    /// Largest distance of a band particle from the reconstructed interface, in units of `h`.
    pub band_depth: f64,
    /// Degree of the RBF's polynomial tail: 1 (the paper) or 2 (see [`CubicRbf::fit_poly`]).
    pub poly_degree: usize,
}

impl ReconstructionParams {
    /// Defaults for spacing `dx` with `h = dx` and the quintic kernel.
    pub fn new(spacing: f64) -> Self {
        Self {
            spacing,
            h: spacing,
            kernel: KernelKind::Quintic,
            eta: DEFAULT_ETA,
            smoothing: SmoothingRule::Fixed,
            placement: Placement::default(),
            solver: SolverKind::default(),
            eval_at: EvalAt::default(),
            band_threshold: DEFAULT_BAND_THRESHOLD,
            band_depth: DEFAULT_BAND_DEPTH,
            poly_degree: DEFAULT_POLY_DEGREE,
        }
    }
}

/// The fitted colour field, evaluable anywhere.
#[derive(Clone, Debug)]
pub enum Fit<const D: usize> {
    Global(CubicRbf<D>),
    Local(PartitionOfUnity<D>),
    /// One fit per interface ([`components`]), each used nearest its own interface points.
    Split(Box<components::SplitFit<D>>),
    /// The global conic of a closed 2D interface corrected by a Fourier series of its residual.
    Spectral(Box<spectral::SpectralFit<D>>),
}

impl<const D: usize> Fit<D> {
    /// `C_rbf`, its gradient and Hessian at `x`.
    pub fn eval(&self, x: &Vector<D>) -> FieldEval<D> {
        match self {
            Fit::Global(f) => f.eval(x),
            Fit::Local(f) => f.eval(x),
            Fit::Split(f) => f.eval(x),
            Fit::Spectral(f) => f.eval(x),
        }
    }
    /// `C_rbf(x)`.
    pub fn value(&self, x: &Vector<D>) -> f64 {
        match self {
            Fit::Global(f) => f.value(x),
            Fit::Local(f) => f.value(x),
            Fit::Split(f) => f.value(x),
            Fit::Spectral(f) => f.value(x),
        }
    }
}

/// Result of [`reconstruct`]; per-particle vectors are indexed like the input positions.
#[derive(Clone, Debug)]
pub struct Reconstruction<const D: usize> {
    pub data_points: Vec<Vector<D>>,
    pub data_values: Vec<f64>,
    pub c_sph: Vec<f64>,
    pub grad_c_sph: Vec<Vector<D>>,
    pub in_band: Vec<bool>,
    /// Unit outward normal of `C_rbf` (zero outside the band).
    pub normal: Vec<Vector<D>>,
    /// Total curvature `(d-1) kappa_Eq4` (zero outside the band).
    pub kappa: Vec<f64>,
    /// `C_rbf` at the particle (band particles only; NaN outside the band, where it is not evaluated).
    pub c_rbf: Vec<f64>,
    /// Where `normal` and `kappa` were evaluated (the particle itself outside the band).
    pub eval_points: Vec<Vector<D>>,
    /// Particles whose curvature cannot be told apart from another interface's: a band
    /// particle within the kernel support of two interfaces of its cluster (a film or thread
    /// thinner than the support), or any particle of a cluster with no interior (a sliver, a
    /// lone particle), which gets no curvature.
    pub unresolved: Vec<bool>,
    /// Number of interfaces fitted, each on its own ([`components`]).
    pub interfaces: usize,
    /// `rho` in `dx`-scaled coordinates; `rho_scaled * dx^3` in input units (infinite for
    /// [`SolverKind::Adaptive`], whose fits are least-squares conics).
    pub rho_scaled: f64,
    pub fit: Fit<D>,
    pub params: ReconstructionParams,
}

impl<const D: usize> Reconstruction<D> {
    /// `C_rbf`, gradient and Hessian anywhere.
    pub fn evaluate(&self, x: &Vector<D>) -> FieldEval<D> {
        self.fit.eval(x)
    }

    /// Outward normal and total curvature of the level set of `C_rbf` through `x`.
    pub fn normal_and_curvature_at(&self, x: &Vector<D>) -> Option<(Vector<D>, f64)> {
        normal_and_curvature(&self.fit.eval(x))
    }

    /// `rho` in input units (the `smoothing` argument for scipy's `RBFInterpolator`).
    pub fn rho_input(&self) -> f64 {
        self.rho_scaled * self.params.spacing.powi(3)
    }
}

impl<const D: usize> Reconstruction<D> {
    /// The band particles' evaluation points: where the interface is, the seeds from which its
    /// contour or surface is traced.
    fn band_eval_points(&self) -> Vec<Vector<D>> {
        self.eval_points
            .iter()
            .zip(&self.in_band)
            .filter(|(_, b)| **b)
            .map(|(p, _)| *p)
            .collect()
    }
}

/// How far from its seeds, in smoothing lengths, a 3D surface is followed: from the data points
/// for a fit, from the particles projected onto the level set for `C_sph`. The data points lie
/// within a fraction of `h` of the interface they sample; beyond the fit is an extrapolation,
/// which for a drop broken into pieces can cross its level without end.
pub const SURFACE_REACH: f64 = 2.0;

impl Reconstruction<3> {
    /// Marching tetrahedra of `C_rbf = C_I` on a grid of spacing `grid_spacing` (input units),
    /// followed from the cells of the data points through the cells it crosses within
    /// [`SURFACE_REACH`] smoothing lengths of a data point ([`isosurface::isosurface_near`]).
    pub fn surface(&self, grid_spacing: f64) -> Triangulation {
        isosurface::isosurface_near(
            |x| self.fit.value(x),
            &self.data_points,
            grid_spacing,
            color::C_INTERFACE,
            SURFACE_REACH * self.params.h,
        )
    }

    /// Area of `C_rbf = C_I` (`chi = "auto"` in 3D), extrapolated from two coarse grids
    /// ([`isosurface::extrapolated_area`]).
    pub fn area(&self) -> f64 {
        isosurface::extrapolated_area(|g| self.surface(g), self.params.spacing)
    }
}

impl Reconstruction<2> {
    /// Marching squares of `C_rbf = C_I` on a grid of spacing `grid_spacing` (input units, e.g.
    /// `dx / 4`), visited within `2 h` of the band particles' evaluation points only
    /// ([`contour::colour_contour_near`]).
    pub fn contour(&self, grid_spacing: f64) -> Contour {
        let seeds = self.band_eval_points();
        contour::colour_contour_near(|x| self.fit.value(x), &seeds, grid_spacing, self.params.h)
    }

    /// Length of `C_rbf = C_I` (`chi = "auto"` in 2D): its vertices solved onto the level on a
    /// grid of one spacing near the band, the arcs through them summed
    /// ([`contour::level_contour_near`]).
    pub fn length(&self) -> f64 {
        let seeds = self.band_eval_points();
        contour::level_contour_near(
            |x| self.fit.value(x),
            &seeds,
            self.params.spacing,
            self.params.h,
        )
        .length
    }
}

fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    allowed: &'static str,
) -> Result<(), InterfaceError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(InterfaceError::InvalidParameter {
            name,
            value,
            allowed,
        })
    }
}

/// Reconstructs the interface of the particle set `positions` (one phase, colour 1, in vacuum):
/// the SPH colour field `C_sph` (paper Section IV-A), its data points near the `C_I` contour,
/// the smoothing fit `C_rbf` (Eq. 3 and Section III-B, or the adaptive conics), and the normal
/// and total curvature of its level set (Eq. 4) at every band particle.
///
/// A lattice disc of radius 20 spacings; the curvature is `1/R` on a circle:
///
/// ```
/// use meniscus::{Vector, reconstruct, ReconstructionParams};
///
/// let (dx, r) = (1e-4, 2e-3);
/// let n = (r / dx) as i32 + 1;
/// let disc: Vec<Vector<2>> = (-n..n)
///     .flat_map(|i| (-n..n).map(move |j| Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx)))
///     .filter(|x| x.norm() < r)
///     .collect();
/// let rec = reconstruct(&disc, &ReconstructionParams::new(dx))?;
/// let band: Vec<f64> = (0..disc.len()).filter(|&i| rec.in_band[i]).map(|i| rec.kappa[i]).collect();
/// let mean = band.iter().sum::<f64>() / band.len() as f64;
/// assert!((mean * r - 1.0).abs() < 0.01, "kappa R = {}", mean * r);
/// // the outward normal: along +x at the particle nearest (R, 0)
/// let edge = Vector::<2>::new(r, 0.0);
/// let i = (0..disc.len()).min_by(|&a, &b| (disc[a] - edge).norm().total_cmp(&(disc[b] - edge).norm())).unwrap();
/// assert!(rec.in_band[i] && rec.normal[i][0] > 0.99);
/// # Ok::<(), meniscus::interface::InterfaceError>(())
/// ```
pub fn reconstruct<const D: usize>(
    positions: &[Vector<D>],
    params: &ReconstructionParams,
) -> Result<Reconstruction<D>, InterfaceError> {
    check_params(positions, params)?;
    let p = params;
    let kernel = AnyKernel::new(p.kernel, p.h, D);
    let sampler = ColorSampler::new(positions, kernel, p.spacing);
    let clusters = components::label_within(positions, components::CLUSTER_LINK * p.spacing);
    let (c_sph, grad_c_sph): (Vec<f64>, Vec<Vector<D>>) = if clusters.1 > 1 {
        positions
            .par_iter()
            .zip(&clusters.0)
            .map(|(x, &k)| sampler.of_cluster(&clusters.0, k).value_and_gradient(x))
            .unzip()
    } else {
        positions
            .par_iter()
            .map(|x| sampler.value_and_gradient(x))
            .unzip()
    };
    reconstruct_from(&sampler, positions, (c_sph, grad_c_sph), &clusters, p)
}

/// The checks of [`reconstruct`]'s parameters and input.
fn check_params<const D: usize>(
    positions: &[Vector<D>],
    params: &ReconstructionParams,
) -> Result<(), InterfaceError> {
    let p = params;
    check("spacing", p.spacing, p.spacing > 0.0, "> 0")?;
    check("h", p.h, p.h > 0.0, "> 0")?;
    check("eta", p.eta, (0.0..1.0).contains(&p.eta), "in [0, 1)")?;
    check(
        "band_threshold",
        p.band_threshold,
        p.band_threshold >= 0.0,
        ">= 0 (units of 1/h)",
    )?;
    check(
        "band_depth",
        p.band_depth,
        p.band_depth > 0.0,
        "> 0 (units of h)",
    )?;
    if positions.len() < D + 2 {
        return Err(InterfaceError::TooFewParticles {
            got: positions.len(),
            need: D + 2,
        });
    }
    if positions.iter().any(|x| x.iter().any(|v| !v.is_finite())) {
        return Err(InterfaceError::InvalidInput("non-finite particle position"));
    }
    Ok(())
}

/// [`reconstruct`] with the colour at the particles taken from the time step's neighbour list at
/// the same positions (built with the reconstruction's kernel), so that the colour needs no
/// search of its own.
pub fn reconstruct_with_neighbors<const D: usize>(
    positions: &[Vector<D>],
    nl: &NeighborList<D>,
    params: &ReconstructionParams,
) -> Result<Reconstruction<D>, InterfaceError> {
    let kernel = AnyKernel::new(params.kernel, params.h, D);
    let link = components::CLUSTER_LINK * params.spacing;
    if nl.len() != positions.len() || nl.support() != kernel.support() || link > nl.support() {
        return reconstruct(positions, params);
    }
    check_params(positions, params)?;
    let sampler = ColorSampler::new(positions, kernel, params.spacing);
    let clusters = components::label_from_list(nl, link);
    let labels = (clusters.1 > 1).then_some(clusters.0.as_slice());
    let colour = color::colour_of_clusters(nl, &kernel, params.spacing, labels);
    reconstruct_from(&sampler, positions, colour, &clusters, params)
}

/// Below this largest colour no particle has the fluid all around it: a line or a sliver of
/// particles thinner than the kernel support, whose `C_sph = C_I` contour is not an interface.
/// Quintic kernel, `h = dx`, strips of lattice rows: one row 0.56, two 0.77, three 0.99; a
/// lattice drop's interior 1.
pub const NO_INTERIOR_COLOUR: f64 = 0.9;

/// One cluster's data points and the fits of its interfaces (with their interface points).
struct ClusterFits<const D: usize> {
    points: Vec<Vector<D>>,
    values: Vec<f64>,
    fits: Vec<(Fit<D>, Vec<Vector<D>>, f64)>,
}

/// The data points of one cluster (`idx`: its particles, `None` for every particle) and a fit
/// per interface ([`components::label_interfaces`]).
fn fit_cluster<const D: usize>(
    sampler: &ColorSampler<'_, D>,
    positions: &[Vector<D>],
    colour: (&[f64], &[Vector<D>]),
    idx: Option<&[usize]>,
    p: &ReconstructionParams,
) -> Result<ClusterFits<D>, InterfaceError> {
    let dp = match idx {
        None => data_points::place(sampler, positions, colour, p.spacing, p.placement)?,
        Some(idx) => {
            let pos: Vec<Vector<D>> = idx.iter().map(|&i| positions[i]).collect();
            let c: Vec<f64> = idx.iter().map(|&i| colour.0[i]).collect();
            let g: Vec<Vector<D>> = idx.iter().map(|&i| colour.1[i]).collect();
            data_points::place(sampler, &pos, (&c, &g), p.spacing, p.placement)?
        }
    };
    let tangential = match p.placement {
        Placement::Normal {
            tangential_spacing, ..
        } => tangential_spacing,
        Placement::Grid { .. } => 1.0,
    };
    let link = components::INTERFACE_LINK * tangential * p.spacing;
    let (labels, count) = components::label_interfaces(&dp.points, &dp.values, link);
    let mut fits = Vec::new();
    let mut first_err = None;
    for k in 0..count as u32 {
        // One interface (the common case) fits the data points as they are, without a copy.
        let subset: (Vec<Vector<D>>, Vec<f64>);
        let (pts, vals): (&[Vector<D>], &[f64]) = if count == 1 {
            (&dp.points, &dp.values)
        } else {
            subset = (0..dp.points.len())
                .filter(|&j| labels[j] == k)
                .map(|j| (dp.points[j], dp.values[j]))
                .unzip();
            (&subset.0, &subset.1)
        };
        match fit_data(pts, vals, p) {
            Ok((fit, rho)) => {
                let on_level = data_points::on_level_points(pts, vals);
                let on = if on_level.is_empty() {
                    pts.to_vec()
                } else {
                    on_level
                };
                fits.push((fit, on, rho));
            }
            Err(e) => {
                first_err.get_or_insert(e);
            }
        }
    }
    if fits.is_empty() {
        return Err(first_err.unwrap_or(InterfaceError::NoInterface));
    }
    Ok(ClusterFits {
        points: dp.points,
        values: dp.values,
        fits,
    })
}

/// The reconstruction once the colour and its gradient at the particles are known; `clusters`
/// are the particles' cluster labels and their count ([`components`]), the colour that of each
/// particle's own cluster.
fn reconstruct_from<const D: usize>(
    sampler: &ColorSampler<'_, D>,
    positions: &[Vector<D>],
    colour: (Vec<f64>, Vec<Vector<D>>),
    clusters: &(Vec<u32>, usize),
    p: &ReconstructionParams,
) -> Result<Reconstruction<D>, InterfaceError> {
    let (c_sph, grad_c_sph) = colour;
    let max_colour = c_sph.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if max_colour < NO_INTERIOR_COLOUR {
        return Err(InterfaceError::NoInterior { max_colour });
    }
    let candidate: Vec<bool> = grad_c_sph
        .iter()
        .map(|g| g.norm() * p.h > p.band_threshold)
        .collect();
    if !candidate.iter().any(|&b| b) {
        return Err(InterfaceError::NoInterface);
    }
    let (labels, count) = (&clusters.0, clusters.1);
    let mut data_points = Vec::new();
    let mut data_values = Vec::new();
    // (fit, interface points, cluster)
    let mut fits: Vec<(Fit<D>, Vec<Vector<D>>, u32)> = Vec::new();
    let mut rho = f64::NAN;
    let mut first_err = None;
    // Clusters without interior (a sliver, a lone particle) have no interface to reconstruct;
    // their particles get no curvature and are flagged.
    let mut no_interior = vec![false; count];
    let members: Vec<Vec<usize>> = if count > 1 {
        let mut m = vec![Vec::new(); count];
        for (i, &k) in labels.iter().enumerate() {
            m[k as usize].push(i);
        }
        m
    } else {
        Vec::new()
    };
    for k in 0..count {
        let result = if count == 1 {
            fit_cluster(sampler, positions, (&c_sph, &grad_c_sph), None, p)
        } else {
            let idx = &members[k];
            if idx.iter().all(|&i| c_sph[i] < NO_INTERIOR_COLOUR) {
                no_interior[k] = true;
                continue;
            }
            if !idx.iter().any(|&i| candidate[i]) {
                continue;
            }
            let own = sampler.of_cluster(labels, k as u32);
            fit_cluster(&own, positions, (&c_sph, &grad_c_sph), Some(idx), p)
        };
        match result {
            Ok(cf) => {
                data_points.extend(cf.points);
                data_values.extend(cf.values);
                for (fit, on, r) in cf.fits {
                    if rho.is_nan() {
                        rho = r;
                    }
                    fits.push((fit, on, k as u32));
                }
            }
            Err(e) => {
                first_err.get_or_insert(e);
            }
        }
    }
    if fits.is_empty() {
        return Err(first_err.unwrap_or(InterfaceError::NoInterface));
    }
    let max_depth = p.band_depth * p.h;
    let support = AnyKernel::new(p.kernel, p.h, D).support();
    let cluster_of: Vec<u32> = fits.iter().map(|f| f.2).collect();
    let fit = if fits.len() == 1 {
        fits.pop().map(|f| f.0).expect("one fit")
    } else {
        let reach = max_depth.max(support) + 2.0 * p.spacing;
        Fit::Split(Box::new(components::SplitFit::new(
            fits.into_iter().map(|(f, on, _)| (f, on)).collect(),
            reach,
        )))
    };
    // (eval point, normal, kappa, C_rbf, in band, unresolved)
    type Row<const D: usize> = (Vector<D>, Vector<D>, f64, f64, bool, bool);
    let results: Vec<Row<D>> = positions
        .par_iter()
        .enumerate()
        .map(|(i, x)| {
            let outside = (*x, Vector::zeros(), 0.0, f64::NAN, false, false);
            let k = labels[i];
            if no_interior[k as usize] {
                return (*x, Vector::zeros(), 0.0, f64::NAN, false, true);
            }
            if !candidate[i] {
                return outside;
            }
            let (own, unresolved): (&Fit<D>, bool) = match &fit {
                Fit::Split(s) => {
                    let Some(j) = s.nearest(x, |j| cluster_of[j] == k) else {
                        return outside;
                    };
                    let near = s.fits_within(x, support);
                    let same = near.iter().filter(|&&j| cluster_of[j] == k).count();
                    (&s.fits()[j], same > 1)
                }
                f => (f, false),
            };
            let at_x = own.eval(x);
            let c_here = at_x.value;
            let Some(foot) = project_to_level(|y| own.eval(y), x, Some(at_x), C_INTERFACE, 8, p.h)
                .filter(|s| (s - x).norm() <= max_depth)
            else {
                return (*x, Vector::zeros(), 0.0, c_here, false, unresolved);
            };
            let site = match p.eval_at {
                EvalAt::Particle => *x,
                EvalAt::Interface => foot,
            };
            match normal_and_curvature(&own.eval(&site)) {
                Some((n, kappa)) => (site, n, kappa, c_here, true, unresolved),
                None => (*x, Vector::zeros(), 0.0, c_here, true, unresolved),
            }
        })
        .collect();
    let in_band: Vec<bool> = results.iter().map(|r| r.4).collect();
    if !in_band.iter().any(|&b| b) {
        return Err(InterfaceError::NoInterface);
    }
    let interfaces = match &fit {
        Fit::Split(s) => s.len(),
        _ => 1,
    };
    Ok(Reconstruction {
        data_points,
        data_values,
        c_sph,
        grad_c_sph,
        in_band,
        eval_points: results.iter().map(|r| r.0).collect(),
        normal: results.iter().map(|r| r.1).collect(),
        kappa: results.iter().map(|r| r.2).collect(),
        c_rbf: results.iter().map(|r| r.3).collect(),
        unresolved: results.iter().map(|r| r.5).collect(),
        interfaces,
        rho_scaled: rho,
        fit,
        params: *p,
    })
}

/// Fits the colour field to given data points with the solver, smoothing and polynomial degree
/// of `params` (the fit stage of [`reconstruct`], on its own so that its cost can be measured
/// against the number of data points). Returns the fit and its `rho` in `dx`-scaled coordinates
/// (infinite for [`SolverKind::Adaptive`]).
pub fn fit_data<const D: usize>(
    points: &[Vector<D>],
    values: &[f64],
    params: &ReconstructionParams,
) -> Result<(Fit<D>, f64), InterfaceError> {
    let p = params;
    if points.len() != values.len() {
        return Err(InterfaceError::InvalidInput(
            "data points and values differ in length",
        ));
    }
    if points.is_empty() {
        return Err(InterfaceError::NoInterface);
    }
    let rho = rho_from_eta(p.eta);
    let choice = match p.smoothing {
        SmoothingRule::Fixed => RhoChoice::Fixed(rho),
        SmoothingRule::Gcv { rho_min, rho_max } => RhoChoice::Gcv {
            lo: rho_min,
            hi: rho_max,
        },
        SmoothingRule::Discrepancy { noise } => discrepancy_target(points, values, noise, p)?,
    };
    let fit = match p.solver {
        SolverKind::Global => {
            let n = points.len() as f64;
            let origin = points.iter().sum::<Vector<D>>() / n;
            Fit::Global(CubicRbf::fit_poly(
                points,
                values,
                origin,
                p.spacing,
                choice,
                p.poly_degree,
            )?)
        }
        SolverKind::Local(lp) => Fit::Local(PartitionOfUnity::fit_poly(
            points,
            values,
            p.spacing,
            choice,
            lp,
            p.poly_degree,
        )?),
        SolverKind::Adaptive(ap) => {
            adaptive::fit_adaptive(points, values, p.spacing, ap, p.poly_degree)?
        }
    };
    let rho = match (&fit, p.solver) {
        (_, SolverKind::Adaptive(_)) => f64::INFINITY,
        (Fit::Global(f), _) => f.rho(),
        (_, _) => rho,
    };
    Ok((fit, rho))
}

/// Bounds of the discrepancy principle's `rho` (scaled coordinates): from nearly interpolating
/// to the polynomial tail's least-squares limit.
pub const DISCREPANCY_RHO: (f64, f64) = (1e-2, 1e10);

/// The discrepancy principle's target for these data points: the scatter (given, or estimated
/// from the points on the interface level) times the colour's slope across the interface,
/// `C_I -+ offset dx g0` at the normal placement's off points (scaled coordinates: per `dx`).
fn discrepancy_target<const D: usize>(
    points: &[Vector<D>],
    values: &[f64],
    noise: f64,
    p: &ReconstructionParams,
) -> Result<RhoChoice, InterfaceError> {
    check(
        "smoothing.noise",
        noise,
        noise >= 0.0,
        ">= 0 (units of dx; 0 estimates it)",
    )?;
    let on = data_points::on_level_points(points, values);
    let sigma = if noise > 0.0 {
        noise
    } else {
        let source = if on.len() >= 8 { &on[..] } else { points };
        noise::DISCREPANCY_FACTOR
            * noise::estimate_noise(source, p.spacing).ok_or(InterfaceError::TooFewDataPoints {
                got: source.len(),
                need: 8,
            })?
    };
    let slope = match p.placement {
        Placement::Normal { offset, .. } => {
            let off: Vec<f64> = values
                .iter()
                .filter(|v| !data_points::on_level(**v))
                .map(|v| (v - C_INTERFACE).abs() / offset)
                .collect();
            off.iter().sum::<f64>() / off.len().max(1) as f64
        }
        Placement::Grid { .. } => {
            let n = points.len() as f64;
            let origin = points.iter().sum::<Vector<D>>() / n;
            let conic = CubicRbf::fit_polynomial(points, values, origin, p.spacing, 2)?;
            points
                .iter()
                .map(|x| conic.eval(x).gradient.norm() * p.spacing)
                .sum::<f64>()
                / n
        }
    };
    let (lo, hi) = DISCREPANCY_RHO;
    Ok(RhoChoice::Discrepancy {
        lo,
        hi,
        rms: sigma * slope,
    })
}

/// Morris (2000) CSF curvature `kappa = -div n_hat`, `n_hat = grad C / |grad C|` from the SPH colour
/// gradient (nominal volume `spacing^D`), for comparison with the RBF curvature.
///
/// Only neighbours with a valid normal (`|grad C| h > MORRIS_NORMAL_THRESHOLD`) enter, and the
/// divergence is normalised by their Shepard sum `sum_j V W_ij` as Morris does to make up for the
/// missing neighbours. The result is a total curvature (`1/R` on a circle), zero where the
/// particle's own normal is not valid.
pub fn morris_curvature<const D: usize>(
    positions: &[Vector<D>],
    kernel: &AnyKernel,
    spacing: f64,
) -> Vec<f64> {
    if positions.is_empty() {
        return Vec::new();
    }
    let nl = NeighborList::build(positions, kernel, &crate::neighbors::Domain::Free);
    let (_, grads) = color::colour_at_particles(&nl, kernel, spacing);
    morris_curvature_in(&nl, &grads, kernel, spacing, MORRIS_NORMAL_THRESHOLD)
        .into_iter()
        .map(|k| k.unwrap_or(0.0))
        .collect()
}

/// [`morris_curvature`] from the colour gradients `grads` at the particles (nominal volume
/// `spacing^D`) and their neighbour list `nl` (built with `kernel`), at every particle whose own `|grad C| h` exceeds `own_threshold` and
/// that has a neighbour with a valid normal (`None` elsewhere): the divergence runs over those
/// neighbours, and the particle's own normal is its colour gradient's direction. With
/// `own_threshold` below [`MORRIS_NORMAL_THRESHOLD`] this reaches the second particle row,
/// which the band of the surface pressure needs (see [`DEFAULT_BAND_THRESHOLD`]), and no further:
/// a particle deep inside has no neighbour with a valid normal.
pub fn morris_curvature_in<const D: usize>(
    nl: &NeighborList<D>,
    grads: &[Vector<D>],
    kernel: &AnyKernel,
    spacing: f64,
    own_threshold: f64,
) -> Vec<Option<f64>> {
    let n = nl.len();
    if n == 0 {
        return Vec::new();
    }
    let volume = spacing.powi(D as i32);
    let h = kernel.h();
    let direction = |g: &Vector<D>, threshold: f64| {
        let gn = g.norm();
        (gn * h > threshold).then(|| g / gn)
    };
    let normals: Vec<Option<Vector<D>>> = grads
        .iter()
        .map(|g| direction(g, MORRIS_NORMAL_THRESHOLD))
        .collect();
    let own: Vec<Option<f64>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let ni = normals[i]?;
            let mut div = 0.0;
            let mut shepard = 0.0;
            for p in nl.of(i) {
                if let Some(nj) = normals[p.j()] {
                    div += volume * (nj - ni).dot(&p.grad_w());
                    shepard += volume * kernel.w(p.r());
                }
            }
            // The particle itself, which the list leaves out: `n_i - n_i = 0` in the divergence.
            shepard += volume * kernel.w(0.0);
            (shepard > 0.0).then(|| -div / shepard)
        })
        .collect();
    // Below the normal threshold the particle's own normal is noise: take the Shepard mean of
    // its neighbours' curvatures instead.
    (0..n)
        .into_par_iter()
        .map(|i| {
            if own[i].is_some() || normals[i].is_some() {
                return own[i];
            }
            direction(&grads[i], own_threshold)?;
            // The particle itself has no curvature of its own here, so it adds nothing.
            let (mut sum, mut shepard) = (0.0, 0.0);
            for p in nl.of(i) {
                if let Some(k) = own[p.j()] {
                    let w = kernel.w(p.r());
                    sum += w * k;
                    shepard += w;
                }
            }
            (shepard > 0.0).then(|| sum / shepard)
        })
        .collect()
}
