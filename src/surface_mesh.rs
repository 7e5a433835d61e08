//! The reconstructed interface as a surface of its own, written as VTK PolyData (`.vtp`) beside
//! the particle frames and by `reconstruct --surface`: the simulation's own smooth interface,
//! which users of other codes rebuild afterwards from the particles with a separate tool.
//!
//! In 2D the surface is the polylines of `C_rbf = C_I` ([`Reconstruction::contour`]), traced on
//! a grid of a quarter spacing, with the fit's outward normal and total curvature at every
//! vertex. In 3D no surface is extracted yet: [`SurfaceMesh::of`] gives `None`.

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

/// Polylines of the interface with the fit's normal and curvature at each vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceMesh {
    /// Vertices, `z = 0` in 2D.
    pub points: Vec<[f64; 3]>,
    /// Each polyline's vertex indices; a closed line repeats its first vertex at the end.
    pub lines: Vec<Vec<usize>>,
    /// The fit's outward unit normal at each vertex (zero where the fit has no gradient).
    pub normal: Vec<[f64; 3]>,
    /// The fit's total curvature at each vertex (`1/R` on a circle; NaN where it has none).
    pub curvature: Vec<f64>,
}

impl SurfaceMesh {
    /// The interface of a reconstruction: in 2D its `C_rbf = C_I` polylines; `None` in 3D.
    pub fn of<const D: usize>(rec: &Reconstruction<D>) -> Option<Self> {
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

    /// The interface of a particle set, reconstructed with `params`; `Ok(None)` in 3D.
    pub fn of_particles<const D: usize>(
        positions: &[Vector<D>],
        params: &ReconstructionParams,
    ) -> Result<Option<Self>, String> {
        if D != 2 {
            return Ok(None);
        }
        let rec = reconstruct(positions, params).map_err(|e| e.to_string())?;
        Ok(Self::of(&rec))
    }

    /// Writes the mesh as an ASCII VTK PolyData file, atomically.
    pub fn write_vtp(&self, path: &Path) -> io::Result<()> {
        let mut s = String::new();
        let n_lines = self.lines.len();
        let _ = writeln!(
            s,
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{n_lines}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">",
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
        s.push_str("</DataArray>\n</Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n");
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

    #[test]
    fn three_dimensional_sets_have_no_surface_yet() {
        let pts: Vec<Vector<3>> = (0..64)
            .map(|k| Vector::<3>::new((k % 4) as f64, ((k / 4) % 4) as f64, (k / 16) as f64))
            .collect();
        let mesh = SurfaceMesh::of_particles(&pts, &ReconstructionParams::new(1.0)).unwrap();
        assert!(mesh.is_none());
    }

    #[test]
    fn the_vtp_file_lists_every_vertex_and_line() {
        let mesh = SurfaceMesh {
            points: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            lines: vec![vec![0, 1, 2, 0]],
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
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
