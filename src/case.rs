//! The TOML case file: its schema (serde), its validation into a typed [`Case`], and the
//! simulation it builds.
//!
//! Every error is one line naming the field and the allowed range; unknown keys are rejected.

use crate::Vector;
use crate::interface::{
    EvalAt, LocalParams, Placement, ReconstructionParams, SmoothingRule, SolverKind,
};
use crate::kernel::{AnyKernel, Kernel, KernelKind};
use crate::layout::Shape;
use crate::neighbors::Domain;
use crate::particles::Particles;
use crate::projection::Preconditioner;
use crate::projection::default_surface_threshold;
use crate::shifting::ShiftingParams;
use crate::solver::{Simulation, SolverParams, TimeStepping};
use crate::sph::ViscousForm;
use crate::surface_tension::{
    Chi, ForceDirection, MorrisCsf, NoSurfaceTension, RbfCsf, SurfaceTension,
};
use crate::viscosity::ViscositySolver;
use crate::walls::{Slip, Wall, WallShape, Walls};
use serde::Deserialize;
use std::path::Path;

/// The solver's default tangential spacing of the normal triples, in spacings: 2D, 3D. A surface
/// holds the square of the points a curve does, and in 3D one spacing gives the same curvature
/// as half a spacing (spheres of R/dx 10 and 20 within 0.05-0.11%, a 2:1:1 ellipsoid 0.96-0.97%,
/// lattice and jittered, `cargo test --release --test reconstruction_3d -- --nocapture`; with
/// half a spacing 0.05-0.11% and 0.95-0.96%) from a quarter of the data points, at a third to
/// half of the placement's cost.
pub const DEFAULT_TANGENTIAL_SPACING: [f64; 2] = [0.5, 1.0];

/// A bad case file: one line that says where and what.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{0}")]
pub struct CaseError(pub String);

fn err<T>(msg: impl Into<String>) -> Result<T, CaseError> {
    Err(CaseError(msg.into()))
}

/// The case file as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFile {
    /// Spatial dimension, 2 or 3.
    pub dimension: usize,
    /// A name for reports (default: the file name).
    pub name: Option<String>,
    /// Gravity vector (default zero).
    pub gravity: Option<Vec<f64>>,
    pub fluid: FluidSpec,
    pub particles: ParticlesSpec,
    #[serde(default)]
    pub initial_velocity: VelocitySpec,
    #[serde(default)]
    pub domain: DomainSpec,
    #[serde(default)]
    pub surface_tension: SurfaceTensionSpec,
    pub time: TimeSpec,
    #[serde(default)]
    pub numerics: NumericsSpec,
    #[serde(default)]
    pub output: OutputSpec,
    /// Solid walls (`[[walls]]`), none by default.
    #[serde(default)]
    pub walls: Vec<WallSpec>,
}

/// One `[[walls]]` entry: a solid and its wall condition.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum WallSpec {
    /// The half-space behind a plane (a line in 2D) through `point`; `normal` points into the
    /// fluid; filled within `[min, max]` (default: the periodic box).
    Plane {
        point: Vec<f64>,
        normal: Vec<f64>,
        min: Option<Vec<f64>>,
        max: Option<Vec<f64>>,
        #[serde(default)]
        slip: Slip,
        contact_angle: Option<f64>,
    },
    /// A tank: the fluid inside the box, the solid around it.
    BoxInside {
        min: Vec<f64>,
        max: Vec<f64>,
        #[serde(default)]
        slip: Slip,
        contact_angle: Option<f64>,
    },
    /// A solid box.
    BoxOutside {
        min: Vec<f64>,
        max: Vec<f64>,
        #[serde(default)]
        slip: Slip,
        contact_angle: Option<f64>,
    },
    /// A disc (2D) or a cylinder along `axis` (3D): a solid obstacle, or with `inside = true` a
    /// pipe holding the fluid.
    #[serde(alias = "circle")]
    Cylinder {
        center: Vec<f64>,
        radius: f64,
        axis: Option<Vec<f64>>,
        #[serde(default)]
        inside: bool,
        min: Option<Vec<f64>>,
        max: Option<Vec<f64>>,
        #[serde(default)]
        slip: Slip,
        contact_angle: Option<f64>,
    },
    /// A polygon (2D): a solid obstacle, or with `inside = true` a container.
    Polygon {
        vertices: Vec<Vec<f64>>,
        #[serde(default)]
        inside: bool,
        #[serde(default)]
        slip: Slip,
        contact_angle: Option<f64>,
    },
    /// A closed triangle mesh from an STL or OBJ file (3D), scaled by `scale` and moved by
    /// `offset`: a solid obstacle, or with `inside = true` a container. A relative `file` is
    /// relative to the case file's folder (to the working folder for case text).
    Mesh {
        file: String,
        #[serde(default = "one")]
        scale: f64,
        offset: Option<Vec<f64>>,
        #[serde(default)]
        inside: bool,
        min: Option<Vec<f64>>,
        max: Option<Vec<f64>>,
        #[serde(default)]
        slip: Slip,
        contact_angle: Option<f64>,
    },
}

/// The walls of `specs` filled with boundary particles to `fill_depth` (at least the kernel
/// support), or `None` without walls; `fluid` is checked to keep clear of every wall.
fn walls_of<const D: usize>(
    specs: &[WallSpec],
    spacing: f64,
    support: f64,
    fill_depth: f64,
    domain: &Domain<D>,
    fluid: &[(String, Vec<Vector<D>>)],
) -> Result<Option<Walls<D>>, CaseError> {
    if specs.is_empty() {
        return Ok(None);
    }
    let mut walls = Vec::with_capacity(specs.len());
    let mut bounds_of = Vec::with_capacity(specs.len());
    for (k, spec) in specs.iter().enumerate() {
        let key = |f: &str| format!("walls[{k}].{f}");
        let periodic_bounds = match domain {
            Domain::Periodic { min, max } => Some((*min, *max)),
            Domain::Free => None,
        };
        let given_bounds = |min: &Option<Vec<f64>>,
                            max: &Option<Vec<f64>>|
         -> Result<Option<(Vector<D>, Vector<D>)>, CaseError> {
            match (min, max) {
                (Some(lo), Some(hi)) => {
                    let (lo, hi) = (vector::<D>(&key("min"), lo)?, vector::<D>(&key("max"), hi)?);
                    if (0..D).any(|a| hi[a] <= lo[a]) {
                        return err(format!(
                            "{}: must exceed {} in every axis",
                            key("max"),
                            key("min")
                        ));
                    }
                    Ok(Some((lo, hi)))
                }
                (None, None) => Ok(periodic_bounds),
                _ => err(format!("walls[{k}]: give both min and max, or neither")),
            }
        };
        let (shape, slip, angle, bounds) = match spec {
            WallSpec::Plane {
                point,
                normal,
                min,
                max,
                slip,
                contact_angle,
            } => {
                let normal: Vector<D> = vector(&key("normal"), normal)?;
                if normal.norm() == 0.0 {
                    return err(format!("{}: must not be zero", key("normal")));
                }
                let bounds = given_bounds(min, max)?;
                if bounds.is_none() {
                    return err(format!(
                        "walls[{k}]: a plane needs min and max (the region it spans) outside a periodic domain"
                    ));
                }
                (
                    WallShape::Plane {
                        point: vector(&key("point"), point)?,
                        normal: normal.normalize(),
                    },
                    *slip,
                    *contact_angle,
                    bounds,
                )
            }
            WallSpec::BoxInside {
                min,
                max,
                slip,
                contact_angle,
            }
            | WallSpec::BoxOutside {
                min,
                max,
                slip,
                contact_angle,
            } => {
                let (lo, hi) =
                    given_bounds(&Some(min.clone()), &Some(max.clone()))?.expect("both given");
                let shape = if matches!(spec, WallSpec::BoxInside { .. }) {
                    WallShape::BoxInside { min: lo, max: hi }
                } else {
                    WallShape::BoxOutside { min: lo, max: hi }
                };
                (shape, *slip, *contact_angle, periodic_bounds)
            }
            WallSpec::Cylinder {
                center,
                radius,
                axis,
                inside,
                min,
                max,
                slip,
                contact_angle,
            } => {
                let axis = match axis {
                    Some(a) => {
                        let a: Vector<D> = vector(&key("axis"), a)?;
                        if a.norm() == 0.0 {
                            return err(format!("{}: must not be zero", key("axis")));
                        }
                        a.normalize()
                    }
                    None if D == 2 => Vector::<D>::zeros(),
                    None => {
                        return err(format!("{}: a cylinder in 3D needs its axis", key("axis")));
                    }
                };
                let bounds = given_bounds(min, max)?;
                (
                    WallShape::Cylinder {
                        center: vector(&key("center"), center)?,
                        radius: positive(&key("radius"), *radius)?,
                        axis,
                        inside: *inside,
                    },
                    *slip,
                    *contact_angle,
                    bounds,
                )
            }
            WallSpec::Polygon {
                vertices,
                inside,
                slip,
                contact_angle,
            } => {
                if D != 2 {
                    return err(format!("walls[{k}]: a polygon is for dimension = 2"));
                }
                let vertices = vertices
                    .iter()
                    .enumerate()
                    .map(|(v, x)| vector::<D>(&key(&format!("vertices[{v}]")), x))
                    .collect::<Result<Vec<_>, _>>()?;
                (
                    WallShape::Polygon {
                        vertices,
                        inside: *inside,
                    },
                    *slip,
                    *contact_angle,
                    periodic_bounds,
                )
            }
            WallSpec::Mesh {
                file,
                scale,
                offset,
                inside,
                min,
                max,
                slip,
                contact_angle,
            } => {
                if D != 3 {
                    return err(format!(
                        "walls[{k}]: a mesh is for dimension = 3 (in 2D use a polygon)"
                    ));
                }
                let scale = positive(&key("scale"), *scale)?;
                let offset: Vector<D> = match offset {
                    Some(o) => vector(&key("offset"), o)?,
                    None => Vector::<D>::zeros(),
                };
                let mesh = crate::walls::mesh::TriangleMesh::read(
                    Path::new(file),
                    scale,
                    nalgebra::Vector3::new(offset[0], offset[1], offset[2]),
                )
                .map_err(|e| CaseError(format!("{}: {e}", key("file"))))?;
                if !*inside {
                    let (lo, hi) = mesh.bounds();
                    let thinnest = (hi - lo).min();
                    if thinnest < support {
                        return err(format!(
                            "walls[{k}] is {thinnest:.3e} thick; a solid needs at least the kernel support {support:.3e}, or fluid on its two sides would see each other"
                        ));
                    }
                }
                (
                    WallShape::Mesh {
                        mesh: std::sync::Arc::new(mesh),
                        inside: *inside,
                    },
                    *slip,
                    *contact_angle,
                    given_bounds(min, max)?,
                )
            }
        };
        shape
            .check()
            .map_err(|e| CaseError(format!("walls[{k}]: {e}")))?;
        let angle = match angle {
            Some(a) if a.is_finite() && a > 0.0 && a < 180.0 => a,
            Some(a) => {
                return err(format!(
                    "{} = {a}: must be in (0, 180) degrees",
                    key("contact_angle")
                ));
            }
            None => 90.0,
        };
        if let WallShape::BoxOutside { min, max } = &shape {
            let thinnest = (0..D)
                .map(|a| max[a] - min[a])
                .fold(f64::INFINITY, f64::min);
            if thinnest < support {
                return err(format!(
                    "walls[{k}] is {thinnest:.3e} thick; a solid needs at least the kernel support {support:.3e}, or fluid on its two sides would see each other"
                ));
            }
        }
        walls.push(Wall {
            shape,
            slip,
            contact_angle: angle.to_radians(),
        });
        bounds_of.push(bounds);
    }
    let layers = (fill_depth.max(support) / spacing - 1e-9).ceil().max(1.0);
    let all =
        Walls::new(walls.clone(), &bounds_of, spacing, layers * spacing).map_err(CaseError)?;
    for (name, points) in fluid {
        for (k, wall) in walls.iter().enumerate() {
            let close = points
                .iter()
                .filter(|x| wall.shape.signed_distance(x) < 0.25 * spacing)
                .count();
            if close > 0 {
                return err(format!(
                    "{name} overlaps walls[{k}]: {close} particles lie inside it or within a quarter spacing of it"
                ));
            }
        }
    }
    Ok(Some(all))
}

/// `[fluid]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidSpec {
    /// Density `rho`, kg/m^3.
    pub density: f64,
    /// Dynamic viscosity `mu`, Pa s.
    pub viscosity: f64,
    /// Surface-tension coefficient `sigma`, N/m.
    #[serde(default)]
    pub surface_tension: f64,
}

/// `[particles]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticlesSpec {
    /// Lattice spacing `dx`, m.
    pub spacing: f64,
    /// `h / dx`.
    #[serde(default = "one")]
    pub h_ratio: f64,
    /// The region filled with particles.
    pub shape: ShapeSpec,
    /// Further regions, each filled with its own lattice (several drops); none may overlap
    /// another.
    #[serde(default)]
    pub also: Vec<ShapeSpec>,
}

fn one() -> f64 {
    1.0
}

/// `particles.shape`.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    Rectangle {
        center: Vec<f64>,
        size: Vec<f64>,
    },
    Circle {
        center: Vec<f64>,
        radius: f64,
    },
    Ellipse {
        center: Vec<f64>,
        semi_axes: Vec<f64>,
    },
    /// A liquid column (jet) along `axis`, optionally perturbed by
    /// `amplitude cos(2 pi s / wavelength)` of its radius.
    Cylinder {
        center: Vec<f64>,
        radius: f64,
        /// `"x"`, `"y"` or `"z"`.
        axis: String,
        length: f64,
        #[serde(default)]
        amplitude: f64,
        wavelength: Option<f64>,
    },
}

/// The shape of `spec` (named `name` in messages), checked to span at least 4 spacings and at
/// most [`MAX_PARTICLES`] particles.
fn shape_of<const D: usize>(
    name: &str,
    spec: &ShapeSpec,
    spacing: f64,
) -> Result<Shape<D>, CaseError> {
    let key = |k: &str| format!("{name}.{k}");
    let shape = match spec {
        ShapeSpec::Rectangle { center, size } => Shape::Rectangle {
            center: vector(&key("center"), center)?,
            size: positive_vector(&key("size"), size)?,
        },
        ShapeSpec::Circle { center, radius } => Shape::Circle {
            center: vector(&key("center"), center)?,
            radius: positive(&key("radius"), *radius)?,
        },
        ShapeSpec::Ellipse { center, semi_axes } => Shape::Ellipse {
            center: vector(&key("center"), center)?,
            semi_axes: positive_vector(&key("semi_axes"), semi_axes)?,
        },
        ShapeSpec::Cylinder {
            center,
            radius,
            axis,
            length,
            amplitude,
            wavelength,
        } => {
            let a = match axis.as_str() {
                "x" => 0,
                "y" => 1,
                "z" if D == 3 => 2,
                other => {
                    return Err(CaseError(format!(
                        "{} = {other:?}: must be one of \"x\", \"y\"{}",
                        key("axis"),
                        if D == 3 { ", \"z\"" } else { "" }
                    )));
                }
            };
            if !(amplitude.is_finite() && amplitude.abs() < 1.0) {
                return Err(CaseError(format!(
                    "{} = {amplitude}: must be in (-1, 1), a fraction of the radius",
                    key("amplitude")
                )));
            }
            let length = positive(&key("length"), *length)?;
            Shape::Cylinder {
                center: vector(&key("center"), center)?,
                radius: positive(&key("radius"), *radius)?,
                axis: a,
                length,
                amplitude: *amplitude,
                wavelength: positive(&key("wavelength"), wavelength.unwrap_or(length))?,
            }
        }
    };
    let half: Vector<D> = shape.half_extent();
    let smallest = 2.0 * half.iter().cloned().fold(f64::INFINITY, f64::min);
    if smallest < 4.0 * spacing {
        return err(format!(
            "particles.spacing = {spacing}: {name} is only {smallest:e} across; it needs at least 4 spacings"
        ));
    }
    let estimate: f64 = half.iter().map(|h| 2.0 * h / spacing + 2.0).product();
    if estimate > MAX_PARTICLES as f64 {
        return err(format!(
            "particles.spacing = {spacing}: {name} would hold about {estimate:.2e} particles; at most {MAX_PARTICLES:e}"
        ));
    }
    Ok(shape)
}

/// `[initial_velocity]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum VelocitySpec {
    /// At rest.
    #[default]
    Zero,
    /// The same velocity everywhere.
    Uniform { value: Vec<f64> },
    /// `u = -U cos(kx) sin(ky)`, `v = U sin(kx) cos(ky)`, `k = 2 pi / L` of the periodic box (2D).
    TaylorGreen { amplitude: f64 },
    /// The divergence-free drop-oscillation field (DESIGN.md; Morris 2000) about the shape's centre:
    /// `u = U0 (x/r0)(1 - y^2/(r0 r)) e^(-r/r0)`, `v = -U0 (y/r0)(1 - x^2/(r0 r)) e^(-r/r0)` (2D).
    Oscillation { u0: f64, r0: f64 },
}

/// `[domain]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DomainSpec {
    #[default]
    Free,
    Periodic {
        min: Vec<f64>,
        max: Vec<f64>,
    },
}

/// `[surface_tension]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceTensionSpec {
    /// Which model.
    #[serde(default)]
    pub model: ModelSpec,
    /// Smoothing `eta` of the RBF fit in `dx`-scaled coordinates: `"default"`, `"discrepancy"` (the
    /// discrepancy principle per fit) or a number in [0, 1).
    pub eta: Option<NumberOr>,
    /// `chi`: `"auto"`, `"interface"` or a number > 0.
    pub chi: Option<NumberOr>,
    /// Fit solver.
    pub solver: Option<SolverSpec>,
    /// Where curvature is evaluated: `"interface"` or `"particle"`.
    pub eval_at: Option<EvalAt>,
    /// Where the data points of the fit are placed.
    pub placement: Option<PlacementSpec>,
    /// Tangential spacing of the normal triples, in units of `dx`.
    pub tangential_spacing: Option<f64>,
    /// Which way the `rbf` force points: `"fit"` or `"colour"`.
    pub force_direction: Option<ForceDirection>,
}

/// `surface_tension.solver`: how the colour field's data points are fitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverSpec {
    /// Least-squares conics over shape-following patches (the default).
    Adaptive,
    /// One dense smoothing RBF fit of all data points (the paper's).
    Global,
    /// A partition of unity of smoothing RBF fits.
    Local,
}

/// `surface_tension.placement`: where the data points of the fit are placed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlacementSpec {
    /// Triples along the normal through the sampled contour (the default).
    Normal,
    /// The paper's grid, ten times finer than the particle spacing.
    Grid,
}

/// A number, or a keyword such as `"auto"` or `"default"`.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum NumberOr {
    Number(f64),
    Word(String),
}

/// `surface_tension.model`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelSpec {
    /// No surface tension.
    #[default]
    None,
    /// The paper's RBF-reconstructed interface.
    Rbf,
    /// Morris (2000) CSF.
    Morris,
}

/// `[time]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// End time, s.
    pub end: f64,
    /// CFL coefficient.
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// Viscous-limit coefficient.
    #[serde(default = "default_viscous")]
    pub viscous: f64,
    /// Capillary-limit coefficient.
    #[serde(default = "default_capillary")]
    pub capillary: f64,
    /// The surface force's re-evaluation interval in capillary limits, or `"step"` (every step,
    /// the default).
    pub force_interval: Option<NumberOr>,
    /// A fixed step instead of the limits.
    pub fixed_dt: Option<f64>,
    /// Upper bound on the step (default: end / 100).
    pub max_dt: Option<f64>,
}

fn default_cfl() -> f64 {
    0.25
}
fn default_viscous() -> f64 {
    0.125
}
fn default_capillary() -> f64 {
    0.25
}

/// `[numerics]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NumericsSpec {
    #[serde(default)]
    pub kernel: KernelKind,
    #[serde(default = "default_tolerance")]
    pub poisson_tolerance: f64,
    #[serde(default = "default_max_iterations")]
    pub poisson_max_iterations: usize,
    /// Preconditioner of the pressure solve: `"multigrid"` (default) or `"jacobi"`.
    #[serde(default)]
    pub preconditioner: Preconditioner,
    /// Free surface where `div r` is below this (default 1.5 in 2D, 2.4 in 3D).
    pub free_surface_threshold: Option<f64>,
    /// Detect a free surface (default: yes, unless the particles fill a periodic box).
    pub free_surface: Option<bool>,
    #[serde(default = "default_zeta")]
    pub zeta: f64,
    /// The discrete viscous term: `"morris"` (default, the paper's) or `"monaghan"`.
    #[serde(default)]
    pub viscous_form: ViscousForm,
    /// How the predictor integrates the viscous term: `"implicit"` (default) or `"explicit"`.
    #[serde(default)]
    pub viscosity_solver: ViscositySolver,
    /// Particle shifting: `true`, `false`, or a table of [`ShiftingParams`].
    #[serde(default)]
    pub shifting: ShiftingSpec,
    /// Speed at which a run is stopped as unstable (default: 100 times the case's velocity scale).
    pub max_speed: Option<f64>,
    #[serde(default = "default_sort_every")]
    pub sort_every: usize,
    /// Take the surface pressure of the surface-tension force out of the pressure solve
    /// (`projection::surface_pressure`); off: `p = 0` on the free surface. Default on.
    #[serde(default = "yes")]
    pub surface_pressure: bool,
}

fn default_tolerance() -> f64 {
    1e-8
}
fn default_max_iterations() -> usize {
    2000
}
fn default_zeta() -> f64 {
    0.1
}
fn default_sort_every() -> usize {
    20
}

impl Default for NumericsSpec {
    fn default() -> Self {
        Self {
            kernel: KernelKind::default(),
            poisson_tolerance: default_tolerance(),
            poisson_max_iterations: default_max_iterations(),
            preconditioner: Preconditioner::default(),
            free_surface_threshold: None,
            free_surface: None,
            zeta: default_zeta(),
            viscous_form: ViscousForm::default(),
            viscosity_solver: ViscositySolver::default(),
            shifting: ShiftingSpec::default(),
            max_speed: None,
            sort_every: default_sort_every(),
            surface_pressure: true,
        }
    }
}

/// `numerics.shifting`.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum ShiftingSpec {
    Enabled(bool),
    Params(ShiftingParams),
}

impl Default for ShiftingSpec {
    fn default() -> Self {
        Self::Enabled(false)
    }
}

/// `[output]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Simulated time between frames (default: end / 20).
    pub every: Option<f64>,
    /// Write `.vtu` frames and the `.pvd` series.
    #[serde(default = "yes")]
    pub vtk: bool,
    /// Fields in the frames (default: all of [`FIELDS`]).
    pub fields: Option<Vec<String>>,
    /// A checkpoint after every this many frames of the schedule (default 1; 0: none).
    pub checkpoint_every: Option<i64>,
    /// Write the reconstructed interface beside each frame (2D runs with surface tension).
    #[serde(default = "yes")]
    pub surface: bool,
}

fn yes() -> bool {
    true
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            every: None,
            vtk: true,
            fields: None,
            checkpoint_every: None,
            surface: true,
        }
    }
}

/// The per-particle fields a frame can hold.
pub const FIELDS: [&str; 8] = [
    "velocity",
    "pressure",
    "density",
    "free_surface",
    "curvature",
    "normal",
    "surface_accel",
    "id",
];

/// A validated case in `D` dimensions.
#[derive(Clone, Debug)]
pub struct Case<const D: usize> {
    pub name: String,
    pub density: f64,
    pub viscosity: f64,
    pub sigma: f64,
    pub spacing: f64,
    pub h_ratio: f64,
    pub shape: Shape<D>,
    /// Further drops ([`ParticlesSpec::also`]).
    pub also: Vec<Shape<D>>,
    pub velocity: VelocitySpec,
    pub domain: Domain<D>,
    pub gravity: Vector<D>,
    pub model: ModelSpec,
    pub reconstruction: ReconstructionParams,
    pub chi: Chi,
    /// Which way the `rbf` force points.
    pub force_direction: ForceDirection,
    pub end_time: f64,
    pub time_stepping: TimeStepping,
    pub kernel: KernelKind,
    pub poisson_tolerance: f64,
    pub poisson_max_iterations: usize,
    pub preconditioner: Preconditioner,
    pub free_surface_threshold: Option<f64>,
    pub zeta: f64,
    pub viscous_form: ViscousForm,
    pub viscosity_solver: ViscositySolver,
    pub shifting: Option<ShiftingParams>,
    pub max_speed: Option<f64>,
    pub sort_every: usize,
    pub surface_pressure: bool,
    pub output_every: f64,
    pub vtk: bool,
    pub fields: Vec<String>,
    /// A checkpoint after every this many frames of the schedule (0: none), written by
    /// `meniscus run` (see [`crate::checkpoint`]).
    pub checkpoint_every: usize,
    /// Write the reconstructed interface as `.vtp` beside each frame ([`crate::surface_mesh`]).
    pub surface: bool,
    /// Solid walls and their boundary particles.
    pub walls: Option<Walls<D>>,
}

/// Reads and parses a case file; the dimension is read from it.
pub fn read(path: &Path) -> Result<CaseFile, CaseError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CaseError(format!("{}: cannot read: {e}", path.display())))?;
    let mut file = parse(&text).map_err(|e| CaseError(format!("{}: {}", path.display(), e.0)))?;
    if let Some(folder) = path.parent() {
        file.resolve_paths(folder);
    }
    Ok(file)
}

/// Parses case-file text. A TOML or schema error becomes one line with its line number and table.
pub fn parse(text: &str) -> Result<CaseFile, CaseError> {
    toml::from_str(text).map_err(|e: toml::de::Error| {
        let msg = e.message().replace('\n', " ");
        match e.span() {
            Some(span) => {
                let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
                let table = text
                    .lines()
                    .take(line)
                    .filter_map(|l| {
                        let t = l.trim();
                        (t.starts_with('[') && t.ends_with(']')).then(|| t.to_string())
                    })
                    .last();
                match table {
                    Some(t) => CaseError(format!("line {line} (in {t}): {msg}")),
                    None => CaseError(format!("line {line}: {msg}")),
                }
            }
            None => CaseError(msg),
        }
    })
}

fn positive(field: &str, v: f64) -> Result<f64, CaseError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        err(format!("{field} = {v}: must be a finite number > 0"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<f64, CaseError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        err(format!("{field} = {v}: must be a finite number >= 0"))
    }
}

fn in_range(field: &str, v: f64, lo: f64, hi: f64) -> Result<f64, CaseError> {
    if v.is_finite() && v > lo && v <= hi {
        Ok(v)
    } else {
        err(format!("{field} = {v}: must be in ({lo}, {hi}]"))
    }
}

fn in_closed_range(field: &str, v: f64, lo: f64, hi: f64) -> Result<f64, CaseError> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        err(format!("{field} = {v}: must be in [{lo}, {hi}]"))
    }
}

fn vector<const D: usize>(field: &str, v: &[f64]) -> Result<Vector<D>, CaseError> {
    if v.len() != D {
        return err(format!(
            "{field} has {} components: a {D}D case needs {D}",
            v.len()
        ));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return err(format!("{field} has a non-finite component {x}"));
    }
    Ok(Vector::<D>::from_column_slice(v))
}

fn positive_vector<const D: usize>(field: &str, v: &[f64]) -> Result<Vector<D>, CaseError> {
    let out = vector::<D>(field, v)?;
    if out.iter().any(|&x| x <= 0.0) {
        return err(format!("{field} = {v:?}: every component must be > 0"));
    }
    Ok(out)
}

/// The largest particle count a case may ask for.
pub const MAX_PARTICLES: usize = 20_000_000;

impl CaseFile {
    /// Makes the relative file names of the case (the walls' meshes) relative to `folder`, the
    /// case file's own, so that a case runs from any working folder.
    pub fn resolve_paths(&mut self, folder: &Path) {
        for wall in &mut self.walls {
            if let WallSpec::Mesh { file, .. } = wall
                && Path::new(file).is_relative()
            {
                *file = folder.join(&*file).to_string_lossy().into_owned();
            }
        }
    }

    /// Checks every field and builds the typed case. `D` must equal `self.dimension`.
    pub fn validate<const D: usize>(&self, default_name: &str) -> Result<Case<D>, CaseError> {
        if self.dimension != D {
            return err(format!("dimension = {}: must be 2 or 3", self.dimension));
        }
        let f = &self.fluid;
        let density = positive("fluid.density", f.density)?;
        let viscosity = non_negative("fluid.viscosity", f.viscosity)?;
        let sigma = non_negative("fluid.surface_tension", f.surface_tension)?;
        let spacing = positive("particles.spacing", self.particles.spacing)?;
        let h_ratio = in_range("particles.h_ratio", self.particles.h_ratio, 0.5, 4.0)?;
        let shape = shape_of::<D>("particles.shape", &self.particles.shape, spacing)?;
        let mut also = Vec::with_capacity(self.particles.also.len());
        for (k, spec) in self.particles.also.iter().enumerate() {
            let name = format!("particles.also[{k}]");
            let extra = shape_of::<D>(&name, spec, spacing)?;
            for (other_name, other) in std::iter::once(("particles.shape".to_string(), &shape))
                .chain(
                    also.iter()
                        .enumerate()
                        .map(|(j, s)| (format!("particles.also[{j}]"), s)),
                )
            {
                if extra.lattice(spacing).iter().any(|x| other.contains(x))
                    || other.lattice(spacing).iter().any(|x| extra.contains(x))
                {
                    return err(format!("{name} overlaps {other_name}"));
                }
            }
            also.push(extra);
        }
        let total: f64 = std::iter::once(&shape)
            .chain(&also)
            .map(|s| {
                s.half_extent()
                    .iter()
                    .map(|h| 2.0 * h / spacing + 2.0)
                    .product::<f64>()
            })
            .sum();
        if total > MAX_PARTICLES as f64 {
            return err(format!(
                "particles.spacing = {spacing}: the shapes would hold about {total:.2e} particles; at most {MAX_PARTICLES:e}"
            ));
        }
        let domain = match &self.domain {
            DomainSpec::Free => Domain::Free,
            DomainSpec::Periodic { min, max } => {
                let min = vector::<D>("domain.min", min)?;
                let max = vector::<D>("domain.max", max)?;
                for a in 0..D {
                    let l = max[a] - min[a];
                    if l <= 0.0 {
                        return err(format!(
                            "domain.max[{a}] = {} must exceed domain.min[{a}] = {}",
                            max[a], min[a]
                        ));
                    }
                    let cells = l / spacing;
                    if (cells - cells.round()).abs() > 1e-6 * cells {
                        return err(format!(
                            "domain: box length {l} along axis {a} is not a whole number of particles.spacing = {spacing}"
                        ));
                    }
                    for (name, s) in std::iter::once(("particles.shape".to_string(), &shape)).chain(
                        also.iter()
                            .enumerate()
                            .map(|(j, s)| (format!("particles.also[{j}]"), s)),
                    ) {
                        let (c, half) = (s.center()[a], s.half_extent()[a]);
                        if c - half < min[a] - 1e-9 * l || c + half > max[a] + 1e-9 * l {
                            return err(format!(
                                "{name} does not fit the periodic box along axis {a}: [{}, {}] outside [{}, {}]",
                                c - half,
                                c + half,
                                min[a],
                                max[a]
                            ));
                        }
                    }
                    if l < 2.0 * 3.0 * h_ratio * spacing {
                        return err(format!(
                            "domain: box length {l} along axis {a} is shorter than two kernel supports"
                        ));
                    }
                }
                Domain::Periodic { min, max }
            }
        };
        match &self.initial_velocity {
            VelocitySpec::Zero => {}
            VelocitySpec::Uniform { value } => {
                vector::<D>("initial_velocity.value", value)?;
            }
            VelocitySpec::TaylorGreen { amplitude } => {
                if D != 2 {
                    return err("initial_velocity.kind = \"taylor_green\": only for dimension = 2");
                }
                if !amplitude.is_finite() {
                    return err("initial_velocity.amplitude must be finite");
                }
                match &domain {
                    Domain::Periodic { min, max } => {
                        let l = max - min;
                        if (l[0] - l[1]).abs() > 1e-9 * l[0] {
                            return err(
                                "initial_velocity.kind = \"taylor_green\": the periodic box must be square",
                            );
                        }
                    }
                    Domain::Free => {
                        return err(
                            "initial_velocity.kind = \"taylor_green\": needs domain.kind = \"periodic\"",
                        );
                    }
                }
            }
            VelocitySpec::Oscillation { u0, r0 } => {
                if D != 2 {
                    return err("initial_velocity.kind = \"oscillation\": only for dimension = 2");
                }
                if !u0.is_finite() {
                    return err(format!("initial_velocity.u0 = {u0}: must be finite"));
                }
                positive("initial_velocity.r0", *r0)?;
            }
        }
        let gravity = match &self.gravity {
            Some(g) => vector::<D>("gravity", g)?,
            None => Vector::<D>::zeros(),
        };
        let t = &self.time;
        let end_time = positive("time.end", t.end)?;
        let fixed = match t.fixed_dt {
            Some(dt) => Some(in_range("time.fixed_dt", dt, 0.0, end_time)?),
            None => None,
        };
        let max = match t.max_dt {
            Some(dt) => in_range("time.max_dt", dt, 0.0, end_time)?,
            None => end_time / 100.0,
        };
        let time_stepping = TimeStepping {
            cfl: in_range("time.cfl", t.cfl, 0.0, 1.0)?,
            viscous: in_range("time.viscous", t.viscous, 0.0, 1.0)?,
            capillary: in_range("time.capillary", t.capillary, 0.0, 2.0)?,
            force_interval: match &t.force_interval {
                None => None,
                Some(NumberOr::Word(w)) if w == "step" => None,
                Some(NumberOr::Number(c)) => Some(in_range("time.force_interval", *c, 0.0, 16.0)?),
                Some(other) => {
                    return err(format!(
                        "time.force_interval = {other:?}: must be \"step\" or a number of capillary limits in (0, 16]"
                    ));
                }
            },
            fixed,
            max,
        };
        let n = &self.numerics;
        let poisson_tolerance =
            in_range("numerics.poisson_tolerance", n.poisson_tolerance, 0.0, 0.1)?;
        if n.poisson_max_iterations == 0 {
            return err("numerics.poisson_max_iterations = 0: must be >= 1");
        }
        let threshold = match n.free_surface_threshold {
            Some(v) => in_range("numerics.free_surface_threshold", v, 0.0, D as f64)?,
            None => default_surface_threshold(D),
        };
        let fills_box = match (&domain, &shape) {
            (Domain::Periodic { min, max }, Shape::Rectangle { size, .. }) => {
                (0..D).all(|a| (size[a] - (max[a] - min[a])).abs() < 0.5 * spacing)
            }
            _ => false,
        };
        let free_surface_threshold = n.free_surface.unwrap_or(!fills_box).then_some(threshold);
        let zeta = in_range("numerics.zeta", n.zeta, 0.0, 1.0)?;
        let shifting = match &n.shifting {
            ShiftingSpec::Enabled(false) => None,
            ShiftingSpec::Enabled(true) => Some(ShiftingParams::default()),
            ShiftingSpec::Params(p) => {
                in_range("numerics.shifting.coefficient", p.coefficient, 0.0, 100.0)?;
                in_closed_range(
                    "numerics.shifting.surface_factor",
                    p.surface_factor,
                    0.0,
                    1.0,
                )?;
                in_range("numerics.shifting.max_shift", p.max_shift, 0.0, 0.5)?;
                in_closed_range("numerics.shifting.speed_floor", p.speed_floor, 0.0, 1.0)?;
                Some(*p)
            }
        };
        let max_speed = match n.max_speed {
            Some(v) => Some(positive("numerics.max_speed", v)?),
            None => None,
        };
        let o = &self.output;
        let output_every = match o.every {
            Some(e) => positive("output.every", e)?,
            None => end_time / 20.0,
        };
        let checkpoint_every = match o.checkpoint_every {
            None => 1,
            Some(k) if k >= 0 => k as usize,
            Some(k) => {
                return err(format!(
                    "output.checkpoint_every = {k}: must be a whole number of frames >= 0 (0: no checkpoints)"
                ));
            }
        };
        let fields = match &o.fields {
            Some(list) => {
                for fld in list {
                    if !FIELDS.contains(&fld.as_str()) {
                        return err(format!(
                            "output.fields: unknown field \"{fld}\"; known: {}",
                            FIELDS.join(", ")
                        ));
                    }
                }
                list.clone()
            }
            None => FIELDS.iter().map(|s| s.to_string()).collect(),
        };
        let st = &self.surface_tension;
        let mut reconstruction = ReconstructionParams::new(spacing);
        reconstruction.h = h_ratio * spacing;
        reconstruction.kernel = n.kernel;
        match &st.eta {
            None => {}
            Some(NumberOr::Word(w)) if w == "default" => {}
            Some(NumberOr::Word(w)) if w == "discrepancy" => {
                reconstruction.smoothing = SmoothingRule::Discrepancy { noise: 0.0 }
            }
            Some(NumberOr::Number(e)) if e.is_finite() && (0.0..1.0).contains(e) => {
                reconstruction.eta = *e
            }
            Some(other) => {
                return err(format!(
                    "surface_tension.eta = {other:?}: must be \"default\", \"discrepancy\" or a number in [0, 1)"
                ));
            }
        }
        let chi = match &st.chi {
            None => Chi::Auto,
            Some(NumberOr::Word(w)) if w == "auto" => Chi::Auto,
            Some(NumberOr::Word(w)) if w == "interface" => Chi::Interface,
            Some(NumberOr::Number(c)) if c.is_finite() && *c > 0.0 => Chi::Fixed(*c),
            Some(other) => {
                return err(format!(
                    "surface_tension.chi = {other:?}: must be \"auto\", \"interface\" or a number > 0"
                ));
            }
        };
        match st.solver {
            None | Some(SolverSpec::Adaptive) => {}
            Some(SolverSpec::Global) => reconstruction.solver = SolverKind::Global,
            Some(SolverSpec::Local) => {
                reconstruction.solver = SolverKind::Local(LocalParams::default())
            }
        }
        if let Some(e) = st.eval_at {
            reconstruction.eval_at = e;
        }
        let tangential = match st.tangential_spacing {
            Some(t) => in_range("surface_tension.tangential_spacing", t, 0.0, 4.0)?,
            None => DEFAULT_TANGENTIAL_SPACING[usize::from(D >= 3)],
        };
        match st.placement {
            None | Some(PlacementSpec::Normal) => {
                if let Placement::Normal {
                    tangential_spacing, ..
                } = &mut reconstruction.placement
                {
                    *tangential_spacing = tangential;
                }
            }
            Some(PlacementSpec::Grid) => reconstruction.placement = Placement::Grid { refine: 10 },
        }
        let support = AnyKernel::new(n.kernel, h_ratio * spacing, D).support();
        let fluid: Vec<(String, Vec<Vector<D>>)> =
            std::iter::once(("particles.shape".to_string(), &shape))
                .chain(
                    also.iter()
                        .enumerate()
                        .map(|(j, s)| (format!("particles.also[{j}]"), s)),
                )
                .map(|(name, s)| (name, s.lattice(spacing)))
                .collect();
        // The surface tension's images reach deeper into the walls than the projection's sums.
        let fill_depth = if self.surface_tension.model != ModelSpec::None && sigma > 0.0 {
            crate::walls::wetting::IMAGE_DEPTH * support
        } else {
            support
        };
        let walls = walls_of::<D>(&self.walls, spacing, support, fill_depth, &domain, &fluid)?;
        if self.surface_tension.model != ModelSpec::None && sigma == 0.0 {
            return err(
                "fluid.surface_tension = 0 with a surface-tension model: give sigma > 0 or model = \"none\"",
            );
        }
        Ok(Case {
            name: self
                .name
                .clone()
                .unwrap_or_else(|| default_name.to_string()),
            density,
            viscosity,
            sigma,
            spacing,
            h_ratio,
            shape,
            also,
            velocity: self.initial_velocity.clone(),
            domain,
            gravity,
            model: self.surface_tension.model,
            reconstruction,
            chi,
            force_direction: st.force_direction.unwrap_or_default(),
            end_time,
            time_stepping,
            kernel: n.kernel,
            poisson_tolerance,
            poisson_max_iterations: n.poisson_max_iterations,
            preconditioner: n.preconditioner,
            free_surface_threshold,
            zeta,
            viscous_form: n.viscous_form,
            viscosity_solver: n.viscosity_solver,
            shifting,
            max_speed,
            sort_every: n.sort_every,
            surface_pressure: n.surface_pressure,
            output_every,
            checkpoint_every,
            surface: o.surface,
            vtk: o.vtk,
            fields,
            walls,
        })
    }
}

impl<const D: usize> Case<D> {
    /// Smoothing length `h`.
    pub fn h(&self) -> f64 {
        self.h_ratio * self.spacing
    }

    /// The initial velocity at `x`.
    pub fn initial_velocity(&self, x: &Vector<D>) -> Vector<D> {
        match &self.velocity {
            VelocitySpec::Zero => Vector::<D>::zeros(),
            VelocitySpec::Uniform { value } => Vector::<D>::from_column_slice(value),
            VelocitySpec::TaylorGreen { amplitude } => {
                let (min, l) = match &self.domain {
                    Domain::Periodic { min, max } => (*min, max[0] - min[0]),
                    Domain::Free => unreachable!("validated"),
                };
                let k = 2.0 * std::f64::consts::PI / l;
                let (px, py) = (k * (x[0] - min[0]), k * (x[1] - min[1]));
                let mut v = Vector::<D>::zeros();
                v[0] = -amplitude * px.cos() * py.sin();
                v[1] = amplitude * px.sin() * py.cos();
                v
            }
            VelocitySpec::Oscillation { u0, r0 } => {
                let d = x - self.shape.center();
                let (dx, dy) = (d[0], d[1]);
                let r = dx.hypot(dy);
                let mut v = Vector::<D>::zeros();
                if r > 0.0 {
                    let e = (-r / r0).exp();
                    v[0] = u0 * (dx / r0) * (1.0 - dy * dy / (r0 * r)) * e;
                    v[1] = -u0 * (dy / r0) * (1.0 - dx * dx / (r0 * r)) * e;
                }
                v
            }
        }
    }

    /// The velocity scale of the case: the largest of the initial speed, the gravity speed
    /// `sqrt(g L)` and the capillary speed `sqrt(sigma / (rho L))` over the shape's size `L`.
    pub fn velocity_scale(&self, particles: &Particles<D>) -> f64 {
        let l = 2.0 * self.shape.half_extent().max();
        particles
            .max_speed()
            .max((self.gravity.norm() * l).sqrt())
            .max((self.sigma / (self.density * l)).sqrt())
    }

    /// The surface-tension model of the case.
    pub fn surface_tension_model(&self) -> Box<dyn SurfaceTension<D>> {
        match self.model {
            ModelSpec::None => Box::new(NoSurfaceTension),
            ModelSpec::Rbf => {
                let mut model = RbfCsf::new(self.sigma, self.reconstruction, self.chi);
                model.direction = self.force_direction;
                Box::new(model)
            }
            ModelSpec::Morris => Box::new(MorrisCsf {
                sigma: self.sigma,
                kernel: AnyKernel::new(self.kernel, self.h(), D),
                spacing: self.spacing,
                chi: self.chi,
                last_chi: f64::NAN,
            }),
        }
    }

    /// The initial particles.
    pub fn particles(&self) -> Particles<D> {
        let mut pos = self.shape.lattice(self.spacing);
        for s in &self.also {
            pos.extend(s.lattice(self.spacing));
        }
        let vel = pos.iter().map(|x| self.initial_velocity(x)).collect();
        Particles::new(pos, vel, self.density, self.spacing)
    }

    /// The simulation at `t = 0`.
    pub fn build(&self) -> Simulation<D> {
        let particles = self.particles();
        let scale = self.velocity_scale(&particles);
        let max_speed = self.max_speed.unwrap_or(if scale > 0.0 {
            100.0 * scale
        } else {
            f64::INFINITY
        });
        let kernel = AnyKernel::new(self.kernel, self.h(), D);
        let hydrostatic_origin = highest(&particles.pos, &self.gravity);
        let mut sim = Simulation {
            particles,
            kernel,
            domain: self.domain.clone(),
            params: SolverParams {
                spacing: self.spacing,
                viscosity: self.viscosity,
                viscous_form: self.viscous_form,
                viscosity_solver: self.viscosity_solver,
                gravity: self.gravity,
                time_stepping: self.time_stepping,
                poisson_tolerance: self.poisson_tolerance,
                poisson_max_iterations: self.poisson_max_iterations,
                preconditioner: self.preconditioner,
                free_surface_threshold: self.free_surface_threshold,
                zeta: self.zeta,
                shifting: self.shifting,
                max_speed,
                sort_every: self.sort_every,
                surface_pressure: self.surface_pressure,
                hydrostatic_origin,
            },
            surface_tension: self.surface_tension_model(),
            walls: self.walls.clone(),
            time: 0.0,
            step_count: 0,
            force_time: None,
            force_evaluations: 0,
            workspace: Default::default(),
        };
        sim.update_density();
        sim
    }
}

/// The point of `positions` highest against `gravity` (the first of them without gravity).
fn highest<const D: usize>(positions: &[Vector<D>], gravity: &Vector<D>) -> Vector<D> {
    positions
        .iter()
        .copied()
        .fold(None, |best: Option<Vector<D>>, x| match best {
            Some(b) if gravity.dot(&b) <= gravity.dot(&x) => Some(b),
            _ => Some(x),
        })
        .unwrap_or_else(Vector::<D>::zeros)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
dimension = 2
[fluid]
density = 1000.0
viscosity = 0.1
[particles]
spacing = 0.1
shape = { kind = "circle", center = [0.0, 0.0], radius = 1.0 }
[time]
end = 1.0
"#;

    fn check_err(text: &str, expect: &str) {
        let e = parse(text)
            .and_then(|c| c.validate::<2>("t").map(|_| ()))
            .unwrap_err();
        assert!(
            e.0.contains(expect),
            "error `{}` should mention `{expect}`",
            e.0
        );
        assert!(!e.0.contains('\n'), "error should be one line: {}", e.0);
    }

    #[test]
    fn a_good_case_validates() {
        let c = parse(GOOD).unwrap().validate::<2>("t").unwrap();
        assert_eq!(c.name, "t");
        assert!((c.output_every - 0.05).abs() < 1e-15);
        assert!(c.particles().len() > 300);
    }

    #[test]
    fn unknown_keys_and_missing_fields_are_named() {
        check_err(
            &GOOD.replace("viscosity = 0.1", "viscosity = 0.1\nvicosity = 2"),
            "vicosity",
        );
        check_err(&GOOD.replace("spacing = 0.1\n", ""), "spacing");
        check_err(&GOOD.replace("circle", "hexagon"), "hexagon");
        check_err(
            &GOOD.replace("radius = 1.0", "radius = 1.0, width = 3"),
            "width",
        );
    }

    #[test]
    fn out_of_range_values_are_named_with_their_range() {
        check_err(
            &GOOD.replace("viscosity = 0.1", "viscosity = -0.1"),
            "fluid.viscosity",
        );
        check_err(
            &GOOD.replace("spacing = 0.1", "spacing = -0.1"),
            "particles.spacing",
        );
        check_err(&GOOD.replace("end = 1.0", "end = 0.0"), "time.end");
        check_err(
            &GOOD.replace("center = [0.0, 0.0]", "center = [0.0]"),
            "particles.shape.center",
        );
        check_err(
            &GOOD.replace("spacing = 0.1", "spacing = 0.6"),
            "at least 4 spacings",
        );
        check_err(&GOOD.replace("spacing = 0.1", "spacing = 1e-6"), "at most");
        check_err(
            &GOOD.replace("end = 1.0", "end = 1.0\ncfl = 3.0"),
            "time.cfl",
        );
        check_err(&GOOD.replace("dimension = 2", "dimension = 3"), "dimension");
    }

    #[test]
    fn a_shape_outside_the_periodic_box_is_refused() {
        let text = format!(
            "{GOOD}\n[domain]\nkind = \"periodic\"\nmin = [-1.0, -1.0]\nmax = [0.5, 1.0]\n"
        );
        check_err(&text, "does not fit");
        let text = format!(
            "{GOOD}\n[domain]\nkind = \"periodic\"\nmin = [-1.0, -1.0]\nmax = [1.05, 1.0]\n"
        );
        check_err(&text, "whole number");
    }

    #[test]
    fn the_oscillation_field_is_divergence_free() {
        let mut text = GOOD.to_string();
        text.push_str("[initial_velocity]\nkind = \"oscillation\"\nu0 = 1.0\nr0 = 0.3\n");
        let c = parse(&text).unwrap().validate::<2>("t").unwrap();
        let e = 1e-6;
        for &(x, y) in &[(0.3, 0.2), (-0.5, 0.1), (0.7, -0.6)] {
            let v = |x: f64, y: f64| c.initial_velocity(&Vector::<2>::new(x, y));
            let div =
                (v(x + e, y)[0] - v(x - e, y)[0] + v(x, y + e)[1] - v(x, y - e)[1]) / (2.0 * e);
            assert!(div.abs() < 1e-6, "div = {div} at ({x}, {y})");
        }
    }
}
