//! Particle files of other SPH codes, read into one point set for `meniscus reconstruct`.
//!
//! [`read`] tells the format from the file's first bytes (`<?xml` or `<VTKFile`: VTK XML;
//! `# vtk DataFile`: legacy VTK; `PK\x03\x04`: a numpy `.npz` archive; a first line naming
//! columns `x` and `y`: CSV), else from its extension, and then:
//! - [`csv`]: a CSV with a header naming `x,y` (2D) or `x,y,z` (3D);
//! - [`vtk_xml`]: `.vtu` and `.vtp` (TrixiParticles.jl, meniscus' own frames, ParaView), data
//!   `ascii`, inline `binary` or `appended` (raw or base64), UInt32 or UInt64 headers, zlib;
//! - [`vtk_legacy`]: `.vtk`, ASCII or BINARY, POLYDATA or UNSTRUCTURED_GRID (DualSPHysics'
//!   PartVTK, SPlisHSPlasH);
//! - [`npz`]: PySPH's `.npz` output (versions 1 and 2) and plain `numpy.savez` of `x,y[,z]`.
//!
//! VTK and PySPH always store three coordinates: a `z` that is zero at every kept point means
//! 2D data. `--select FIELD=VALUE` ([`Select`]) keeps the points whose one-component field
//! equals the value, e.g. `wall=0` for the fluid of a meniscus frame that also holds walls.
//! Whatever the format, the points kept are checked as every front end checks its set
//! ([`check_points`]: at least 8, finite, distinct), with the points named by their CSV line or
//! their place in the file.

pub mod csv;
pub mod npz;
pub mod vtk_legacy;
pub mod vtk_xml;

use crate::Vector;
use crate::interface::options::{PointsError, check_points};
use std::fmt;
use std::path::{Path, PathBuf};
use thiserror::Error;

pub use crate::interface::options::MIN_PARTICLES;

/// The formats [`read`] knows, as the error for an unknown format lists them.
pub const ACCEPTED: &str =
    "CSV with an x,y[,z] header, VTK XML (.vtu, .vtp), legacy VTK (.vtk), PySPH or numpy .npz";

/// A file format [`read`] can read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A CSV with a header naming the columns.
    Csv,
    /// VTK XML: UnstructuredGrid (`.vtu`) or PolyData (`.vtp`).
    VtkXml,
    /// Legacy VTK (`.vtk`).
    VtkLegacy,
    /// A numpy zip archive (`.npz`), as PySPH writes.
    Npz,
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Csv => "CSV",
            Format::VtkXml => "VTK XML",
            Format::VtkLegacy => "legacy VTK",
            Format::Npz => "npz",
        })
    }
}

/// The particles kept from a file: positions with `dim` coordinates each, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct ParticleSet {
    /// 2 or 3.
    pub dim: usize,
    /// One position per particle, `dim` numbers each.
    pub points: Vec<Vec<f64>>,
    /// The format the file was read as.
    pub format: Format,
}

/// One `--select FIELD=VALUE`: keep the points whose field `field` equals `value`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Select {
    /// The point-data field (a column name for CSV).
    pub field: String,
    /// The value, compared as a number (as a name for PySPH's pseudo-field `array`).
    pub value: String,
}

impl std::str::FromStr for Select {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.split_once('=') {
            Some((f, v)) if !f.trim().is_empty() && !v.trim().is_empty() => Ok(Select {
                field: f.trim().to_string(),
                value: v.trim().to_string(),
            }),
            _ => Err(format!("\"{s}\": expected FIELD=VALUE, e.g. wall=0")),
        }
    }
}

impl fmt::Display for Select {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.field, self.value)
    }
}

/// Where a point sits in its file, for messages: a CSV line or the point's place (from 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// Line of a text file, from 1.
    Line(usize),
    /// Index of the point in the file, from 1.
    Point(usize),
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::Line(n) => write!(f, "line {n}"),
            Place::Point(n) => write!(f, "point {n}"),
        }
    }
}

fn two_places(a: Place, b: Place) -> String {
    match (a, b) {
        (Place::Line(a), Place::Line(b)) => format!("lines {a} and {b}"),
        (Place::Point(a), Place::Point(b)) => format!("points {a} and {b}"),
        _ => format!("{a} and {b}"),
    }
}

/// What is wrong with a particle file; each one line naming the file.
#[derive(Debug, Error)]
pub enum ParticleFileError {
    /// The file cannot be read at all.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Neither the first bytes nor the extension say which format this is.
    #[error("{}: cannot tell the file's format (accepted: {ACCEPTED})", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// The file is not valid in its format: bad syntax, no points, truncated or corrupt data.
    #[error("{}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong, and where.
        message: String,
    },
    /// A `--select` names a field the file does not have.
    #[error("{}: --select {field}=...: no field {field} (the file has: {})", path.display(), if available.is_empty() { "none".to_string() } else { available.join(", ") })]
    UnknownField {
        /// The file.
        path: PathBuf,
        /// The field asked for.
        field: String,
        /// The fields the file has.
        available: Vec<String>,
    },
    /// Fewer than [`MIN_PARTICLES`] points, after selection if any.
    #[error("{}: {count} particles{}: need at least {MIN_PARTICLES}", path.display(), if selection.is_empty() { String::new() } else { format!(" with --select {selection}") })]
    TooFew {
        /// The file.
        path: PathBuf,
        /// How many points were kept.
        count: usize,
        /// The selection, as given, or empty.
        selection: String,
    },
    /// A coordinate is infinite or NaN.
    #[error("{}: {place}: {axis} = {value} is not finite", path.display())]
    NotFinite {
        /// The file.
        path: PathBuf,
        /// Where.
        place: Place,
        /// `x`, `y` or `z`.
        axis: &'static str,
        /// The coordinate.
        value: f64,
    },
    /// Two kept points coincide.
    #[error("{}: {} hold the same point {point:?}: coincident particles", path.display(), two_places(*first, *second))]
    Coincident {
        /// The file.
        path: PathBuf,
        /// The first of the two.
        first: Place,
        /// The second.
        second: Place,
        /// The point.
        point: Vec<f64>,
    },
}

/// The values of one per-point field.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// Numbers, `components` per point.
    Numbers {
        /// Components per point.
        components: usize,
        /// `components * points` numbers, point after point.
        data: Vec<f64>,
    },
    /// Text cells, one per point (CSV columns, parsed only when selected on).
    Text(Vec<String>),
}

/// One per-point field of a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// Its name in the file.
    pub name: String,
    /// Its values.
    pub values: Values,
}

/// What a format reader hands back: every point of the file with its fields, before
/// selection and checks.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Coordinates, `dim` per point, or three where `dim` is `None`.
    pub coords: Vec<Vec<f64>>,
    /// The dimension, where the file says it (a CSV header); else told from `z`.
    pub dim: Option<usize>,
    /// Per-point fields.
    pub fields: Vec<Field>,
    /// Where each point sits in the file.
    pub places: Vec<Place>,
}

impl Table {
    /// A table of points numbered from 1 in file order.
    pub fn of_points(coords: Vec<Vec<f64>>, fields: Vec<Field>) -> Self {
        let places = (1..=coords.len()).map(Place::Point).collect();
        Table {
            coords,
            dim: None,
            fields,
            places,
        }
    }
}

/// Tells the format from the first bytes, else from the extension.
pub fn detect(path: &Path, bytes: &[u8]) -> Option<Format> {
    let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    let start = text
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(text.len());
    let head = &text[start..];
    if head.starts_with(b"<?xml") || head.starts_with(b"<VTKFile") {
        return Some(Format::VtkXml);
    }
    if head.starts_with(b"# vtk DataFile") {
        return Some(Format::VtkLegacy);
    }
    if bytes.starts_with(b"PK\x03\x04") {
        return Some(Format::Npz);
    }
    if csv::has_coordinate_header(head) {
        return Some(Format::Csv);
    }
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("csv") => Some(Format::Csv),
        Some("vtu") | Some("vtp") => Some(Format::VtkXml),
        Some("vtk") => Some(Format::VtkLegacy),
        Some("npz") => Some(Format::Npz),
        _ => None,
    }
}

/// Reads the particles of `path`, keeps those that match every `select`, and checks them: at
/// least [`MIN_PARTICLES`], finite, no two at one point.
pub fn read(path: &Path, select: &[Select]) -> Result<ParticleSet, ParticleFileError> {
    let bytes = std::fs::read(path).map_err(|source| ParticleFileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let format = detect(path, &bytes).ok_or_else(|| ParticleFileError::UnknownFormat {
        path: path.to_path_buf(),
    })?;
    let invalid = |message: String| ParticleFileError::Invalid {
        path: path.to_path_buf(),
        message,
    };
    // PySPH files hold several particle arrays: `--select array=NAME` picks one of them and is
    // not a point-data field.
    let (array, select): (Vec<&Select>, Vec<&Select>) = select
        .iter()
        .partition(|s| format == Format::Npz && s.field == npz::ARRAY_FIELD);
    let table = match format {
        Format::Csv => csv::parse(&bytes),
        Format::VtkXml => vtk_xml::parse(&bytes),
        Format::VtkLegacy => vtk_legacy::parse(&bytes),
        Format::Npz => npz::parse(&bytes, array.last().map(|s| s.value.as_str())),
    }
    .map_err(invalid)?;
    let selection = select
        .iter()
        .chain(&array)
        .map(|s| s.to_string())
        .collect::<Vec<_>>()
        .join(" ");
    let keep = selected(path, &table, &select)?;
    finish(path, table, &keep, format, selection)
}

/// The indices of the points that match every selection.
fn selected(
    path: &Path,
    table: &Table,
    select: &[&Select],
) -> Result<Vec<usize>, ParticleFileError> {
    let mut keep: Vec<usize> = (0..table.coords.len()).collect();
    for s in select {
        let Some(field) = table.fields.iter().find(|f| f.name == s.field) else {
            return Err(ParticleFileError::UnknownField {
                path: path.to_path_buf(),
                field: s.field.clone(),
                available: table.fields.iter().map(|f| f.name.clone()).collect(),
            });
        };
        let invalid = |message: String| ParticleFileError::Invalid {
            path: path.to_path_buf(),
            message,
        };
        let value: f64 = s
            .value
            .parse()
            .map_err(|_| invalid(format!("--select {s}: {} is not a number", s.value)))?;
        let mut matches = Vec::with_capacity(keep.len());
        for &i in &keep {
            let v = match &field.values {
                Values::Numbers {
                    components: 1,
                    data,
                } => data[i],
                Values::Numbers { components, .. } => {
                    return Err(invalid(format!(
                        "--select {s}: field {} has {components} components; --select compares one-component fields",
                        field.name
                    )));
                }
                Values::Text(cells) => cells[i].trim().parse().map_err(|_| {
                    invalid(format!(
                        "{}: {} = \"{}\" is not a number",
                        table.places[i], field.name, cells[i]
                    ))
                })?,
            };
            if v == value {
                matches.push(i);
            }
        }
        keep = matches;
    }
    Ok(keep)
}

/// The dimension of the kept points, and the checks of [`check_points`] on them, with the
/// points named by their place in the file.
fn finish(
    path: &Path,
    table: Table,
    keep: &[usize],
    format: Format,
    selection: String,
) -> Result<ParticleSet, ParticleFileError> {
    // A NaN or infinite z is not 0: such a set is 3D and check_points names the point.
    let dim = table.dim.unwrap_or_else(|| {
        if keep
            .iter()
            .all(|&i| table.coords[i].get(2).is_none_or(|z| *z == 0.0))
        {
            2
        } else {
            3
        }
    });
    let points: Vec<Vec<f64>> = keep
        .iter()
        .map(|&i| table.coords[i].iter().take(dim).copied().collect())
        .collect();
    let checked = match dim {
        2 => check_points(&vectors::<2>(&points)),
        _ => check_points(&vectors::<3>(&points)),
    };
    let place = |k: usize| table.places[keep[k]];
    checked.map_err(|e| match e {
        PointsError::TooFew { got } => ParticleFileError::TooFew {
            path: path.to_path_buf(),
            count: got,
            selection,
        },
        PointsError::NotFinite { index, point } => {
            let (axis, value) = ["x", "y", "z"]
                .into_iter()
                .zip(point)
                .find(|(_, v)| !v.is_finite())
                .unwrap_or(("x", f64::NAN));
            ParticleFileError::NotFinite {
                path: path.to_path_buf(),
                place: place(index),
                axis,
                value,
            }
        }
        PointsError::Coincident {
            first,
            second,
            point,
        } => ParticleFileError::Coincident {
            path: path.to_path_buf(),
            first: place(first),
            second: place(second),
            point,
        },
    })?;
    Ok(ParticleSet {
        dim,
        points,
        format,
    })
}

fn vectors<const D: usize>(points: &[Vec<f64>]) -> Vec<Vector<D>> {
    points
        .iter()
        .map(|p| Vector::<D>::from_column_slice(p))
        .collect()
}

/// Numbers from little- or big-endian bytes of a numeric type named by its size and kind.
pub(crate) mod bytes {
    /// A numeric element type as the formats name them.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Scalar {
        /// Signed integer of this many bytes.
        Int(usize),
        /// Unsigned integer of this many bytes.
        UInt(usize),
        /// IEEE float of this many bytes (4 or 8).
        Float(usize),
    }

    impl Scalar {
        /// Bytes per element.
        pub fn size(self) -> usize {
            match self {
                Scalar::Int(n) | Scalar::UInt(n) | Scalar::Float(n) => n,
            }
        }
    }

    /// Decodes `count` elements; `None` when `data` is shorter than that.
    pub fn decode(data: &[u8], ty: Scalar, big_endian: bool, count: usize) -> Option<Vec<f64>> {
        let size = ty.size();
        let need = count.checked_mul(size)?;
        let data = data.get(..need)?;
        Some(
            data.chunks_exact(size)
                .map(|c| {
                    let mut b = [0u8; 8];
                    if big_endian {
                        for (k, &x) in c.iter().rev().enumerate() {
                            b[k] = x;
                        }
                    } else {
                        b[..size].copy_from_slice(c);
                    }
                    let u = u64::from_le_bytes(b);
                    match ty {
                        Scalar::Float(4) => f32::from_bits(u as u32) as f64,
                        Scalar::Float(_) => f64::from_bits(u),
                        Scalar::UInt(_) => u as f64,
                        Scalar::Int(n) => {
                            // Sign-extend from n bytes.
                            let shift = 64 - 8 * n as u32;
                            ((u << shift) as i64 >> shift) as f64
                        }
                    }
                })
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::bytes::{Scalar, decode};
    use super::*;

    #[test]
    fn decodes_both_byte_orders_and_signs() {
        let le = [0xfe, 0xff, 0x01, 0x00];
        assert_eq!(decode(&le, Scalar::Int(2), false, 2), Some(vec![-2.0, 1.0]));
        assert_eq!(
            decode(&le, Scalar::UInt(2), true, 2),
            Some(vec![65279.0, 256.0])
        );
        let f = 1.5f32.to_be_bytes();
        assert_eq!(decode(&f, Scalar::Float(4), true, 1), Some(vec![1.5]));
        assert_eq!(decode(&f, Scalar::Float(4), true, 2), None);
    }

    #[test]
    fn tells_formats_by_content_before_extension() {
        let p = Path::new("a.dat");
        assert_eq!(detect(p, b"<?xml version"), Some(Format::VtkXml));
        assert_eq!(detect(p, b"  <VTKFile type"), Some(Format::VtkXml));
        assert_eq!(
            detect(p, b"# vtk DataFile Version 3.0"),
            Some(Format::VtkLegacy)
        );
        assert_eq!(detect(p, b"PK\x03\x04...."), Some(Format::Npz));
        assert_eq!(detect(p, b"id,X,y\n1,2,3"), Some(Format::Csv));
        assert_eq!(detect(p, b"hello"), None);
        assert_eq!(detect(Path::new("a.vtp"), b"hello"), Some(Format::VtkXml));
    }

    #[test]
    fn parses_selections() {
        let s: Select = "wall = 0".parse().unwrap();
        assert_eq!((s.field.as_str(), s.value.as_str()), ("wall", "0"));
        assert!("wall".parse::<Select>().is_err());
        assert!("=1".parse::<Select>().is_err());
    }
}
