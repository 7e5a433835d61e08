//! Solid-wall shapes: their exact signed distance, the normal of the nearest surface, and the
//! fixed boundary particles that fill the solid behind the surface.
//!
//! Sign convention: the fluid side is where the signed distance is positive, the solid where it
//! is negative, so the solid of several walls (their union) has the minimum of their distances
//! as its signed distance ([`nearest_wall`]).
//!
//! Lattice convention: fluid particles sit at `origin + (k + 1/2) dx` from a shape's edge, so
//! the boundary particles sit at `dx/2, 3dx/2, ...` behind a flat surface. That keeps the wall's
//! surface exactly half a spacing in front of its first layer, where the SPH sums put it, and
//! makes the fluid and wall lattices one continuous lattice across an axis-aligned surface.

use super::mesh::TriangleMesh;
use crate::Vector;
use std::f64::consts::PI;
use std::sync::Arc;

/// The most boundary particles one `fill` may make: beyond it the case is almost certainly a
/// mistake in `dx` or `thickness`, and refusing is better than exhausting memory.
const MAX_POINTS: f64 = 20_000_000.0;

/// The most lattice points one `fill` may examine: the lattice-based fills test every lattice
/// point of the shape's bounding region, which can dwarf the number they keep.
const MAX_LATTICE: f64 = 200_000_000.0;

/// Rounding tolerance of the fill's comparisons, in units of `dx`: lattice coordinates are sums
/// of products of `dx`, so a point meant to lie on a limit lands a few ulps either side of it.
const EPS: f64 = 1e-9;

/// How far from 1 the length of a plane's normal or a 3D cylinder's axis may be.
const UNIT_TOL: f64 = 1e-9;

/// A solid wall. The fluid side is where `signed_distance > 0`.
///
/// The plane's `normal` and the 3D cylinder's `axis` must be unit vectors ([`WallShape::check`]
/// refuses others); [`WallShape::normalized`] makes them so.
#[derive(Clone, Debug, PartialEq)]
pub enum WallShape<const D: usize> {
    /// The half-space behind a plane (a line in 2D) through `point` whose unit `normal` points
    /// into the fluid. Infinite: it is filled only inside the given bounds (see `fill`).
    Plane {
        /// A point of the surface.
        point: Vector<D>,
        /// The unit normal, pointing into the fluid.
        normal: Vector<D>,
    },
    /// A container: an axis-aligned box `[min, max]` whose inside is fluid; the solid is
    /// outside it.
    BoxInside {
        /// The lower corner.
        min: Vector<D>,
        /// The upper corner.
        max: Vector<D>,
    },
    /// An obstacle: the solid is the axis-aligned box `[min, max]`.
    BoxOutside {
        /// The lower corner.
        min: Vector<D>,
        /// The upper corner.
        max: Vector<D>,
    },
    /// A disc (2D) or an infinite cylinder along unit `axis` (3D; `axis` ignored in 2D) of
    /// `radius` about `center`. `inside = true`: a pipe, fluid inside, solid outside; `false`:
    /// a solid obstacle.
    Cylinder {
        /// The centre (a point of the axis in 3D).
        center: Vector<D>,
        /// The radius of the surface.
        radius: f64,
        /// The unit direction of the axis (3D only).
        axis: Vector<D>,
        /// Whether the fluid is inside (a pipe) rather than outside (an obstacle).
        inside: bool,
    },
    /// 2D only: a simple polygon (vertices in order, either orientation, closed implicitly).
    /// `inside = true`: a container, fluid inside; `false`: a solid obstacle.
    Polygon {
        /// The vertices in order around the boundary.
        vertices: Vec<Vector<D>>,
        /// Whether the fluid is inside (a container) rather than outside (an obstacle).
        inside: bool,
    },
    /// 3D only: the closed triangle mesh of an STL or OBJ file ([`TriangleMesh`]).
    /// `inside = true`: a container, fluid inside; `false`: a solid obstacle.
    Mesh {
        /// The surface, shared by the copies of the shape.
        mesh: Arc<TriangleMesh>,
        /// Whether the fluid is inside (a container) rather than outside (an obstacle).
        inside: bool,
    },
}

impl<const D: usize> WallShape<D> {
    /// The same shape with the plane's normal and the 3D cylinder's axis scaled to unit length,
    /// so that a case file may give any non-zero direction. A zero vector is left as it is, for
    /// [`WallShape::check`] to report.
    pub fn normalized(self) -> Self {
        let unit = |v: Vector<D>| {
            let len = v.norm();
            if len > 0.0 && len.is_finite() {
                v / len
            } else {
                v
            }
        };
        match self {
            WallShape::Plane { point, normal } => WallShape::Plane {
                point,
                normal: unit(normal),
            },
            WallShape::Cylinder {
                center,
                radius,
                axis,
                inside,
            } if D == 3 => WallShape::Cylinder {
                center,
                radius,
                axis: unit(axis),
                inside,
            },
            other => other,
        }
    }

    /// Whether the shape is valid: finite coordinates, a unit plane normal, `min < max` on every
    /// axis of a box, a positive radius and (in 3D) a unit cylinder axis, a cylinder only in 2D
    /// or 3D, and a polygon only in 2D, with at least 3 vertices, non-zero area and no two
    /// edges that cross or touch (an edge folding back along its neighbour counts). The message
    /// is one line naming the problem.
    pub fn check(&self) -> Result<(), String> {
        match self {
            WallShape::Plane { point, normal } => {
                if !finite(point) {
                    return Err("plane point is not finite".into());
                }
                if !finite(normal) {
                    return Err("plane normal is not finite".into());
                }
                let len = normal.norm();
                if len == 0.0 {
                    return Err("plane normal is zero".into());
                }
                if (len - 1.0).abs() > UNIT_TOL {
                    return Err(format!(
                        "plane normal has length {len}; it must be a unit vector"
                    ));
                }
                Ok(())
            }
            WallShape::BoxInside { min, max } | WallShape::BoxOutside { min, max } => {
                if !finite(min) || !finite(max) {
                    return Err("box corners are not finite".into());
                }
                for i in 0..D {
                    if min[i] >= max[i] {
                        return Err(format!(
                            "box min[{i}] = {} is not below max[{i}] = {}",
                            min[i], max[i]
                        ));
                    }
                }
                Ok(())
            }
            WallShape::Cylinder {
                center,
                radius,
                axis,
                ..
            } => {
                if D != 2 && D != 3 {
                    return Err(format!("a cylinder needs 2 or 3 dimensions, not {D}"));
                }
                if !finite(center) {
                    return Err("cylinder center is not finite".into());
                }
                if !(*radius > 0.0 && radius.is_finite()) {
                    return Err(format!(
                        "cylinder radius {radius} is not positive and finite"
                    ));
                }
                if D == 3 {
                    let len = axis.norm();
                    if !len.is_finite() || (len - 1.0).abs() > UNIT_TOL {
                        return Err(format!(
                            "cylinder axis has length {len}; it must be a unit vector"
                        ));
                    }
                }
                Ok(())
            }
            WallShape::Polygon { vertices, .. } => check_polygon(vertices),
            WallShape::Mesh { .. } => {
                if D == 3 {
                    Ok(())
                } else {
                    Err(format!("a mesh is for 3 dimensions, not {D}"))
                }
            }
        }
    }

    /// The exact Euclidean signed distance from `x` to the wall's surface: positive on the fluid
    /// side, negative in the solid. On a shape that fails [`WallShape::check`] the value is
    /// meaningless but the call does not panic; a polygon outside 2D has no solid (`+inf`).
    pub fn signed_distance(&self, x: &Vector<D>) -> f64 {
        match self {
            WallShape::Plane { point, normal } => normal.dot(&(x - point)),
            WallShape::BoxInside { min, max } => -box_sdf(min, max, x).0,
            WallShape::BoxOutside { min, max } => box_sdf(min, max, x).0,
            WallShape::Cylinder {
                center,
                radius,
                axis,
                inside,
            } => {
                let outside = radial(center, axis, x).norm() - radius;
                if *inside { -outside } else { outside }
            }
            WallShape::Polygon { vertices, inside } => {
                if D != 2 {
                    return f64::INFINITY;
                }
                let p = xy(x);
                let (dist, _, _) = polygon_nearest(vertices, p);
                // A point exactly on an edge has distance 0 whatever the winding test says.
                if (winding_number(vertices, p) != 0) == *inside {
                    dist
                } else {
                    -dist
                }
            }
            WallShape::Mesh { mesh, inside } => {
                if D != 3 {
                    return f64::INFINITY;
                }
                let d = mesh.nearest(&xyz(x)).signed;
                if *inside { -d } else { d }
            }
        }
    }

    /// The unit normal of the wall's surface nearest to `x`, pointing into the fluid: the
    /// gradient of the signed distance, so from the solid side of a corner it is the direction
    /// from `x` to the nearest surface point (unit and continuous). On the surface itself, or on
    /// a cylinder's axis, where that direction is undefined, it falls back to the face's, edge's
    /// or an arbitrary radial normal; it is never NaN on a shape that passes
    /// [`WallShape::check`]. On the medial axis (equidistant from two faces) it is one of the
    /// faces' normals.
    pub fn normal(&self, x: &Vector<D>) -> Vector<D> {
        match self {
            WallShape::Plane { normal, .. } => *normal,
            WallShape::BoxInside { min, max } => -box_sdf(min, max, x).1,
            WallShape::BoxOutside { min, max } => box_sdf(min, max, x).1,
            WallShape::Cylinder {
                center,
                axis,
                inside,
                ..
            } => {
                let r = radial(center, axis, x);
                let len = r.norm();
                let outward = if len > 0.0 {
                    r / len
                } else if D == 2 {
                    unit_axis(0)
                } else {
                    orthonormal_complement(axis)
                        .first()
                        .copied()
                        .unwrap_or_else(|| unit_axis(0))
                };
                if *inside { -outward } else { outward }
            }
            WallShape::Polygon { vertices, inside } => {
                if D != 2 {
                    return unit_axis(0);
                }
                polygon_normal(vertices, *inside, xy(x))
            }
            WallShape::Mesh { mesh, inside } => {
                if D != 3 {
                    return unit_axis(0);
                }
                let p = xyz(x);
                let near = mesh.nearest(&p);
                // Off the surface, the gradient of the distance; on it, the feature's normal.
                let (lo, hi) = mesh.bounds();
                let outward = if near.distance > 1e-12 * (hi - lo).norm() {
                    (p - near.point) * (near.signed.signum() / near.distance)
                } else {
                    near.normal
                };
                let n = Vector::<D>::from_fn(|i, _| outward[i]);
                if *inside { -n } else { n }
            }
        }
    }

    /// The mirror images of the fluid point `x` in this wall within `reach`: the points `y` of
    /// the solid whose nearest surface feature (a face, a corner) is the one `x` was reflected
    /// through, so that `x` is `y` reflected back through the surface point nearest it. Off the
    /// solid's medial axis each solid point has one such preimage, so the images of a fluid
    /// filling cover the solid beside it once: along a face by the reflection through it, at a
    /// concave corner also by the reflection through both faces (the point reflection through the
    /// corner, or through a polygon's vertex), at a convex corner by the reflection through the
    /// nearer face only (the two faces' reflections would cover the corner's solid twice). A point
    /// of the medial axis is the image of one fluid point through each of its nearest features;
    /// [`mirror_particles`](super::wetting::mirror_particles) keeps it once. Empty where `x` is in
    /// the solid or `reach` or more from the surface.
    pub fn mirror_images(&self, x: &Vector<D>, reach: f64) -> Vec<Vector<D>> {
        let d = self.signed_distance(x);
        if !(d >= 0.0 && d < reach) {
            return Vec::new();
        }
        // (image, the distance of `x` and of the image from the feature reflected through)
        let mut candidates: Vec<(Vector<D>, f64)> = Vec::new();
        match self {
            WallShape::Plane { .. } | WallShape::Cylinder { .. } | WallShape::Mesh { .. } => {
                candidates.push((x - self.normal(x) * (2.0 * d), d));
            }
            WallShape::BoxInside { min, max } | WallShape::BoxOutside { min, max } => {
                let inside = matches!(self, WallShape::BoxInside { .. });
                // Per axis, the faces' planes within reach with `x` on their fluid side.
                let planes: Vec<Vec<(f64, f64)>> = (0..D)
                    .map(|i| {
                        let low = if inside { x[i] - min[i] } else { min[i] - x[i] };
                        let high = if inside { max[i] - x[i] } else { x[i] - max[i] };
                        [(min[i], low), (max[i], high)]
                            .into_iter()
                            .filter(|(_, dist)| (0.0..reach).contains(dist))
                            .collect()
                    })
                    .collect();
                // Every choice of at most one plane per axis, at least one in all: a face, an
                // edge or a corner of the box.
                let mut choice = vec![0usize; D];
                loop {
                    if choice.iter().any(|&c| c > 0) {
                        let (mut y, mut dist2) = (*x, 0.0);
                        for i in 0..D {
                            if choice[i] > 0 {
                                let (c, dist) = planes[i][choice[i] - 1];
                                y[i] = 2.0 * c - x[i];
                                dist2 += dist * dist;
                            }
                        }
                        candidates.push((y, dist2.sqrt()));
                    }
                    let Some(i) = (0..D).find(|&i| choice[i] < planes[i].len()) else {
                        break;
                    };
                    choice[i] += 1;
                    choice[..i].fill(0);
                }
            }
            WallShape::Polygon { vertices, .. } => {
                if D != 2 {
                    return Vec::new();
                }
                let p = xy(x);
                for (a, b) in polygon_edges(vertices) {
                    let u = sub(b, a);
                    let t = dot(sub(p, a), u) / dot(u, u);
                    if !(0.0..=1.0).contains(&t) {
                        continue;
                    }
                    let foot = [a[0] + t * u[0], a[1] + t * u[1]];
                    let off = sub(p, foot);
                    let dist = off[0].hypot(off[1]);
                    if dist < reach {
                        let mut y = *x;
                        y[0] = 2.0 * foot[0] - p[0];
                        y[1] = 2.0 * foot[1] - p[1];
                        candidates.push((y, dist));
                    }
                }
                for v in vertices {
                    let dist = (x - v).norm();
                    if dist < reach {
                        candidates.push((v * 2.0 - x, dist));
                    }
                }
            }
        }
        // The image is kept where the feature is (one of) the nearest to it.
        let tolerance = 1e-9 * reach;
        candidates
            .into_iter()
            .filter(|(y, dist)| {
                let dy = self.signed_distance(y);
                dy < 0.0 && -dy >= dist - tolerance
            })
            .map(|(y, _)| y)
            .collect()
    }

    /// Whether `x` is strictly inside the solid (`signed_distance(x) < 0`).
    pub fn contains_solid(&self, x: &Vector<D>) -> bool {
        self.signed_distance(x) < 0.0
    }

    /// The boundary particles of the wall: lattice points of spacing `dx` strictly inside the
    /// solid, to the depth `thickness`, that is with signed distance in `[-thickness, 0)`. A
    /// point on the surface (within `1e-9 dx`) is not taken, so that on an aligned lattice the
    /// first layer sits at `dx/2` behind the surface; one at depth exactly `thickness` is.
    ///
    /// - `Plane`: layers at depth `(k + 1/2) dx`, each an in-plane lattice `(m + 1/2) dx` along
    ///   an orthonormal tangent basis. `bounds` is required and clips the points in every axis
    ///   the plane's tangents span (all axes but the normal's when the normal is a coordinate
    ///   axis, every axis otherwise). For an axis-aligned normal the in-plane lattice is anchored
    ///   at `bounds.0`, so a periodic length `n dx` gets exactly `n` points per layer per axis;
    ///   otherwise it is anchored at `point`.
    /// - `BoxInside`: per axis, the layers `min - (k + 1/2) dx` and `max + (k + 1/2) dx` to the
    ///   depth `thickness` and the lattice `min + (k + 1/2) dx` between them; the points outside
    ///   the box on their product. Each face's first layer is half a spacing behind it whatever
    ///   the box's size, and the corners are filled square (a corner point may then be up to
    ///   `thickness * sqrt(D)` deep).
    /// - `BoxOutside`: the lattice `min + (k + 1/2) dx` inside the box, a hollow shell of
    ///   `thickness` (a box thinner than `2 thickness` is filled completely).
    /// - `Cylinder`: rings at radius `R + (k + 1/2) dx` (pipe) or `R - (k + 1/2) dx` (obstacle)
    ///   with `round(2 pi r / dx)` equally spaced points (at least 1), the first at angle 0
    ///   (along the first coordinate axis in 2D). An obstacle's rings stop at the centre: the
    ///   first ring whose radius would fall below `dx/2` is replaced by one particle at the
    ///   centre if that radius is above `-dx/2` (a ring exactly at `dx/2` is kept). In 3D the rings are stacked at `(m + 1/2) dx` along the axis,
    ///   over `bounds` projected on the axis (anchored at `bounds.0` for a coordinate axis);
    ///   `bounds` is required in 3D and does not clip the cross-section.
    /// - `Polygon`: the lattice `min + (k + 1/2) dx` from the vertices' bounding-box min corner,
    ///   over that box (obstacle) or that box grown by `thickness` (container), keeping signed
    ///   distance in `[-thickness, 0)`; a container's convex corners are therefore rounded.
    /// - `Mesh`: the same from the mesh's bounding-box min corner, over that box (obstacle) or that
    ///   box grown by `thickness` (container). The surface is off the lattice wherever it is not
    ///   axis-aligned on a lattice offset (see `docs/method.md`, walls off the lattice).
    ///
    /// `bounds`, where given to a finite shape (box, polygon, 2D disc), clips its points in
    /// every axis (e.g. a periodic channel from a box's two faces). Bounds are inclusive.
    ///
    /// Errors: an invalid shape, `dx <= 0`, `thickness < dx`, missing or inverted bounds, or a
    /// fill beyond 20 million points (or 200 million lattice points examined).
    pub fn fill(
        &self,
        dx: f64,
        thickness: f64,
        bounds: Option<(Vector<D>, Vector<D>)>,
    ) -> Result<Vec<Vector<D>>, String> {
        self.check()?;
        if !(dx > 0.0 && dx.is_finite()) {
            return Err(format!("dx = {dx} must be positive and finite"));
        }
        if !(thickness >= dx && thickness.is_finite()) {
            return Err(format!(
                "thickness = {thickness} must be finite and at least dx = {dx}"
            ));
        }
        if let Some((lo, hi)) = &bounds {
            check_bounds(lo, hi)?;
        }
        let lattice = Lattice { dx, thickness };
        match self {
            WallShape::Plane { point, normal } => {
                let (lo, hi) = bounds.ok_or("a plane needs bounds")?;
                lattice.plane(point, normal, &lo, &hi)
            }
            WallShape::BoxInside { min, max } => lattice.box_inside(min, max, bounds.as_ref()),
            WallShape::BoxOutside { min, max } => lattice.box_outside(min, max, bounds.as_ref()),
            WallShape::Cylinder {
                center,
                radius,
                axis,
                inside,
            } => lattice.cylinder(center, *radius, axis, *inside, bounds.as_ref()),
            WallShape::Polygon { vertices, inside } => {
                lattice.polygon(self, vertices, *inside, bounds.as_ref())
            }
            WallShape::Mesh { mesh, inside } => lattice.mesh(self, mesh, *inside, bounds.as_ref()),
        }
    }
}

/// The index of the shape with the smallest signed distance at `x`, and that distance: the
/// solid of several walls is their union, whose signed distance is the minimum. Ties go to the
/// lowest index; `None` when there are no shapes.
pub fn nearest_wall<const D: usize>(
    shapes: &[WallShape<D>],
    x: &Vector<D>,
) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    for (i, shape) in shapes.iter().enumerate() {
        let d = shape.signed_distance(x);
        if best.is_none_or(|(_, b)| d < b) {
            best = Some((i, d));
        }
    }
    best
}

/// The spacing and depth of one fill, shared by the per-shape fills.
struct Lattice {
    dx: f64,
    thickness: f64,
}

impl Lattice {
    /// The absolute rounding tolerance.
    fn eps(&self) -> f64 {
        EPS * self.dx
    }

    /// The number of layers `k >= 0` with depth `(k + 1/2) dx <= thickness`.
    fn layers(&self) -> usize {
        (self.thickness / self.dx - 0.5 + EPS).floor() as usize + 1
    }

    /// The indices `k` with `origin + (k + 1/2) dx` in `[lo, hi]` (empty when `lo > hi`).
    fn range(&self, origin: f64, lo: f64, hi: f64) -> (i64, i64) {
        let k_lo = ((lo - origin) / self.dx - 0.5 - EPS).ceil();
        let k_hi = ((hi - origin) / self.dx - 0.5 + EPS).floor();
        (k_lo as i64, k_hi as i64)
    }

    fn plane<const D: usize>(
        &self,
        point: &Vector<D>,
        normal: &Vector<D>,
        lo: &Vector<D>,
        hi: &Vector<D>,
    ) -> Result<Vec<Vector<D>>, String> {
        let dx = self.dx;
        let layers = self.layers();
        // An axis-aligned plane gets exact coordinate tangents and the bounds' corner as anchor,
        // so that its in-plane coordinates are bit for bit those of the fluid's lattice.
        let (n, tangents, anchor, unclipped) = match coordinate_axis(normal) {
            Some(j) => {
                let mut n = Vector::<D>::zeros();
                n[j] = normal[j].signum();
                let tangents: Vec<_> = (0..D).filter(|&i| i != j).map(unit_axis).collect();
                let mut anchor = *lo;
                anchor[j] = point[j];
                (n, tangents, anchor, Some(j))
            }
            None => (*normal, orthonormal_complement(normal), *point, None),
        };
        let ranges: Vec<(i64, i64)> = tangents
            .iter()
            .map(|t| {
                let (s_lo, s_hi) = projection_range(t, &anchor, lo, hi);
                self.range(0.0, s_lo, s_hi)
            })
            .collect();
        let per_layer: f64 = ranges.iter().map(|&r| range_len(r)).product();
        let count = layers as f64 * per_layer;
        check_size(count, layers as f64 * per_layer.max(1.0))?;
        let (k_lo, k_hi): (Vec<i64>, Vec<i64>) = ranges.into_iter().unzip();
        let mut points = Vec::with_capacity(count as usize);
        for layer in 0..layers {
            let base = anchor - n * ((layer as f64 + 0.5) * dx);
            for_each_index(&k_lo, &k_hi, |m| {
                let mut x = base;
                for (t, &k) in tangents.iter().zip(m) {
                    x += t * ((k as f64 + 0.5) * dx);
                }
                if in_box(&x, lo, hi, unclipped, self.eps()) {
                    points.push(x);
                }
            });
        }
        Ok(points)
    }

    fn box_inside<const D: usize>(
        &self,
        min: &Vector<D>,
        max: &Vector<D>,
        bounds: Option<&(Vector<D>, Vector<D>)>,
    ) -> Result<Vec<Vector<D>>, String> {
        // Each face's layers lie at (k + 1/2) dx behind that face, so that a tank whose size is
        // not a whole number of spacings still has its far faces' first layer half a spacing
        // behind them; along the box the lattice is the fluid's, anchored at `min`.
        let layers = self.layers();
        // Per axis, its coordinates and how many of them lie along the box (after `layers`).
        let coordinates: Vec<(Vec<f64>, usize)> = (0..D)
            .map(|i| {
                let (k_lo, k_hi) = self.range(min[i], min[i], max[i]);
                let below = (0..layers)
                    .rev()
                    .map(|k| min[i] - (k as f64 + 0.5) * self.dx);
                let along = (k_lo..=k_hi).map(|k| min[i] + (k as f64 + 0.5) * self.dx);
                let above = (0..layers).map(|k| max[i] + (k as f64 + 0.5) * self.dx);
                let n_along = range_len((k_lo, k_hi)) as usize;
                (below.chain(along).chain(above).collect(), n_along)
            })
            .collect();
        let all: f64 = coordinates.iter().map(|(c, _)| c.len() as f64).product();
        let interior: f64 = coordinates.iter().map(|&(_, n)| n as f64).product();
        check_size(all - interior, all)?;
        let lo = [0i64; D];
        let hi: [i64; D] = std::array::from_fn(|i| coordinates[i].0.len() as i64 - 1);
        let mut points = Vec::new();
        for_each_index(&lo, &hi, |k| {
            let outside = |i: usize| {
                let k = k[i] as usize;
                k < layers || k >= layers + coordinates[i].1
            };
            if (0..D).any(outside) {
                let x = Vector::<D>::from_fn(|i, _| coordinates[i].0[k[i] as usize]);
                if in_bounds(&x, bounds, self) {
                    points.push(x);
                }
            }
        });
        Ok(points)
    }

    fn box_outside<const D: usize>(
        &self,
        min: &Vector<D>,
        max: &Vector<D>,
        bounds: Option<&(Vector<D>, Vector<D>)>,
    ) -> Result<Vec<Vector<D>>, String> {
        let layers = self.layers() as f64;
        let mut lo = [0; D];
        let mut hi = [0; D];
        let (mut all, mut core) = (1.0, 1.0);
        for i in 0..D {
            (lo[i], hi[i]) = self.range(min[i], min[i], max[i]);
            let n = range_len((lo[i], hi[i]));
            all *= n;
            core *= (n - 2.0 * layers).max(0.0);
        }
        check_size(all - core, all)?;
        let mut points = Vec::new();
        for_each_lattice_point(min, self.dx, &lo, &hi, |x| {
            if self.in_band(box_sdf(min, max, &x).0) && in_bounds(&x, bounds, self) {
                points.push(x);
            }
        });
        Ok(points)
    }

    fn cylinder<const D: usize>(
        &self,
        center: &Vector<D>,
        radius: f64,
        axis: &Vector<D>,
        inside: bool,
        bounds: Option<&(Vector<D>, Vector<D>)>,
    ) -> Result<Vec<Vector<D>>, String> {
        let dx = self.dx;
        let eps = self.eps();
        let layers = self.layers();
        check_size(layers as f64, layers as f64)?;
        // (radius, number of points); radius 0 is the single centre particle.
        let mut rings: Vec<(f64, usize)> = Vec::new();
        for k in 0..layers {
            let depth = (k as f64 + 0.5) * dx;
            let r = if inside {
                radius + depth
            } else {
                radius - depth
            };
            if r >= 0.5 * dx - eps {
                rings.push((r, ((2.0 * PI * r / dx).round() as usize).max(1)));
            } else {
                // Within dx/2 of the centre a ring would crowd its points closer than dx.
                if r > -0.5 * dx + eps {
                    rings.push((0.0, 1));
                }
                break;
            }
        }
        let per_slice: f64 = rings.iter().map(|&(_, n)| n as f64).sum();
        let (u, v) = if D == 2 {
            (unit_axis(0), unit_axis(1))
        } else {
            let basis = orthonormal_complement(axis);
            (basis[0], basis[1])
        };
        let ring_points = |offset: Vector<D>, points: &mut Vec<Vector<D>>| {
            for &(r, n) in &rings {
                for j in 0..n {
                    let angle = 2.0 * PI * j as f64 / n as f64;
                    points.push(offset + (u * angle.cos() + v * angle.sin()) * r);
                }
            }
        };
        let mut points = Vec::new();
        if D == 2 {
            check_size(per_slice, per_slice)?;
            ring_points(*center, &mut points);
            points.retain(|x| in_bounds(x, bounds, self));
            return Ok(points);
        }
        let (lo, hi) = bounds.ok_or("a 3D cylinder needs min and max to limit its length")?;
        // Along a coordinate axis the slices share the fluid lattice's coordinates exactly.
        let aligned = coordinate_axis(axis);
        let (s_lo, s_hi) = match aligned {
            Some(j) => (lo[j], hi[j]),
            None => projection_range(axis, center, lo, hi),
        };
        let (m_lo, m_hi) = self.range(s_lo, s_lo, s_hi);
        let slices = range_len((m_lo, m_hi));
        check_size(per_slice * slices, per_slice * slices)?;
        for m in m_lo..=m_hi {
            let s = s_lo + (m as f64 + 0.5) * dx;
            let start = points.len();
            match aligned {
                Some(j) => {
                    ring_points(*center, &mut points);
                    for x in &mut points[start..] {
                        x[j] = s;
                    }
                }
                None => ring_points(center + axis * s, &mut points),
            }
        }
        Ok(points)
    }

    fn polygon<const D: usize>(
        &self,
        shape: &WallShape<D>,
        vertices: &[Vector<D>],
        inside: bool,
        bounds: Option<&(Vector<D>, Vector<D>)>,
    ) -> Result<Vec<Vector<D>>, String> {
        let t = self.thickness;
        let (mut b_min, mut b_max) = (vertices[0], vertices[0]);
        for v in vertices {
            b_min = b_min.inf(v);
            b_max = b_max.sup(v);
        }
        // A container's solid lies outside the vertices' box.
        let grow = if inside { t } else { 0.0 };
        let mut lo = [0; D];
        let mut hi = [0; D];
        let mut examined = 1.0;
        for i in 0..D {
            (lo[i], hi[i]) = self.range(b_min[i], b_min[i] - grow, b_max[i] + grow);
            examined *= range_len((lo[i], hi[i]));
        }
        let perimeter: f64 = polygon_edges(vertices)
            .map(|(a, b)| (b[0] - a[0]).hypot(b[1] - a[1]))
            .sum();
        // The area of a band of width t along the boundary, in lattice cells.
        let band = (perimeter * t + PI * t * t) / (self.dx * self.dx) + perimeter / self.dx;
        check_size(band.min(examined), examined)?;
        let mut points = Vec::new();
        for_each_lattice_point(&b_min, self.dx, &lo, &hi, |x| {
            if self.in_band(shape.signed_distance(&x)) && in_bounds(&x, bounds, self) {
                points.push(x);
            }
        });
        Ok(points)
    }

    fn mesh<const D: usize>(
        &self,
        shape: &WallShape<D>,
        mesh: &TriangleMesh,
        inside: bool,
        bounds: Option<&(Vector<D>, Vector<D>)>,
    ) -> Result<Vec<Vector<D>>, String> {
        let t = self.thickness;
        let (m_lo, m_hi) = mesh.bounds();
        let b_min = Vector::<D>::from_fn(|i, _| m_lo[i]);
        let grow = if inside { t } else { 0.0 };
        let mut lo = [0; D];
        let mut hi = [0; D];
        let mut examined = 1.0;
        for i in 0..D {
            (lo[i], hi[i]) = self.range(m_lo[i], m_lo[i] - grow, m_hi[i] + grow);
            examined *= range_len((lo[i], hi[i]));
        }
        // A shell of depth t under the surface, in lattice cells.
        let band = mesh.area() * (t / self.dx + 1.0) / (self.dx * self.dx);
        check_size(band.min(examined), examined)?;
        // Slab by slab along the last axis, in parallel: each lattice point costs a search of
        // the mesh's hierarchy.
        use rayon::prelude::*;
        let last = D - 1;
        let slabs: Vec<Vec<Vector<D>>> = (lo[last]..=hi[last])
            .into_par_iter()
            .map(|k| {
                let (mut slab_lo, mut slab_hi) = (lo, hi);
                slab_lo[last] = k;
                slab_hi[last] = k;
                let mut points = Vec::new();
                for_each_lattice_point(&b_min, self.dx, &slab_lo, &slab_hi, |x| {
                    if in_bounds(&x, bounds, self) && self.in_band(shape.signed_distance(&x)) {
                        points.push(x);
                    }
                });
                points
            })
            .collect();
        Ok(slabs.concat())
    }

    /// Whether a signed distance lies in `[-thickness, 0)`, up to rounding.
    fn in_band(&self, sdf: f64) -> bool {
        sdf < -self.eps() && sdf >= -self.thickness - self.eps()
    }
}

/// Refuses a fill of more than [`MAX_POINTS`] points or [`MAX_LATTICE`] lattice points.
fn check_size(points: f64, lattice: f64) -> Result<(), String> {
    if points.is_nan() || points > MAX_POINTS {
        return Err(format!(
            "fill would make about {points:.3e} boundary particles; the limit is {MAX_POINTS:.0}"
        ));
    }
    if lattice.is_nan() || lattice > MAX_LATTICE {
        return Err(format!(
            "fill would examine about {lattice:.3e} lattice points; the limit is {MAX_LATTICE:.0}"
        ));
    }
    Ok(())
}

/// Refuses bounds that are not finite or have `min > max` on an axis.
fn check_bounds<const D: usize>(lo: &Vector<D>, hi: &Vector<D>) -> Result<(), String> {
    if !finite(lo) || !finite(hi) {
        return Err("bounds are not finite".into());
    }
    for i in 0..D {
        if lo[i] > hi[i] {
            return Err(format!(
                "bounds min[{i}] = {} exceeds max[{i}] = {}",
                lo[i], hi[i]
            ));
        }
    }
    Ok(())
}

/// The number of indices in an inclusive range, as a float so that absurd ranges cannot
/// overflow before [`check_size`] refuses them.
fn range_len((lo, hi): (i64, i64)) -> f64 {
    (hi as f64 - lo as f64 + 1.0).max(0.0)
}

/// Calls `visit` with every index tuple of the inclusive box `lo..=hi`, first axis fastest.
pub(crate) fn for_each_index(lo: &[i64], hi: &[i64], mut visit: impl FnMut(&[i64])) {
    if lo.iter().zip(hi).any(|(a, b)| a > b) {
        return;
    }
    let mut k = lo.to_vec();
    loop {
        visit(&k);
        let mut axis = 0;
        loop {
            if axis == k.len() {
                return;
            }
            if k[axis] < hi[axis] {
                k[axis] += 1;
                break;
            }
            k[axis] = lo[axis];
            axis += 1;
        }
    }
}

/// Calls `visit` with every lattice point `origin + (k + 1/2) dx`, `lo <= k <= hi` per axis.
fn for_each_lattice_point<const D: usize>(
    origin: &Vector<D>,
    dx: f64,
    lo: &[i64; D],
    hi: &[i64; D],
    mut visit: impl FnMut(Vector<D>),
) {
    for_each_index(lo, hi, |k| {
        visit(Vector::<D>::from_fn(|i, _| {
            origin[i] + (k[i] as f64 + 0.5) * dx
        }))
    });
}

/// Whether `x` lies in the optional bounds (every axis, inclusive up to rounding).
fn in_bounds<const D: usize>(
    x: &Vector<D>,
    bounds: Option<&(Vector<D>, Vector<D>)>,
    lattice: &Lattice,
) -> bool {
    bounds.is_none_or(|(lo, hi)| in_box(x, lo, hi, None, lattice.eps()))
}

/// Whether `x` lies in `[lo, hi]` up to `eps` on every axis but `skip`.
fn in_box<const D: usize>(
    x: &Vector<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
    skip: Option<usize>,
    eps: f64,
) -> bool {
    (0..D).all(|i| Some(i) == skip || (x[i] >= lo[i] - eps && x[i] <= hi[i] + eps))
}

/// The range of `(y - anchor) . dir` over the box `[lo, hi]`.
fn projection_range<const D: usize>(
    dir: &Vector<D>,
    anchor: &Vector<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
) -> (f64, f64) {
    let (mut s_lo, mut s_hi) = (0.0, 0.0);
    for i in 0..D {
        let a = dir[i] * (lo[i] - anchor[i]);
        let b = dir[i] * (hi[i] - anchor[i]);
        s_lo += a.min(b);
        s_hi += a.max(b);
    }
    (s_lo, s_hi)
}

fn finite<const D: usize>(v: &Vector<D>) -> bool {
    v.iter().all(|c| c.is_finite())
}

/// The `i`-th coordinate unit vector.
fn unit_axis<const D: usize>(i: usize) -> Vector<D> {
    let mut e = Vector::<D>::zeros();
    e[i] = 1.0;
    e
}

/// The coordinate axis `n` lies along, if it does (up to rounding).
fn coordinate_axis<const D: usize>(n: &Vector<D>) -> Option<usize> {
    let j = n.iamax();
    let others_zero = (0..D).all(|i| i == j || n[i].abs() <= 1e-12 * n[j].abs());
    (n[j] != 0.0 && others_zero).then_some(j)
}

/// `D - 1` orthonormal vectors perpendicular to `n`, by Gram-Schmidt on the coordinate axes
/// least aligned with `n` first (for accuracy, and so that an axis-aligned `n` gets the other
/// coordinate axes in order).
fn orthonormal_complement<const D: usize>(n: &Vector<D>) -> Vec<Vector<D>> {
    let len = n.norm();
    let n_hat = if len > 0.0 { n / len } else { *n };
    let mut order: Vec<usize> = (0..D).collect();
    order.sort_by(|&a, &b| n_hat[a].abs().total_cmp(&n_hat[b].abs()));
    let mut basis: Vec<Vector<D>> = Vec::with_capacity(D.saturating_sub(1));
    for i in order {
        if basis.len() + 1 >= D {
            break;
        }
        let mut v = unit_axis::<D>(i);
        v -= n_hat * n_hat[i];
        for b in &basis {
            v -= b * b.dot(&v);
        }
        let v_len = v.norm();
        if v_len > 1e-6 {
            basis.push(v / v_len);
        }
    }
    basis
}

/// Per axis, how far `x` lies beyond the box `[min, max]` on that axis (negative inside: minus
/// the distance to the nearer of the two faces).
fn box_excess<const D: usize>(min: &Vector<D>, max: &Vector<D>, x: &Vector<D>) -> Vector<D> {
    Vector::<D>::from_fn(|i, _| (min[i] - x[i]).max(x[i] - max[i]))
}

/// The exact signed distance of the box `[min, max]`, positive outside, and its gradient (the
/// outward normal), computed from the faces directly so that a point on a face gives exactly 0.
fn box_sdf<const D: usize>(min: &Vector<D>, max: &Vector<D>, x: &Vector<D>) -> (f64, Vector<D>) {
    let q = box_excess(min, max, x);
    // Which face of each axis is the nearer (+1 the max face): the gradient's sign per axis.
    let side = Vector::<D>::from_fn(|i, _| {
        if x[i] - max[i] >= min[i] - x[i] {
            1.0
        } else {
            -1.0
        }
    });
    let outside = q.map(|c| c.max(0.0));
    let dist = outside.norm();
    if dist > 0.0 {
        (dist, outside.component_mul(&side) / dist)
    } else {
        // Inside or on the surface the nearest face is that of the largest excess.
        let i = q.imax();
        let mut g = Vector::<D>::zeros();
        g[i] = side[i];
        (q[i], g)
    }
}

/// The component of `x - center` perpendicular to the cylinder's axis (all of it in 2D).
fn radial<const D: usize>(center: &Vector<D>, axis: &Vector<D>, x: &Vector<D>) -> Vector<D> {
    let d = x - center;
    if D == 2 { d } else { d - axis * axis.dot(&d) }
}

// Polygons exist only in 2D; these helpers are called only when D == 2.

fn xyz<const D: usize>(v: &Vector<D>) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(v[0], v[1], v[2])
}

fn xy<const D: usize>(v: &Vector<D>) -> [f64; 2] {
    [v[0], v[1]]
}

/// The edges `(v[i], v[i + 1])` of the closed polygon.
fn polygon_edges<const D: usize>(
    vertices: &[Vector<D>],
) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
    let n = vertices.len();
    (0..n).map(move |i| (xy(&vertices[i]), xy(&vertices[(i + 1) % n])))
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Twice the signed area of the triangle `a, b, c`: positive when `c` is left of `a -> b`.
fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    cross(sub(b, a), sub(c, a))
}

/// The nearest point of the segment `a b` to `p`.
fn segment_nearest(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> [f64; 2] {
    let e = sub(b, a);
    let len2 = dot(e, e);
    let t = if len2 > 0.0 {
        (dot(sub(p, a), e) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    [a[0] + t * e[0], a[1] + t * e[1]]
}

/// The distance from `p` to the polygon's boundary, the nearest boundary point and the index
/// of its edge (the first of equally near ones).
fn polygon_nearest<const D: usize>(vertices: &[Vector<D>], p: [f64; 2]) -> (f64, [f64; 2], usize) {
    let mut best = (f64::INFINITY, p, 0);
    for (i, (a, b)) in polygon_edges(vertices).enumerate() {
        let q = segment_nearest(a, b, p);
        let d = sub(p, q);
        let dist = d[0].hypot(d[1]);
        if dist < best.0 {
            best = (dist, q, i);
        }
    }
    best
}

/// The winding number of the polygon about `p` (Sunday's crossing rule: half-open in `y`, so
/// a ray through a vertex is counted once), non-zero inside for either orientation.
fn winding_number<const D: usize>(vertices: &[Vector<D>], p: [f64; 2]) -> i32 {
    let mut wn = 0;
    for (a, b) in polygon_edges(vertices) {
        if a[1] <= p[1] {
            if b[1] > p[1] && orient(a, b, p) > 0.0 {
                wn += 1;
            }
        } else if b[1] <= p[1] && orient(a, b, p) < 0.0 {
            wn -= 1;
        }
    }
    wn
}

/// Twice the signed area (shoelace): positive for counter-clockwise vertices.
fn twice_signed_area<const D: usize>(vertices: &[Vector<D>]) -> f64 {
    polygon_edges(vertices).map(|(a, b)| cross(a, b)).sum()
}

/// The unit normal into the fluid of the polygon's boundary nearest to `p`.
fn polygon_normal<const D: usize>(vertices: &[Vector<D>], inside: bool, p: [f64; 2]) -> Vector<D> {
    let (dist, q, edge) = polygon_nearest(vertices, p);
    let mut n = unit_axis::<D>(0);
    if dist > 0.0 && dist.is_finite() {
        let d = sub(p, q);
        let fluid = (winding_number(vertices, p) != 0) == inside;
        let s = if fluid { 1.0 } else { -1.0 } / dist;
        n[0] = s * d[0];
        n[1] = s * d[1];
        return n;
    }
    // On the boundary: the edge's normal, its left side being the interior of a
    // counter-clockwise polygon.
    let n_vert = vertices.len();
    if n_vert < 2 {
        return n;
    }
    let e = sub(xy(&vertices[(edge + 1) % n_vert]), xy(&vertices[edge]));
    let len = e[0].hypot(e[1]);
    if len == 0.0 || !len.is_finite() {
        return n;
    }
    let interior = if twice_signed_area(vertices) >= 0.0 {
        1.0
    } else {
        -1.0
    };
    let s = if inside { interior } else { -interior } / len;
    n[0] = -s * e[1];
    n[1] = s * e[0];
    n
}

/// Whether the closed segments `p1 p2` and `q1 q2` share a point.
fn segments_intersect(p1: [f64; 2], p2: [f64; 2], q1: [f64; 2], q2: [f64; 2]) -> bool {
    let d1 = orient(q1, q2, p1);
    let d2 = orient(q1, q2, p2);
    let d3 = orient(p1, p2, q1);
    let d4 = orient(p1, p2, q2);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    // Collinear cases: an endpoint on the other segment.
    let on = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        c[0] >= a[0].min(b[0])
            && c[0] <= a[0].max(b[0])
            && c[1] >= a[1].min(b[1])
            && c[1] <= a[1].max(b[1])
    };
    (d1 == 0.0 && on(q1, q2, p1))
        || (d2 == 0.0 && on(q1, q2, p2))
        || (d3 == 0.0 && on(p1, p2, q1))
        || (d4 == 0.0 && on(p1, p2, q2))
}

fn check_polygon<const D: usize>(vertices: &[Vector<D>]) -> Result<(), String> {
    if D != 2 {
        return Err(format!("a polygon exists only in 2D, not in {D}D"));
    }
    let n = vertices.len();
    if n < 3 {
        return Err(format!("polygon has {n} vertices; at least 3"));
    }
    if let Some(i) = vertices.iter().position(|v| !finite(v)) {
        return Err(format!("polygon vertex {i} is not finite"));
    }
    let v: Vec<[f64; 2]> = vertices.iter().map(xy).collect();
    for i in 0..n {
        let j = (i + 1) % n;
        if v[i] == v[j] {
            return Err(format!("polygon vertices {i} and {j} coincide"));
        }
    }
    for i in 0..n {
        // Adjacent edges share a vertex by construction. An edge that folds back along its
        // neighbour always reaches a non-adjacent edge (or, in a triangle, leaves zero area),
        // so this test and the area's cover it.
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            if segments_intersect(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n]) {
                return Err(format!(
                    "polygon edges {i} and {j} intersect; it must be simple"
                ));
            }
        }
    }
    let (mut lo, mut hi) = (v[0], v[0]);
    for p in &v {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let diag = sub(hi, lo);
    // Relative to the size, so that the test does not depend on the units.
    if twice_signed_area(vertices).abs() <= 1e-12 * dot(diag, diag) {
        return Err("polygon has zero area".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    type V2 = Vector<2>;
    type V3 = Vector<3>;

    fn v2(x: f64, y: f64) -> V2 {
        V2::new(x, y)
    }

    fn v3(x: f64, y: f64, z: f64) -> V3 {
        V3::new(x, y, z)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    /// A small deterministic generator in [0, 1), so that the tests need no crates.
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn square(x0: f64, y0: f64, x1: f64, y1: f64, inside: bool) -> WallShape<2> {
        WallShape::Polygon {
            vertices: vec![v2(x0, y0), v2(x1, y0), v2(x1, y1), v2(x0, y1)],
            inside,
        }
    }

    fn assert_sdf<const D: usize>(shape: &WallShape<D>, x: Vector<D>, expected: f64) {
        let got = shape.signed_distance(&x);
        assert!(
            close(got, expected),
            "{shape:?} at {x:?}: {got} != {expected}"
        );
        assert_eq!(shape.contains_solid(&x), expected < 0.0);
    }

    /// The normal is unit, equals the central-difference gradient of the signed distance, and
    /// stepping along it moves into the fluid.
    fn assert_normal<const D: usize>(shape: &WallShape<D>, x: Vector<D>) {
        let n = shape.normal(&x);
        assert!(
            close(n.norm(), 1.0),
            "{shape:?} at {x:?}: |n| = {}",
            n.norm()
        );
        let h = 1e-6;
        let grad = Vector::<D>::from_fn(|i, _| {
            let e = unit_axis::<D>(i) * h;
            (shape.signed_distance(&(x + e)) - shape.signed_distance(&(x - e))) / (2.0 * h)
        });
        assert!(
            (n - grad).norm() < 1e-6,
            "{shape:?} at {x:?}: n = {n:?}, gradient = {grad:?}"
        );
        assert!(shape.signed_distance(&(x + n * 1e-3)) > shape.signed_distance(&x));
    }

    fn sorted<const D: usize>(mut points: Vec<Vector<D>>) -> Vec<Vector<D>> {
        points.sort_by(|a, b| {
            a.iter()
                .zip(b.iter())
                .map(|(p, q)| p.total_cmp(q))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        points
    }

    #[test]
    fn plane_signed_distance_2d_and_3d() {
        let floor = WallShape::Plane {
            point: v2(0.0, 1.0),
            normal: v2(0.0, 1.0),
        };
        assert_sdf(&floor, v2(3.0, 2.5), 1.5);
        assert_sdf(&floor, v2(-7.0, -1.0), -2.0);
        let tilted = WallShape::Plane {
            point: v2(0.0, 0.0),
            normal: v2(0.6, 0.8),
        };
        assert_sdf(&tilted, v2(3.0, 4.0), 5.0);
        assert_sdf(&tilted, v2(-0.8, 0.6), 0.0);
        let lid = WallShape::Plane {
            point: v3(0.0, 0.0, 0.5),
            normal: v3(0.0, 0.0, -1.0),
        };
        assert_sdf(&lid, v3(1.0, 1.0, 0.0), 0.5);
        assert_sdf(&lid, v3(1.0, -4.0, 1.0), -0.5);
    }

    #[test]
    fn box_signed_distance_2d() {
        let tank = WallShape::BoxInside {
            min: v2(0.0, 0.0),
            max: v2(1.0, 0.5),
        };
        let block = WallShape::BoxOutside {
            min: v2(0.0, 0.0),
            max: v2(1.0, 0.5),
        };
        for (x, d) in [
            (v2(0.5, 0.25), 0.25),
            (v2(0.1, 0.25), 0.1),
            (v2(0.9, 0.45), 0.05),
            (v2(-0.3, 0.25), -0.3),
            (v2(0.5, 0.9), -0.4),
            (v2(-0.3, -0.4), -0.5),
            (v2(1.3, 0.9), -0.5),
            (v2(0.0, 0.2), 0.0),
            (v2(1.0, 0.5), 0.0),
        ] {
            assert_sdf(&tank, x, d);
            assert_sdf(&block, x, -d);
        }
    }

    #[test]
    fn box_signed_distance_3d() {
        let tank = WallShape::BoxInside {
            min: V3::zeros(),
            max: v3(1.0, 1.0, 1.0),
        };
        let block = WallShape::BoxOutside {
            min: V3::zeros(),
            max: v3(1.0, 1.0, 1.0),
        };
        for (x, d) in [
            (v3(0.5, 0.5, 0.5), 0.5),
            (v3(0.2, 0.3, 0.4), 0.2),
            (v3(0.5, 0.5, 1.2), -0.2),
            (v3(2.0, 2.0, 2.0), -(3.0f64).sqrt()),
            (v3(1.3, 0.5, -0.4), -0.5),
        ] {
            assert_sdf(&tank, x, d);
            assert_sdf(&block, x, -d);
        }
    }

    #[test]
    fn cylinder_signed_distance_2d_and_3d() {
        let disc = WallShape::Cylinder {
            center: v2(1.0, 1.0),
            radius: 0.5,
            axis: V2::zeros(),
            inside: false,
        };
        assert_sdf(&disc, v2(1.0, 2.0), 0.5);
        assert_sdf(&disc, v2(1.0, 1.2), -0.3);
        assert_sdf(&disc, v2(4.0, 5.0), 4.5);
        let pipe = WallShape::Cylinder {
            center: v2(1.0, 1.0),
            radius: 0.5,
            axis: V2::zeros(),
            inside: true,
        };
        assert_sdf(&pipe, v2(1.0, 2.0), -0.5);
        assert_sdf(&pipe, v2(1.0, 1.0), 0.5);
        let rod = WallShape::Cylinder {
            center: V3::zeros(),
            radius: 2.0,
            axis: v3(0.0, 0.0, 1.0),
            inside: false,
        };
        assert_sdf(&rod, v3(3.0, 4.0, 7.0), 3.0);
        assert_sdf(&rod, v3(1.0, 0.0, -9.0), -1.0);
        let s = 0.5f64.sqrt();
        let tilted = WallShape::Cylinder {
            center: V3::zeros(),
            radius: 1.0,
            axis: v3(s, s, 0.0),
            inside: true,
        };
        // (2, 0, 3) = sqrt(2) along the axis + (1, -1, 3) across it.
        assert_sdf(&tilted, v3(2.0, 0.0, 3.0), 1.0 - 11.0f64.sqrt());
        assert_sdf(&tilted, v3(5.0, 5.0, 0.5), 0.5);
    }

    #[test]
    fn polygon_signed_distance() {
        let ccw = square(0.0, 0.0, 1.0, 1.0, false);
        let WallShape::Polygon { vertices, .. } = &ccw else {
            unreachable!()
        };
        let cw = WallShape::Polygon {
            vertices: vertices.iter().rev().copied().collect(),
            inside: false,
        };
        let container = square(0.0, 0.0, 1.0, 1.0, true);
        for (x, d) in [
            (v2(0.5, 0.5), -0.5),
            (v2(0.2, 0.7), -0.2),
            (v2(2.0, 0.5), 1.0),
            (v2(2.0, 2.0), 2.0f64.sqrt()),
            (v2(-0.3, -0.4), 0.5),
            (v2(0.0, 0.5), 0.0),
            (v2(1.0, 1.0), 0.0),
        ] {
            assert_sdf(&ccw, x, d);
            assert_sdf(&cw, x, d);
            assert_sdf(&container, x, -d);
        }
        // An L: its reflex corner at (1, 1) is nearest to points in the notch.
        let ell = WallShape::Polygon {
            vertices: vec![
                v2(0.0, 0.0),
                v2(2.0, 0.0),
                v2(2.0, 1.0),
                v2(1.0, 1.0),
                v2(1.0, 2.0),
                v2(0.0, 2.0),
            ],
            inside: false,
        };
        assert_sdf(&ell, v2(1.5, 1.5), 0.5);
        assert_sdf(&ell, v2(1.3, 1.6), 0.3);
        assert_sdf(&ell, v2(0.8, 0.8), -(0.08f64).sqrt());
        assert_sdf(&ell, v2(1.2, 1.1), 0.1);
        assert_sdf(&ell, v2(0.5, 0.5), -0.5);
        assert_sdf(&ell, v2(0.9, 1.5), -0.1);
        assert_sdf(&ell, v2(3.0, 2.0), 2.0f64.sqrt());
    }

    #[test]
    fn triangle_matches_brute_force() {
        let (a, b, c) = ([0.1, 0.2], [1.7, 0.4], [0.6, 1.9]);
        let triangle = WallShape::Polygon {
            vertices: vec![v2(a[0], a[1]), v2(b[0], b[1]), v2(c[0], c[1])],
            inside: false,
        };
        let seg = |p: [f64; 2], q: [f64; 2], x: [f64; 2]| {
            let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
            let t =
                (((x[0] - p[0]) * ex + (x[1] - p[1]) * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
            (x[0] - p[0] - t * ex).hypot(x[1] - p[1] - t * ey)
        };
        let side = |p: [f64; 2], q: [f64; 2], x: [f64; 2]| {
            (q[0] - p[0]) * (x[1] - p[1]) - (q[1] - p[1]) * (x[0] - p[0])
        };
        let mut rng = Lcg(7);
        let mut inside_count = 0;
        for _ in 0..2000 {
            let x = [rng.next() * 3.0 - 0.6, rng.next() * 3.0 - 0.6];
            let dist = seg(a, b, x).min(seg(b, c, x)).min(seg(c, a, x));
            let s = [side(a, b, x), side(b, c, x), side(c, a, x)];
            let inside = s.iter().all(|&v| v > 0.0) || s.iter().all(|&v| v < 0.0);
            inside_count += inside as usize;
            let expected = if inside { -dist } else { dist };
            assert_sdf(&triangle, v2(x[0], x[1]), expected);
            let n = triangle.normal(&v2(x[0], x[1]));
            assert!(close(n.norm(), 1.0));
        }
        assert!(inside_count > 100, "too few points inside: {inside_count}");
    }

    #[test]
    fn normals_are_sdf_gradients_into_the_fluid() {
        let tank = WallShape::BoxInside {
            min: v2(0.0, 0.0),
            max: v2(1.0, 0.5),
        };
        let block = WallShape::BoxOutside {
            min: v2(0.0, 0.0),
            max: v2(1.0, 0.5),
        };
        // Inside off the diagonals, beside the faces outside, and beyond the corners.
        for x in [
            v2(0.1, 0.3),
            v2(0.9, 0.2),
            v2(0.5, 0.45),
            v2(-0.2, 0.3),
            v2(0.4, 0.7),
            v2(-0.3, -0.4),
            v2(1.2, 0.6),
        ] {
            assert_normal(&tank, x);
            assert_normal(&block, x);
        }
        let tank3 = WallShape::BoxInside {
            min: V3::zeros(),
            max: v3(1.0, 2.0, 3.0),
        };
        for x in [v3(0.2, 1.0, 1.5), v3(-0.5, 3.0, 4.0), v3(0.5, 2.5, 1.0)] {
            assert_normal(&tank3, x);
        }
        let disc = WallShape::Cylinder {
            center: v2(1.0, 1.0),
            radius: 0.5,
            axis: V2::zeros(),
            inside: false,
        };
        let pipe = WallShape::Cylinder {
            center: V3::zeros(),
            radius: 1.0,
            axis: v3(0.0, 0.6, 0.8),
            inside: true,
        };
        for x in [v2(1.3, 1.1), v2(0.2, 2.0)] {
            assert_normal(&disc, x);
        }
        for x in [v3(0.3, 0.2, -0.5), v3(1.5, -2.0, 3.0)] {
            assert_normal(&pipe, x);
        }
        let tilted = WallShape::Plane {
            point: v3(1.0, 2.0, 3.0),
            normal: v3(2.0, -1.0, 2.0) / 3.0,
        };
        assert_normal(&tilted, v3(0.0, 0.0, 0.0));
        assert_normal(&tilted, v3(5.0, 0.0, 4.0));
        let ell = WallShape::Polygon {
            vertices: vec![
                v2(0.0, 0.0),
                v2(2.0, 0.0),
                v2(2.0, 1.0),
                v2(1.0, 1.0),
                v2(1.0, 2.0),
                v2(0.0, 2.0),
            ],
            inside: true,
        };
        for x in [
            v2(0.5, 0.3),
            v2(1.3, 1.6),
            v2(1.2, 1.1),
            v2(0.8, 0.7),
            v2(-0.3, -0.4),
            v2(2.5, 0.5),
            v2(0.3, 1.6),
        ] {
            assert_normal(&ell, x);
        }
    }

    #[test]
    fn normals_on_the_surface_and_axis_are_finite() {
        let tank = WallShape::BoxInside {
            min: v2(0.0, 0.0),
            max: v2(1.0, 0.5),
        };
        assert_eq!(tank.normal(&v2(0.0, 0.25)), v2(1.0, 0.0));
        assert_eq!(tank.normal(&v2(0.5, 0.5)), v2(0.0, -1.0));
        let obstacle = square(0.0, 0.0, 1.0, 1.0, false);
        assert_eq!(obstacle.normal(&v2(0.5, 0.0)), v2(0.0, -1.0));
        assert_eq!(obstacle.normal(&v2(1.0, 0.5)), v2(1.0, 0.0));
        let container = square(0.0, 0.0, 1.0, 1.0, true);
        assert_eq!(container.normal(&v2(1.0, 0.5)), v2(-1.0, 0.0));
        let corner = container.normal(&v2(0.0, 0.0));
        assert!(close(corner.norm(), 1.0));
        let pipe = WallShape::Cylinder {
            center: V3::zeros(),
            radius: 1.0,
            axis: v3(0.0, 0.0, 1.0),
            inside: true,
        };
        let n = pipe.normal(&v3(0.0, 0.0, 2.0));
        assert!(close(n.norm(), 1.0) && close(n.z, 0.0));
    }

    #[test]
    fn tank_fill_has_full_corners() {
        let (dx, t) = (0.05, 0.15);
        let tank = WallShape::BoxInside {
            min: v2(0.0, 0.0),
            max: v2(1.0, 0.5),
        };
        let points = tank.fill(dx, t, None).unwrap();
        assert_eq!(points.len(), (20 + 6) * (10 + 6) - 20 * 10);
        assert_eq!(points.len(), 216);
        for x in &points {
            let sdf = tank.signed_distance(x);
            assert!(sdf < 0.0, "{x:?} is not in the solid");
            let beside_a_face = (0.0..=1.0).contains(&x.x) || (0.0..=0.5).contains(&x.y);
            if beside_a_face {
                assert!(sdf >= -t - 1e-12, "{x:?} is {sdf} deep");
            } else {
                // A corner point: its depth in each axis is at most t.
                assert!((-t..0.0).contains(&x.x) || (1.0..1.0 + t).contains(&x.x));
                assert!((-t..0.0).contains(&x.y) || (0.5..0.5 + t).contains(&x.y));
            }
        }
        // The first layer is half a spacing behind each face.
        let first = points
            .iter()
            .map(|x| -tank.signed_distance(x))
            .fold(f64::INFINITY, f64::min);
        assert!(close(first, 0.5 * dx));
        let bottom: Vec<_> = points
            .iter()
            .filter(|x| (0.0..=1.0).contains(&x.x) && x.y < 0.0)
            .collect();
        assert_eq!(bottom.len(), 3 * 20);
        for x in &bottom {
            assert!(
                [-0.025, -0.075, -0.125].iter().any(|&y| close(x.y, y)),
                "{x:?}"
            );
        }
        assert!(
            points
                .iter()
                .any(|x| close(x.x, 1.025) && close(x.y, 0.475))
        );
        assert!(
            points
                .iter()
                .any(|x| close(x.x, -0.125) && close(x.y, 0.625))
        );
    }

    #[test]
    fn tank_off_the_lattice_has_every_first_layer_half_a_spacing_behind() {
        // 1.013 x 0.5071 is 20.26 x 10.142 spacings: the far faces are off the lattice.
        let (dx, t) = (0.05, 0.15);
        for (min, max) in [
            (v2(0.0, 0.0), v2(1.013, 0.5071)),
            (v2(-0.0123, 0.004), v2(0.9871, 0.5)),
        ] {
            let tank = WallShape::BoxInside { min, max };
            let points = tank.fill(dx, t, None).unwrap();
            // Beside each face (within the box along it), the layers at (k + 1/2) dx.
            for axis in 0..2 {
                let beside = |x: &V2| (min[1 - axis]..=max[1 - axis]).contains(&x[1 - axis]);
                for (face, outward) in [(min[axis], -1.0), (max[axis], 1.0)] {
                    let mut depths: Vec<f64> = points
                        .iter()
                        .filter(|x| beside(x) && (x[axis] - face) * outward > 0.0)
                        .map(|x| (x[axis] - face) * outward)
                        .collect();
                    depths.sort_by(f64::total_cmp);
                    depths.dedup_by(|a, b| close(*a, *b));
                    assert_eq!(depths.len(), 3, "{min:?} {max:?} axis {axis}");
                    for (k, d) in depths.iter().enumerate() {
                        assert!(close(*d, (k as f64 + 0.5) * dx), "{d} at layer {k}");
                    }
                }
            }
            // Along the box the lattice is the fluid's, anchored at `min`; the count follows.
            let (nx, ny) = (20, 10);
            assert_eq!(points.len(), (nx + 6) * (ny + 6) - nx * ny);
            assert!(points.iter().all(|x| tank.signed_distance(x) < 0.0));
            let bottom = points
                .iter()
                .filter(|x| (min.x..=max.x).contains(&x.x) && x.y < min.y);
            assert!(bottom.into_iter().all(|x| {
                let k = (x.x - min.x) / dx - 0.5;
                close(k, k.round())
            }));
        }
    }

    #[test]
    fn box_fill_clipped_to_bounds_makes_a_periodic_channel() {
        let channel = WallShape::BoxInside {
            min: v2(0.0, 0.0),
            max: v2(1.0, 0.5),
        };
        let points = channel
            .fill(0.05, 0.15, Some((v2(0.0, -1.0), v2(1.0, 1.5))))
            .unwrap();
        // Only the bottom and top walls: 20 columns of 3 layers each.
        assert_eq!(points.len(), 2 * 3 * 20);
        assert!(points.iter().all(|x| x.x > 0.0 && x.x < 1.0));
    }

    #[test]
    fn box_outside_fill_is_a_shell() {
        let block = WallShape::BoxOutside {
            min: v2(0.0, 0.0),
            max: v2(1.0, 0.6),
        };
        let points = block.fill(0.1, 0.2, None).unwrap();
        // 10 x 6 lattice points, less the 6 x 2 core deeper than 0.2.
        assert_eq!(points.len(), 10 * 6 - 6 * 2);
        for x in &points {
            let sdf = block.signed_distance(x);
            assert!((-0.2..0.0).contains(&sdf), "{x:?}: {sdf}");
        }
        let small = WallShape::BoxOutside {
            min: v3(0.0, 0.0, 0.0),
            max: v3(0.3, 0.3, 0.3),
        };
        assert_eq!(small.fill(0.1, 0.2, None).unwrap().len(), 27);
    }

    #[test]
    fn plane_fill_layers_and_positions() {
        let floor = WallShape::Plane {
            point: v2(0.0, 0.0),
            normal: v2(0.0, 1.0),
        };
        let points = floor
            .fill(0.1, 0.3, Some((v2(0.0, 0.0), v2(1.0, 1.0))))
            .unwrap();
        assert_eq!(points.len(), 3 * 10);
        for (k, depth) in [0.05, 0.15, 0.25].iter().enumerate() {
            let layer: Vec<_> = points.iter().filter(|x| close(x.y, -depth)).collect();
            assert_eq!(layer.len(), 10, "layer {k}");
            for (m, x) in layer.iter().enumerate() {
                assert!(close(x.x, (m as f64 + 0.5) * 0.1), "{x:?}");
            }
        }
        assert!(points.contains(&v2(0.05, -0.05)));
        assert!(points.contains(&v2(0.0 + 9.5 * 0.1, 0.0 - 2.5 * 0.1)));

        // Anchored at the bounds, not at the plane's point: a periodic length 10 dx.
        let shifted = WallShape::Plane {
            point: v2(0.0, 0.2),
            normal: v2(0.0, 1.0),
        };
        let points = shifted
            .fill(0.1, 0.3, Some((v2(0.3, 0.0), v2(1.3, 1.0))))
            .unwrap();
        assert_eq!(points.len(), 30);
        assert!(points.contains(&v2(0.3 + 0.5 * 0.1, 0.2 - 0.5 * 0.1)));
        assert!(points.contains(&v2(0.3 + 9.5 * 0.1, 0.2 - 2.5 * 0.1)));
        assert!(points.iter().all(|x| x.x > 0.3 && x.x < 1.3));

        // 3D: a lid facing down, 10 x 5 per layer.
        let lid = WallShape::Plane {
            point: v3(0.0, 0.0, 1.0),
            normal: v3(0.0, 0.0, -1.0),
        };
        let points = lid
            .fill(0.1, 0.2, Some((V3::zeros(), v3(1.0, 0.5, 1.0))))
            .unwrap();
        assert_eq!(points.len(), 2 * 10 * 5);
        // Exactly `bounds.0 + (m + 1/2) dx` in plane, `point - (k + 1/2) dx normal` across.
        assert!(points.contains(&v3(0.0 + 0.5 * 0.1, 0.0 + 4.5 * 0.1, 1.0 + 0.5 * 0.1)));
        assert!(points.contains(&v3(0.0 + 9.5 * 0.1, 0.0 + 0.5 * 0.1, 1.0 + 1.5 * 0.1)));
    }

    #[test]
    fn tilted_plane_fill_stays_in_its_layers_and_bounds() {
        let slope = WallShape::Plane {
            point: v2(0.5, 0.5),
            normal: v2(0.6, 0.8),
        };
        let (lo, hi) = (v2(0.0, 0.0), v2(1.0, 1.0));
        let points = slope.fill(0.05, 0.15, Some((lo, hi))).unwrap();
        // About 3 layers of a 1.2-long chord.
        assert!((60..=80).contains(&points.len()), "{}", points.len());
        for x in &points {
            assert!(
                x.x >= 0.0 && x.x <= 1.0 && x.y >= 0.0 && x.y <= 1.0,
                "{x:?}"
            );
            let depth = -slope.signed_distance(x);
            assert!(
                [0.025, 0.075, 0.125]
                    .iter()
                    .any(|&d| (depth - d).abs() < 1e-12),
                "{x:?} at depth {depth}"
            );
        }
        // Along the line, each layer's points are dx apart.
        let mut first: Vec<f64> = points
            .iter()
            .filter(|x| (slope.signed_distance(x) + 0.025).abs() < 1e-12)
            .map(|x| x.dot(&v2(0.8, -0.6)))
            .collect();
        first.sort_by(f64::total_cmp);
        for w in first.windows(2) {
            assert!(close(w[1] - w[0], 0.05));
        }
    }

    #[test]
    fn cylinder_fill_rings() {
        let dx = 0.1;
        let pipe = WallShape::Cylinder {
            center: v2(0.0, 0.0),
            radius: 1.0,
            axis: V2::zeros(),
            inside: true,
        };
        let points = pipe.fill(dx, 0.3, None).unwrap();
        let counts: Vec<usize> = [1.05, 1.15, 1.25]
            .iter()
            .map(|&r: &f64| (2.0 * PI * r / dx).round() as usize)
            .collect();
        assert_eq!(counts, [66, 72, 79]);
        assert_eq!(points.len(), 66 + 72 + 79);
        for (&r, &n) in [1.05, 1.15, 1.25].iter().zip(&counts) {
            let ring = points.iter().filter(|x| close(x.norm(), r)).count();
            assert_eq!(ring, n, "ring {r}");
        }

        // An obstacle of R = 3 dx: rings at 2.5, 1.5 and 0.5 dx, then the centre is passed.
        let rod = WallShape::Cylinder {
            center: v2(1.0, 1.0),
            radius: 0.3,
            axis: V2::zeros(),
            inside: false,
        };
        assert_eq!(rod.fill(dx, 0.5, None).unwrap().len(), 16 + 9 + 3);
        // R = 3.5 dx: rings at 3, 2 and 1 dx, then one particle at the centre.
        let rod = WallShape::Cylinder {
            center: v2(1.0, 1.0),
            radius: 0.35,
            axis: V2::zeros(),
            inside: false,
        };
        let points = rod.fill(dx, 0.5, None).unwrap();
        assert_eq!(points.len(), 19 + 13 + 6 + 1);
        assert!(points.iter().any(|x| close((x - v2(1.0, 1.0)).norm(), 0.0)));
        let tiny = WallShape::Cylinder {
            center: v2(1.0, 1.0),
            radius: 0.02,
            axis: V2::zeros(),
            inside: false,
        };
        assert_eq!(tiny.fill(dx, 0.3, None).unwrap(), vec![v2(1.0, 1.0)]);

        // 3D: the pipe's rings stacked at (m + 1/2) dx over the bounds' extent along z.
        let pipe3 = WallShape::Cylinder {
            center: v3(0.0, 0.0, 0.0),
            radius: 1.0,
            axis: v3(0.0, 0.0, 1.0),
            inside: true,
        };
        let bounds = (v3(-1.0, -1.0, 0.0), v3(1.0, 1.0, 1.0));
        let points = pipe3.fill(dx, 0.3, Some(bounds)).unwrap();
        assert_eq!(points.len(), 10 * (66 + 72 + 79));
        for m in 0..10 {
            let z = (m as f64 + 0.5) * dx;
            assert_eq!(points.iter().filter(|x| x.z == z).count(), 66 + 72 + 79);
        }
        for x in &points {
            assert!((-0.3 - 1e-12..0.0).contains(&pipe3.signed_distance(x)));
        }
    }

    #[test]
    fn square_polygon_fills_like_the_box() {
        for (x0, y0, x1, y1) in [(0.0, 0.0, 1.0, 1.0), (0.2, 0.1, 1.2, 0.7)] {
            let polygon = square(x0, y0, x1, y1, false);
            let block = WallShape::BoxOutside {
                min: v2(x0, y0),
                max: v2(x1, y1),
            };
            let a = sorted(polygon.fill(0.1, 0.2, None).unwrap());
            let b = sorted(block.fill(0.1, 0.2, None).unwrap());
            assert!(!a.is_empty());
            assert_eq!(a, b);
        }
    }

    #[test]
    fn polygon_container_fill_is_in_the_band() {
        let container = square(0.0, 0.0, 1.0, 1.0, true);
        let points = container.fill(0.1, 0.2, None).unwrap();
        // The tank's (10 + 4)^2 - 10^2 = 96, less the outermost corner point of each corner,
        // sqrt(2) 0.15 > 0.2 away from the square.
        assert_eq!(points.len(), 92);
        for x in &points {
            let sdf = container.signed_distance(x);
            assert!((-0.2..0.0).contains(&sdf), "{x:?}: {sdf}");
        }
    }

    #[test]
    fn nearest_wall_is_the_union() {
        let shapes = vec![
            WallShape::BoxInside {
                min: v2(0.0, 0.0),
                max: v2(2.0, 1.0),
            },
            WallShape::Cylinder {
                center: v2(1.0, 0.5),
                radius: 0.2,
                axis: V2::zeros(),
                inside: false,
            },
        ];
        let (i, d) = nearest_wall(&shapes, &v2(1.0, 0.95)).unwrap();
        assert_eq!(i, 0);
        assert!(close(d, 0.05));
        let (i, d) = nearest_wall(&shapes, &v2(1.3, 0.5)).unwrap();
        assert_eq!(i, 1);
        assert!(close(d, 0.1));
        assert_eq!(nearest_wall::<2>(&[], &v2(0.0, 0.0)), None);
    }

    #[test]
    fn normalized_makes_unit_directions() {
        let plane = WallShape::Plane {
            point: v2(0.0, 0.0),
            normal: v2(0.0, 3.0),
        };
        assert!(plane.check().is_err());
        let plane = plane.normalized();
        assert_eq!(
            plane,
            WallShape::Plane {
                point: v2(0.0, 0.0),
                normal: v2(0.0, 1.0)
            }
        );
        assert!(plane.check().is_ok());
        let rod = WallShape::Cylinder {
            center: V3::zeros(),
            radius: 1.0,
            axis: v3(0.0, 2.0, 0.0),
            inside: false,
        }
        .normalized();
        assert!(rod.check().is_ok());
    }

    #[test]
    fn check_errors() {
        let err = |s: WallShape<2>| s.check().unwrap_err();
        let err3 = |s: WallShape<3>| s.check().unwrap_err();
        assert_eq!(
            err(WallShape::Plane {
                point: v2(0.0, 0.0),
                normal: v2(0.0, 0.0)
            }),
            "plane normal is zero"
        );
        assert!(
            err(WallShape::Plane {
                point: v2(0.0, 0.0),
                normal: v2(1.0, 1.0)
            })
            .contains("unit vector")
        );
        assert_eq!(
            err(WallShape::BoxInside {
                min: v2(0.0, 0.5),
                max: v2(1.0, 0.5)
            }),
            "box min[1] = 0.5 is not below max[1] = 0.5"
        );
        assert!(
            err(WallShape::BoxOutside {
                min: v2(2.0, 0.0),
                max: v2(1.0, 1.0)
            })
            .contains("min[0]")
        );
        assert!(
            err(WallShape::Cylinder {
                center: v2(0.0, 0.0),
                radius: 0.0,
                axis: V2::zeros(),
                inside: false
            })
            .contains("radius")
        );
        assert!(
            err3(WallShape::Cylinder {
                center: V3::zeros(),
                radius: 1.0,
                axis: V3::zeros(),
                inside: false
            })
            .contains("axis")
        );
        assert_eq!(
            err(WallShape::Polygon {
                vertices: vec![v2(0.0, 0.0), v2(1.0, 0.0)],
                inside: true
            }),
            "polygon has 2 vertices; at least 3"
        );
        assert_eq!(
            err(WallShape::Polygon {
                vertices: vec![v2(0.0, 0.0), v2(1.0, 1.0), v2(2.0, 2.0)],
                inside: true
            }),
            "polygon has zero area"
        );
        for bowtie in [
            vec![v2(0.0, 0.0), v2(1.0, 1.0), v2(1.0, 0.0), v2(0.0, 1.0)],
            vec![v2(0.0, 0.0), v2(2.0, 2.0), v2(2.0, 0.0), v2(0.0, 1.0)],
        ] {
            assert_eq!(
                err(WallShape::Polygon {
                    vertices: bowtie,
                    inside: false
                }),
                "polygon edges 0 and 2 intersect; it must be simple"
            );
        }
        // A spike that goes out and comes back along itself.
        let spike = vec![
            v2(0.0, 0.0),
            v2(1.0, 0.0),
            v2(1.0, 1.0),
            v2(1.0, 2.0),
            v2(1.0, 1.5),
            v2(0.0, 1.0),
        ];
        assert!(
            err(WallShape::Polygon {
                vertices: spike,
                inside: false
            })
            .contains("intersect")
        );
        assert!(
            err(WallShape::Polygon {
                vertices: vec![v2(0.0, 0.0), v2(1.0, 0.0), v2(1.0, 0.0), v2(0.0, 1.0)],
                inside: false
            })
            .contains("coincide")
        );
        assert_eq!(
            err3(WallShape::Polygon {
                vertices: vec![V3::zeros(), v3(1.0, 0.0, 0.0), v3(0.0, 1.0, 0.0)],
                inside: false
            }),
            "a polygon exists only in 2D, not in 3D"
        );
        assert!(square(0.0, 0.0, 1.0, 1.0, true).check().is_ok());
    }

    #[test]
    fn fill_errors() {
        let tank = WallShape::BoxInside {
            min: v2(0.0, 0.0),
            max: v2(1.0, 1.0),
        };
        assert!(tank.fill(0.0, 0.1, None).unwrap_err().contains("dx"));
        assert!(tank.fill(-0.1, 0.1, None).unwrap_err().contains("dx"));
        assert!(
            tank.fill(0.1, 0.05, None)
                .unwrap_err()
                .contains("thickness")
        );
        let huge = tank.fill(1e-6, 1e-5, None).unwrap_err();
        assert!(
            huge.contains("about") && huge.contains("20000000"),
            "{huge}"
        );
        assert!(
            tank.fill(0.1, 0.2, Some((v2(1.0, 0.0), v2(0.0, 1.0))))
                .unwrap_err()
                .contains("bounds")
        );
        let floor = WallShape::Plane {
            point: v2(0.0, 0.0),
            normal: v2(0.0, 1.0),
        };
        assert_eq!(
            floor.fill(0.1, 0.3, None).unwrap_err(),
            "a plane needs bounds"
        );
        let pipe = WallShape::Cylinder {
            center: V3::zeros(),
            radius: 1.0,
            axis: v3(1.0, 0.0, 0.0),
            inside: true,
        };
        assert!(
            pipe.fill(0.1, 0.3, None)
                .unwrap_err()
                .contains("needs min and max")
        );
        let bad = WallShape::Polygon {
            vertices: vec![v2(0.0, 0.0), v2(1.0, 0.0)],
            inside: true,
        };
        assert_eq!(
            bad.fill(0.1, 0.3, None).unwrap_err(),
            "polygon has 2 vertices; at least 3"
        );
    }

    /// The lattice points `(i + 1/2) dx` of `[lo, hi)^2` where `keep` holds, as integer keys.
    fn lattice_keys(dx: f64, lo: i64, hi: i64, keep: impl Fn(&V2) -> bool) -> Vec<(i64, i64)> {
        let mut out = Vec::new();
        for i in lo..hi {
            for j in lo..hi {
                let x = v2((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
                if keep(&x) {
                    out.push((i, j));
                }
            }
        }
        out
    }

    /// The images of every fluid lattice point of `shape` in `[lo, hi)^2` in lattice keys,
    /// sorted, each once.
    fn image_keys(shape: &WallShape<2>, dx: f64, reach: f64, lo: i64, hi: i64) -> Vec<(i64, i64)> {
        let mut keys: Vec<(i64, i64)> =
            lattice_keys(dx, lo, hi, |x| shape.signed_distance(x) > 0.0)
                .into_iter()
                .flat_map(|(i, j)| {
                    let x = v2((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
                    shape.mirror_images(&x, reach)
                })
                .map(|y| {
                    let key = (
                        (y[0] / dx - 0.5).round() as i64,
                        (y[1] / dx - 0.5).round() as i64,
                    );
                    assert!((y[0] - (key.0 as f64 + 0.5) * dx).abs() < 1e-9, "{y:?}");
                    assert!((y[1] - (key.1 as f64 + 0.5) * dx).abs() < 1e-9, "{y:?}");
                    key
                })
                .collect();
        keys.sort();
        // A point of the medial axis is the image of one fluid point through each nearest face.
        keys.dedup();
        keys
    }

    #[test]
    fn mirror_images_cover_a_tanks_solid_once_corners_included() {
        let (dx, reach) = (0.05, 0.15);
        let tank = WallShape::BoxInside {
            min: v2(0.0, 0.0),
            max: v2(1.0, 1.0),
        };
        let images = image_keys(&tank, dx, reach, -3, 23);
        // The solid within `reach` of the box in each axis: the square corners too.
        let expected = lattice_keys(dx, -3, 23, |y| {
            tank.signed_distance(y) < 0.0
                && box_excess(&v2(0.0, 0.0), &v2(1.0, 1.0), y).max() < reach
        });
        assert_eq!(images.len(), expected.len());
        assert_eq!(images, expected);
    }

    #[test]
    fn mirror_images_cover_an_obstacles_convex_corners_once() {
        let (dx, reach) = (0.05, 0.15);
        let block = WallShape::BoxOutside {
            min: v2(0.0, 0.0),
            max: v2(0.5, 0.5),
        };
        let images = image_keys(&block, dx, reach, -6, 16);
        let expected = lattice_keys(dx, -6, 16, |y| {
            let d = block.signed_distance(y);
            d < 0.0 && d > -reach
        });
        assert_eq!(images, expected);
    }

    #[test]
    fn mirror_images_cover_a_polygons_solid_once_at_both_kinds_of_corner() {
        let (dx, reach) = (0.05, 0.15);
        // An L-shaped container: its reflex vertex (0.5, 0.5) is a convex corner of the solid,
        // its other vertices concave ones.
        let vertices = [
            (0.0, 0.0),
            (1.0, 0.0),
            (1.0, 0.5),
            (0.5, 0.5),
            (0.5, 1.0),
            (0.0, 1.0),
        ]
        .map(|(x, y)| v2(x, y))
        .to_vec();
        let l = WallShape::Polygon {
            vertices,
            inside: true,
        };
        let images = image_keys(&l, dx, reach, -4, 24);
        let expected = lattice_keys(dx, -4, 24, |y| {
            let d = l.signed_distance(y);
            d < 0.0 && d > -reach
        });
        assert_eq!(images, expected);
    }
}
