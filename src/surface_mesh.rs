//! The reconstructed interface as a surface of its own, written as VTK PolyData (`.vtp`) beside
//! the particle frames and by `reconstruct --surface`: the simulation's own smooth interface,
//! which users of other codes rebuild afterwards from the particles with a separate tool.
//!
//! In 2D the surface is the polylines of `C_rbf = C_I` ([`Reconstruction::contour`]), traced on
//! a grid of a quarter spacing; in 3D its triangles by marching tetrahedra
//! ([`Reconstruction::surface`]) on a grid of half a spacing. Each vertex carries the fit's
//! outward normal and total curvature.

use crate::Vector;
use crate::interface::{Reconstruction, ReconstructionParams, reconstruct};
use crate::output::write_atomically;
use std::any::Any;
use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// Grid spacing of the traced contour, in particle spacings. The vertices lie on the fit's level
/// set up to the linear interpolation along a grid edge; a quarter spacing, as for the 2D
/// interface length of `chi = "auto"`, gives about six vertices per spacing of interface.
const GRID: f64 = 0.25;

/// The 3D grid spacing, in particle spacings: half a spacing keeps a sphere's area within 1% at
/// R/dx = 8 (`tests`) at an eighth of the samples of a quarter spacing.
const GRID_3D: f64 = 0.5;

/// Polylines of the interface with the fit's normal and curvature at each vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceMesh {
    /// Vertices, `z = 0` in 2D.
    pub points: Vec<[f64; 3]>,
    /// Each polyline's vertex indices (2D); a closed line repeats its first vertex at the end.
    pub lines: Vec<Vec<usize>>,
    /// Each triangle's vertex indices (3D), counter-clockwise seen from outside.
    pub triangles: Vec<[usize; 3]>,
    /// The fit's outward unit normal at each vertex (zero where the fit has no gradient).
    pub normal: Vec<[f64; 3]>,
    /// The fit's total curvature at each vertex (`1/R` on a circle; NaN where it has none).
    pub curvature: Vec<f64>,
}

impl SurfaceMesh {
    /// The interface of a reconstruction: its `C_rbf = C_I` polylines in 2D, triangles in 3D;
    /// `None` in other dimensions.
    pub fn of<const D: usize>(rec: &Reconstruction<D>) -> Option<Self> {
        if let Some(rec3) = (rec as &dyn Any).downcast_ref::<Reconstruction<3>>() {
            let tri = rec3.surface(GRID_3D * rec3.params.spacing);
            let mut mesh = Self {
                triangles: tri.triangles,
                ..Self::default()
            };
            for x in &tri.vertices {
                let (n, kappa) = rec3
                    .normal_and_curvature_at(x)
                    .unwrap_or((Vector::<3>::zeros(), f64::NAN));
                mesh.points.push([x[0], x[1], x[2]]);
                mesh.normal.push([n[0], n[1], n[2]]);
                mesh.curvature.push(kappa);
            }
            return Some(mesh);
        }
        let rec2 = (rec as &dyn Any).downcast_ref::<Reconstruction<2>>()?;
        let contour = rec2.contour(GRID * rec2.params.spacing);
        let mut mesh = Self::default();
        for line in &contour.polylines {
            let first = mesh.points.len();
            let mut indices: Vec<usize> = (first..first + line.points.len()).collect();
            if line.closed && !indices.is_empty() {
                indices.push(first);
            }
            for x in &line.points {
                let (n, kappa) = rec2
                    .normal_and_curvature_at(x)
                    .unwrap_or((Vector::<2>::zeros(), f64::NAN));
                mesh.points.push([x[0], x[1], 0.0]);
                mesh.normal.push([n[0], n[1], 0.0]);
                mesh.curvature.push(kappa);
            }
            mesh.lines.push(indices);
        }
        Some(mesh)
    }

    /// The interface of a particle set, reconstructed with `params`.
    pub fn of_particles<const D: usize>(
        positions: &[Vector<D>],
        params: &ReconstructionParams,
    ) -> Result<Option<Self>, String> {
        let rec = reconstruct(positions, params).map_err(|e| e.to_string())?;
        Ok(Self::of(&rec))
    }

    /// The part of the mesh whose vertices `keep` accepts: a polyline is split where it leaves
    /// the kept region, a triangle with a vertex outside it is dropped. With walls the interface
    /// is reconstructed with the fluid's images in the walls, and this cuts their half away.
    pub fn clipped(&self, keep: impl Fn(&[f64; 3]) -> bool) -> Self {
        let mut out = Self::default();
        let mut index = vec![usize::MAX; self.points.len()];
        let mut take = |k: usize, out: &mut Self| {
            if index[k] == usize::MAX {
                index[k] = out.points.len();
                out.points.push(self.points[k]);
                out.normal.push(self.normal[k]);
                out.curvature.push(self.curvature[k]);
            }
            index[k]
        };
        for line in &self.lines {
            let mut run = Vec::new();
            for &k in line {
                if keep(&self.points[k]) {
                    run.push(take(k, &mut out));
                } else if !run.is_empty() {
                    if run.len() > 1 {
                        out.lines.push(std::mem::take(&mut run));
                    }
                    run.clear();
                }
            }
            if run.len() > 1 {
                out.lines.push(run);
            }
        }
        for t in &self.triangles {
            if t.iter().all(|&k| keep(&self.points[k])) {
                let tri = [
                    take(t[0], &mut out),
                    take(t[1], &mut out),
                    take(t[2], &mut out),
                ];
                out.triangles.push(tri);
            }
        }
        out
    }

    /// Writes the mesh as an ASCII VTK PolyData file, atomically.
    pub fn write_vtp(&self, path: &Path) -> io::Result<()> {
        let mut s = String::new();
        let n_lines = self.lines.len();
        let n_polys = self.triangles.len();
        let _ = writeln!(
            s,
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{n_lines}\" NumberOfStrips=\"0\" NumberOfPolys=\"{n_polys}\">",
            self.points.len()
        );
        s.push_str("<PointData Scalars=\"curvature\" Normals=\"normal\">\n");
        s.push_str("<DataArray type=\"Float64\" Name=\"curvature\" format=\"ascii\">\n");
        for k in &self.curvature {
            let _ = writeln!(s, "{k:e}");
        }
        s.push_str("</DataArray>\n");
        s.push_str(
            "<DataArray type=\"Float64\" Name=\"normal\" NumberOfComponents=\"3\" format=\"ascii\">\n",
        );
        for n in &self.normal {
            let _ = writeln!(s, "{:e} {:e} {:e}", n[0], n[1], n[2]);
        }
        s.push_str("</DataArray>\n</PointData>\n<Points>\n");
        s.push_str("<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
        for p in &self.points {
            let _ = writeln!(s, "{:e} {:e} {:e}", p[0], p[1], p[2]);
        }
        s.push_str("</DataArray>\n</Points>\n<Lines>\n");
        s.push_str("<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
        for line in &self.lines {
            let row: Vec<String> = line.iter().map(|i| i.to_string()).collect();
            let _ = writeln!(s, "{}", row.join(" "));
        }
        s.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
        let mut end = 0;
        for line in &self.lines {
            end += line.len();
            let _ = writeln!(s, "{end}");
        }
        s.push_str("</DataArray>\n</Lines>\n<Polys>\n");
        s.push_str("<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
        for t in &self.triangles {
            let _ = writeln!(s, "{} {} {}", t[0], t[1], t[2]);
        }
        s.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
        for k in 1..=self.triangles.len() {
            let _ = writeln!(s, "{}", 3 * k);
        }
        s.push_str("</DataArray>\n</Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n");
        write_atomically(path, s.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disc(radius: f64, dx: f64) -> Vec<Vector<2>> {
        let n = (radius / dx).ceil() as i64 + 1;
        let mut pts = Vec::new();
        for i in -n..n {
            for j in -n..n {
                let p = Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
                if p.norm() < radius {
                    pts.push(p);
                }
            }
        }
        pts
    }

    /// A lattice disc's surface is one closed polyline on the fit's level set, close to the
    /// circle, with outward normals and curvature near `1/R`.
    #[test]
    fn clipping_splits_lines_and_drops_triangles_outside() {
        let mesh = SurfaceMesh {
            points: (0..5)
                .map(|k| [k as f64, if k == 2 { -1.0 } else { 1.0 }, 0.0])
                .collect(),
            lines: vec![vec![0, 1, 2, 3, 4]],
            triangles: vec![[0, 1, 3], [1, 2, 3]],
            normal: vec![[0.0, 1.0, 0.0]; 5],
            curvature: (0..5).map(|k| k as f64).collect(),
        };
        let c = mesh.clipped(|p| p[1] >= 0.0);
        assert_eq!(c.points.len(), 4);
        assert_eq!(c.lines, vec![vec![0, 1], vec![2, 3]]);
        assert_eq!(c.triangles, vec![[0, 1, 2]]);
        assert_eq!(c.curvature, vec![0.0, 1.0, 3.0, 4.0]);
    }

    #[test]
    fn a_disc_gives_one_closed_line_on_its_circle() {
        let (r, dx) = (10.0, 1.0);
        let pts = disc(r, dx);
        let params = ReconstructionParams::new(dx);
        let rec = reconstruct(&pts, &params).unwrap();
        let mesh = SurfaceMesh::of(&rec).unwrap();
        assert_eq!(mesh.lines.len(), 1);
        let line = &mesh.lines[0];
        assert_eq!(line.first(), line.last(), "closed");
        assert_eq!(line.len(), mesh.points.len() + 1);
        let mut worst_level = 0.0f64;
        for (k, p) in mesh.points.iter().enumerate() {
            let x = Vector::<2>::new(p[0], p[1]);
            worst_level = worst_level.max((rec.evaluate(&x).value - 0.5).abs());
            // The particles' edge is half a spacing out of the last row: R = 10 here.
            assert!((x.norm() - r).abs() < 0.3 * dx, "{} at {x:?}", x.norm());
            let n = Vector::<2>::new(mesh.normal[k][0], mesh.normal[k][1]);
            assert!(n.dot(&x.normalize()) > 0.99, "outward normal");
            assert!(
                (mesh.curvature[k] * r - 1.0).abs() < 0.05,
                "{}",
                mesh.curvature[k]
            );
        }
        assert!(worst_level < 0.02, "{worst_level}");
    }

    /// A lattice ball's surface: closed, on its sphere, outward, its area within 2% of
    /// `4 pi R^2` and its curvature near `2/R`.
    #[test]
    fn a_ball_gives_a_closed_surface_on_its_sphere() {
        let (r, dx) = (6.0, 1.0);
        let n = r as i64 + 1;
        let mut pts = Vec::new();
        for i in -n..n {
            for j in -n..n {
                for k in -n..n {
                    let p = Vector::<3>::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * dx;
                    if p.norm() < r {
                        pts.push(p);
                    }
                }
            }
        }
        let mesh = SurfaceMesh::of_particles(&pts, &ReconstructionParams::new(dx))
            .unwrap()
            .unwrap();
        assert!(mesh.lines.is_empty());
        let v = |i: usize| Vector::<3>::from(mesh.points[i]);
        let mut area = 0.0;
        let mut edges = std::collections::HashMap::new();
        for t in &mesh.triangles {
            let (a, b, c) = (v(t[0]), v(t[1]), v(t[2]));
            let cross = (b - a).cross(&(c - a));
            area += 0.5 * cross.norm();
            assert!(cross.dot(&(a + b + c)) >= 0.0, "outward");
            for (p, q) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                *edges.entry((p.min(q), p.max(q))).or_insert(0) += 1;
            }
        }
        assert!(edges.values().all(|&k| k == 2), "closed");
        // The volume-equivalent radius of the lattice ball; the fit's level set lies within a
        // tenth of a spacing of it, and the triangles' area is that of the sphere through
        // their vertices.
        let req = (3.0 * pts.len() as f64 / (4.0 * std::f64::consts::PI)).cbrt();
        let mean_r = mesh
            .points
            .iter()
            .map(|p| Vector::<3>::from(*p).norm())
            .sum::<f64>()
            / mesh.points.len() as f64;
        assert!((mean_r - req).abs() < 0.1 * dx, "{mean_r} against {req}");
        let exact = 4.0 * std::f64::consts::PI * mean_r * mean_r;
        assert!(
            (area / exact - 1.0).abs() < 0.01,
            "area {area} against {exact}"
        );
        for (k, p) in mesh.points.iter().enumerate() {
            let x = Vector::<3>::from(*p);
            assert!((x.norm() - req).abs() < 0.3 * dx, "{}", x.norm());
            let nrm = Vector::<3>::from(mesh.normal[k]);
            assert!(nrm.dot(&x.normalize()) > 0.95, "outward normal");
        }
        let mean = mesh.curvature.iter().sum::<f64>() / mesh.curvature.len() as f64;
        assert!(
            (mean * req / 2.0 - 1.0).abs() < 0.05,
            "mean curvature {mean}"
        );
    }

    #[test]
    fn the_vtp_file_lists_every_vertex_and_line() {
        let mesh = SurfaceMesh {
            points: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            lines: vec![vec![0, 1, 2, 0]],
            triangles: vec![[0, 1, 2]],
            normal: vec![[0.0, -1.0, 0.0]; 3],
            curvature: vec![1.0; 3],
        };
        let dir = std::env::temp_dir().join(format!("meniscus-vtp-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("s.vtp");
        mesh.write_vtp(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("NumberOfPoints=\"3\""));
        assert!(text.contains("NumberOfLines=\"1\""));
        assert!(text.contains("0 1 2 0\n"));
        assert!(text.contains("Name=\"offsets\" format=\"ascii\">\n4\n"));
        assert!(text.contains("NumberOfPolys=\"1\""));
        assert!(text.contains(
            "<Polys>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n0 1 2\n"
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
