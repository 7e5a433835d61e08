//! Output files: VTK `.vtu` frames with a `.pvd` series (ParaView), and CSV time series.

use crate::Vector;
use crate::particles::Particles;
use crate::walls::Walls;
use std::fmt::Write as _;
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Writes one frame of particles as a VTK unstructured grid of vertices (ASCII, so that it is
/// readable and diffable; ParaView reads it directly). Only the listed `fields` are written.
///
/// With `walls`, their boundary particles follow the fluid's, and a field `wall` (1 on a boundary
/// particle, 0 on the fluid) tells them apart; a boundary particle shows its pressure, zero
/// velocity, the reference density and, as `id`, numbers after the fluid's.
pub fn write_vtu<const D: usize>(
    path: &Path,
    p: &Particles<D>,
    fields: &[String],
    walls: Option<&Walls<D>>,
) -> io::Result<()> {
    let n_fluid = p.len();
    let n_wall = walls.map_or(0, |w| w.len());
    let n = n_fluid + n_wall;
    let zero = Vector::<D>::zeros();
    let wall_pressure: &[f64] = walls.map_or(&[], |w| &w.pressure);
    let mut s = String::with_capacity(n * 200);
    let has = |f: &str| fields.iter().any(|x| x == f);
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    s.push_str(
        "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
    );
    for x in p.pos.iter().chain(walls.map_or(&[][..], |w| &w.pos)) {
        push_vec3(&mut s, x);
    }
    s.push_str("</DataArray>\n</Points>\n<PointData>\n");
    // A fluid field followed by the boundary particles' zeros.
    let vector = |s: &mut String, name: &str, v: &[Vector<D>]| {
        let _ = writeln!(
            s,
            "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
        );
        for x in v.iter().chain(std::iter::repeat_n(&zero, n_wall)) {
            push_vec3(s, x);
        }
        s.push_str("</DataArray>\n");
    };
    let scalar = |s: &mut String, name: &str, ty: &str, v: &mut dyn Iterator<Item = String>| {
        let _ = writeln!(
            s,
            "<DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">"
        );
        for x in v {
            s.push_str(&x);
            s.push('\n');
        }
        s.push_str("</DataArray>\n");
    };
    let floats = |fluid: &[f64], wall: &mut dyn Iterator<Item = f64>| -> Vec<String> {
        fluid
            .iter()
            .copied()
            .chain(wall)
            .map(|v| format!("{v:e}"))
            .collect()
    };
    if has("velocity") {
        vector(&mut s, "velocity", &p.vel);
    }
    if has("pressure") {
        let v = floats(&p.pressure, &mut wall_pressure.iter().copied());
        scalar(&mut s, "pressure", "Float64", &mut v.into_iter());
    }
    if has("density") {
        let v = floats(&p.density, &mut std::iter::repeat_n(p.rho0, n_wall));
        scalar(&mut s, "density", "Float64", &mut v.into_iter());
    }
    if has("free_surface") {
        scalar(
            &mut s,
            "free_surface",
            "UInt8",
            &mut p
                .free_surface
                .iter()
                .map(|&b| (b as u8).to_string())
                .chain(std::iter::repeat_n("0".to_string(), n_wall)),
        );
    }
    if has("curvature") {
        let v = floats(&p.curvature, &mut std::iter::repeat_n(0.0, n_wall));
        scalar(&mut s, "curvature", "Float64", &mut v.into_iter());
    }
    if has("normal") {
        vector(&mut s, "normal", &p.normal);
    }
    if has("surface_accel") {
        vector(&mut s, "surface_accel", &p.surface_accel);
    }
    if has("id") {
        scalar(
            &mut s,
            "id",
            "UInt32",
            &mut p
                .id
                .iter()
                .map(|v| v.to_string())
                .chain((n_fluid..n).map(|v| v.to_string())),
        );
    }
    if n_wall > 0 {
        scalar(
            &mut s,
            "wall",
            "UInt8",
            &mut std::iter::repeat_n("0".to_string(), n_fluid)
                .chain(std::iter::repeat_n("1".to_string(), n_wall)),
        );
    }
    s.push_str("</PointData>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = writeln!(s, "{i}");
    }
    s.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = writeln!(s, "{}", i + 1);
    }
    s.push_str("</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for _ in 0..n {
        s.push_str("1\n");
    }
    s.push_str("</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    write_atomically(path, s.as_bytes())
}

fn push_vec3<const D: usize>(s: &mut String, x: &Vector<D>) {
    for a in 0..3 {
        let v = if a < D { x[a] } else { 0.0 };
        let _ = write!(s, "{v:e}");
        s.push(if a == 2 { '\n' } else { ' ' });
    }
}

/// Writes to a temporary file and renames it, so that a reader never sees half a file and a
/// crash never leaves one.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let tmp = path.with_extension("tmp");
    {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
    }
    fs::rename(&tmp, path)
}

/// A `.pvd` collection of frames, rewritten after every frame so that it is always valid.
#[derive(Debug)]
pub struct FrameSeries {
    dir: PathBuf,
    name: String,
    ext: &'static str,
    frames: Vec<(f64, String)>,
}

impl FrameSeries {
    /// A series `dir/name.pvd` of frames `dir/name_NNNNN.vtu`.
    pub fn new(dir: &Path, name: &str) -> Self {
        Self::of_files(dir, name, "vtu")
    }

    /// A series `dir/name.pvd` of files `dir/name_NNNNN.ext`, written by the caller
    /// ([`FrameSeries::write_with`]).
    pub fn of_files(dir: &Path, name: &str, ext: &'static str) -> Self {
        Self {
            dir: dir.to_path_buf(),
            name: name.to_string(),
            ext,
            frames: Vec::new(),
        }
    }

    /// Writes the frame at time `t` and updates the series file.
    pub fn write<const D: usize>(
        &mut self,
        t: f64,
        p: &Particles<D>,
        fields: &[String],
        walls: Option<&Walls<D>>,
    ) -> io::Result<()> {
        let index = self.frames.len();
        self.write_with(index, t, |path| write_vtu(path, p, fields, walls))
    }

    /// Writes file number `index` at time `t` with `write` and adds it to the series. The
    /// number is the caller's, so that a series that skips frames (a surface series where a
    /// frame has no interface) keeps the numbers of the particle frames it belongs to.
    pub fn write_with(
        &mut self,
        index: usize,
        t: f64,
        write: impl FnOnce(&Path) -> io::Result<()>,
    ) -> io::Result<()> {
        let file = self.file_name(index);
        write(&self.dir.join(&file))?;
        self.frames.push((t, file));
        self.write_pvd()
    }

    fn file_name(&self, index: usize) -> String {
        format!("{}_{index:05}.{}", self.name, self.ext)
    }

    fn write_pvd(&self) -> io::Result<()> {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
        );
        for (t, f) in &self.frames {
            let _ = writeln!(s, "<DataSet timestep=\"{t:e}\" part=\"0\" file=\"{f}\"/>");
        }
        s.push_str("</Collection>\n</VTKFile>\n");
        write_atomically(&self.pvd_path(), s.as_bytes())
    }

    /// A series continued from `frames` (time and file name) written earlier in `dir`, as at a
    /// checkpoint: the `.pvd` is rewritten to them, and the frame files numbered after them,
    /// written after the checkpoint by a run that then stopped, are removed.
    pub fn resume(dir: &Path, name: &str, frames: Vec<(f64, String)>) -> io::Result<Self> {
        let next = frames.len();
        Self::resume_files(dir, name, "vtu", frames, next)
    }

    /// [`FrameSeries::resume`] for a series of `ext` files whose numbers go on from `next`.
    pub fn resume_files(
        dir: &Path,
        name: &str,
        ext: &'static str,
        frames: Vec<(f64, String)>,
        next: usize,
    ) -> io::Result<Self> {
        let series = Self {
            dir: dir.to_path_buf(),
            name: name.to_string(),
            ext,
            frames,
        };
        for k in next.. {
            let stale = dir.join(series.file_name(k));
            if !stale.exists() {
                break;
            }
            fs::remove_file(stale)?;
        }
        series.write_pvd()?;
        Ok(series)
    }

    /// The frames written so far: time and file name.
    pub fn frames(&self) -> &[(f64, String)] {
        &self.frames
    }

    /// Path of the `.pvd` file.
    pub fn pvd_path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.name))
    }

    /// Number of frames written.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// True when no frame has been written.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }
}

/// One CSV cell. Counts are written as plain integers, so that pandas and polars read them as
/// integers; floats in the shortest form that reads back to the same `f64`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cell {
    /// A count or an index.
    Int(u64),
    /// A measured quantity.
    Float(f64),
}

impl From<usize> for Cell {
    fn from(v: usize) -> Self {
        Self::Int(v as u64)
    }
}

impl From<f64> for Cell {
    fn from(v: f64) -> Self {
        Self::Float(v)
    }
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Int(v) => write!(f, "{v}"),
            Self::Float(v) => write!(f, "{v:e}"),
        }
    }
}

/// A CSV file written row by row and flushed, so that a run that stops keeps its rows.
pub struct CsvWriter {
    out: io::BufWriter<fs::File>,
}

impl CsvWriter {
    /// Creates `path` with the given header.
    pub fn create(path: &Path, header: &[&str]) -> io::Result<Self> {
        let mut out = io::BufWriter::new(fs::File::create(path)?);
        writeln!(out, "{}", header.join(","))?;
        Ok(Self { out })
    }

    /// Opens `path`, cut to its first `len` bytes, to append rows after them (a resumed run's
    /// diagnostics, after the rows up to its checkpoint).
    pub fn resume(path: &Path, len: u64) -> io::Result<Self> {
        let f = fs::OpenOptions::new().write(true).open(path)?;
        let have = f.metadata()?.len();
        if have < len {
            return Err(io::Error::new(
                io::ErrorKind::UnexpectedEof,
                format!(
                    "{}: {have} bytes, shorter than the {len} at the checkpoint",
                    path.display()
                ),
            ));
        }
        f.set_len(len)?;
        let mut out = io::BufWriter::new(f);
        io::Seek::seek(&mut out, io::SeekFrom::End(0))?;
        Ok(Self { out })
    }

    /// Flushes and syncs the rows to disk and returns the file's length in bytes.
    pub fn sync(&mut self) -> io::Result<u64> {
        self.out.flush()?;
        let f = self.out.get_ref();
        f.sync_data()?;
        f.metadata().map(|m| m.len())
    }

    /// Appends a row.
    pub fn row(&mut self, values: &[Cell]) -> io::Result<()> {
        let line: Vec<String> = values.iter().map(Cell::to_string).collect();
        writeln!(self.out, "{}", line.join(","))
    }

    /// Flushes to disk.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}

/// Writes a table of rows under a header.
pub fn write_csv(path: &Path, header: &[&str], rows: &[Vec<Cell>]) -> io::Result<()> {
    let mut w = CsvWriter::create(path, header)?;
    for r in rows {
        w.row(r)?;
    }
    w.flush()
}
