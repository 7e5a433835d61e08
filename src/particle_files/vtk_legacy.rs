//! Legacy VTK files (`# vtk DataFile Version ...`): ASCII or BINARY, any dataset with POINTS
//! (POLYDATA, UNSTRUCTURED_GRID, STRUCTURED_GRID), and the POINT_DATA attributes SCALARS,
//! VECTORS, NORMALS, TENSORS, TEXTURE_COORDINATES and FIELD arrays.
//!
//! BINARY data is big-endian, as the format specifies and as DualSPHysics' PartVTK and
//! SPlisHSPlasH write it. Cells are skipped, in the layout before version 5 (a count and the
//! point ids, int32) or the OFFSETS and CONNECTIVITY arrays of 5.x. `long` is read as 8 bytes,
//! as VTK does on the LP64 systems that write it.

use super::bytes::{Scalar, decode};
use super::{Field, Table, Values};

struct Cursor<'a> {
    b: &'a [u8],
    pos: usize,
    binary: bool,
}

impl<'a> Cursor<'a> {
    fn skip_ws(&mut self) {
        while self.pos < self.b.len() && self.b[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    fn token(&mut self) -> Option<&'a str> {
        self.skip_ws();
        let start = self.pos;
        while self.pos < self.b.len() && !self.b[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        (self.pos > start)
            .then(|| std::str::from_utf8(&self.b[start..self.pos]).ok())
            .flatten()
    }

    fn expect(&mut self, what: &str) -> Result<&'a str, String> {
        self.token()
            .ok_or_else(|| format!("the file ends where {what} should be"))
    }

    fn number<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, String> {
        let t = self.expect(what)?;
        t.parse()
            .map_err(|_| format!("{what} = \"{t}\" is not a count"))
    }

    fn peek_is(&mut self, word: &str) -> bool {
        let save = self.pos;
        let t = self.token();
        self.pos = save;
        t.is_some_and(|t| t.eq_ignore_ascii_case(word))
    }

    fn line(&mut self) -> &'a str {
        let start = self.pos;
        while self.pos < self.b.len() && self.b[self.pos] != b'\n' {
            self.pos += 1;
        }
        let line = &self.b[start..self.pos];
        self.pos = (self.pos + 1).min(self.b.len());
        std::str::from_utf8(line)
            .unwrap_or("")
            .trim_end_matches('\r')
    }

    /// Binary data starts right after the newline that ends its keyword line: skipping more
    /// whitespace would eat data bytes that happen to be spaces or newlines.
    fn end_line(&mut self) {
        while self.pos < self.b.len() && self.b[self.pos] != b'\n' {
            self.pos += 1;
        }
        self.pos = (self.pos + 1).min(self.b.len());
    }

    /// `count` values of type `ty`, after the keyword line `what`.
    fn values(&mut self, ty: Scalar, count: usize, what: &str) -> Result<Vec<f64>, String> {
        if self.binary {
            self.end_line();
            let need = count
                .checked_mul(ty.size())
                .ok_or_else(|| format!("{what}: too many values"))?;
            let left = self.b.len() - self.pos;
            let data = decode(&self.b[self.pos..], ty, true, count).ok_or_else(|| {
                format!("{what}: truncated binary data: {need} bytes needed, {left} left")
            })?;
            self.pos += need;
            return Ok(data);
        }
        let mut out = Vec::with_capacity(count);
        for k in 0..count {
            let Some(t) = self.token() else {
                return Err(format!("{what}: the file ends after {k} of {count} values"));
            };
            out.push(
                t.parse::<f64>()
                    .map_err(|_| format!("{what}: \"{t}\" is not a number"))?,
            );
        }
        Ok(out)
    }
}

fn scalar(name: &str) -> Result<Scalar, String> {
    Ok(match name.to_ascii_lowercase().as_str() {
        "unsigned_char" => Scalar::UInt(1),
        "char" => Scalar::Int(1),
        "unsigned_short" => Scalar::UInt(2),
        "short" => Scalar::Int(2),
        "unsigned_int" => Scalar::UInt(4),
        "int" => Scalar::Int(4),
        "unsigned_long" | "vtktypeuint64" => Scalar::UInt(8),
        "long" | "vtktypeint64" | "vtkidtype" => Scalar::Int(8),
        "float" => Scalar::Float(4),
        "double" => Scalar::Float(8),
        t => return Err(format!("data type \"{t}\" is not read (numbers only)")),
    })
}

/// Where attribute data goes: the points' fields or nowhere (cell data, dataset fields).
#[derive(Clone, Copy, PartialEq)]
enum Target {
    None,
    Points(usize),
    Cells(usize),
}

/// Reads the points and the point data.
pub fn parse(bytes: &[u8]) -> Result<Table, String> {
    let mut c = Cursor {
        b: bytes,
        pos: 0,
        binary: false,
    };
    let version = c.line();
    if !version.starts_with("# vtk DataFile") {
        return Err("line 1 is not \"# vtk DataFile Version ...\"".into());
    }
    let _title = c.line();
    c.binary = match c.expect("ASCII or BINARY")? {
        m if m.eq_ignore_ascii_case("ascii") => false,
        m if m.eq_ignore_ascii_case("binary") => true,
        m => return Err(format!("line 3: \"{m}\", expected ASCII or BINARY")),
    };
    if !c.expect("DATASET")?.eq_ignore_ascii_case("dataset") {
        return Err("line 4: expected DATASET".into());
    }
    let dataset = c.expect("the dataset type")?.to_ascii_uppercase();
    if !matches!(
        dataset.as_str(),
        "POLYDATA" | "UNSTRUCTURED_GRID" | "STRUCTURED_GRID"
    ) {
        return Err(format!(
            "DATASET {dataset} has no POINTS (POLYDATA, UNSTRUCTURED_GRID and STRUCTURED_GRID are read)"
        ));
    }
    let mut coords: Option<Vec<f64>> = None;
    let mut fields: Vec<Field> = Vec::new();
    let mut target = Target::None;
    while let Some(word) = c.token() {
        let key = word.to_ascii_uppercase();
        match key.as_str() {
            "POINTS" => {
                let n: usize = c.number("the number of POINTS")?;
                let ty = scalar(c.expect("the POINTS type")?)?;
                let count = n.checked_mul(3).ok_or("too many POINTS")?;
                coords = Some(c.values(ty, count, "POINTS")?);
            }
            "VERTICES" | "LINES" | "POLYGONS" | "TRIANGLE_STRIPS" | "CELLS" => {
                let n: usize = c.number(&format!("the number of {key}"))?;
                let size: usize = c.number(&format!("the size of {key}"))?;
                if c.peek_is("OFFSETS") {
                    // Version 5.x: the first count is that of the offsets (cells + 1), the
                    // second that of the connectivity, each array with its type.
                    for (part, count) in [("OFFSETS", n), ("CONNECTIVITY", size)] {
                        let w = c.expect(part)?;
                        if !w.eq_ignore_ascii_case(part) {
                            return Err(format!("{key}: \"{w}\", expected {part}"));
                        }
                        let ty = scalar(c.expect(&format!("the {part} type"))?)?;
                        c.values(ty, count, part)?;
                    }
                } else {
                    c.values(Scalar::Int(4), size, &key)?;
                }
            }
            "CELL_TYPES" => {
                let n: usize = c.number("the number of CELL_TYPES")?;
                c.values(Scalar::Int(4), n, "CELL_TYPES")?;
            }
            "POINT_DATA" => target = Target::Points(c.number("the number of POINT_DATA")?),
            "CELL_DATA" => target = Target::Cells(c.number("the number of CELL_DATA")?),
            "METADATA" => {
                // Information keys, up to an empty line.
                c.line();
                while c.pos < c.b.len() && !c.line().trim().is_empty() {}
            }
            "FIELD" => {
                let _name = c.expect("the FIELD name")?;
                let arrays: usize = c.number("the number of FIELD arrays")?;
                for _ in 0..arrays {
                    let name = c.expect("a FIELD array name")?.to_string();
                    let comps: usize = c.number(&format!("{name}: the number of components"))?;
                    let tuples: usize = c.number(&format!("{name}: the number of tuples"))?;
                    let ty = scalar(c.expect(&format!("{name}: the data type"))?)
                        .map_err(|e| format!("FIELD array {name}: {e}"))?;
                    let count = comps.checked_mul(tuples).ok_or("too many FIELD values")?;
                    let data = c.values(ty, count, &format!("FIELD array {name}"))?;
                    if let Target::Points(n) = target {
                        if tuples != n {
                            return Err(format!(
                                "FIELD array {name}: {tuples} tuples, POINT_DATA has {n}"
                            ));
                        }
                        push(&mut fields, name, comps, data);
                    }
                }
            }
            "SCALARS"
            | "VECTORS"
            | "NORMALS"
            | "TENSORS"
            | "TENSORS6"
            | "TEXTURE_COORDINATES"
            | "COLOR_SCALARS"
            | "LOOKUP_TABLE" => {
                let n = match target {
                    Target::Points(n) | Target::Cells(n) => n,
                    Target::None => {
                        return Err(format!("{key} before POINT_DATA or CELL_DATA"));
                    }
                };
                let name = c.expect(&format!("the {key} name"))?.to_string();
                let what = format!("{key} {name}");
                let (comps, ty) = match key.as_str() {
                    "SCALARS" => {
                        let ty = scalar(c.expect(&format!("{what}: the data type"))?)?;
                        // The component count is optional and on the same line.
                        let save = c.pos;
                        let comps = match c.token() {
                            Some(t)
                                if t.parse::<usize>().is_ok()
                                    && !c.b[save..c.pos].contains(&b'\n') =>
                            {
                                t.parse().unwrap_or(1)
                            }
                            _ => {
                                c.pos = save;
                                1
                            }
                        };
                        // The table name (`default`, or SPlisHSPlasH's `id_table`) is on its
                        // own line, right before the data.
                        if c.peek_is("LOOKUP_TABLE") {
                            c.end_line();
                            c.token();
                            c.token();
                        }
                        (comps, ty)
                    }
                    "VECTORS" | "NORMALS" => {
                        (3, scalar(c.expect(&format!("{what}: the data type"))?)?)
                    }
                    "TENSORS" => (9, scalar(c.expect(&format!("{what}: the data type"))?)?),
                    "TENSORS6" => (6, scalar(c.expect(&format!("{what}: the data type"))?)?),
                    "TEXTURE_COORDINATES" => {
                        let d: usize = c.number(&format!("{what}: the dimension"))?;
                        (d, scalar(c.expect(&format!("{what}: the data type"))?)?)
                    }
                    "COLOR_SCALARS" => {
                        let k: usize = c.number(&format!("{what}: the number of values"))?;
                        (
                            k,
                            if c.binary {
                                Scalar::UInt(1)
                            } else {
                                Scalar::Float(4)
                            },
                        )
                    }
                    _ => {
                        // A lookup table of `size` RGBA entries.
                        let size: usize = c.number(&format!("{what}: the size"))?;
                        let ty = if c.binary {
                            Scalar::UInt(1)
                        } else {
                            Scalar::Float(4)
                        };
                        c.values(ty, size.saturating_mul(4), &what)?;
                        continue;
                    }
                };
                let count = n.checked_mul(comps).ok_or("too many values")?;
                let data = c.values(ty, count, &what)?;
                if matches!(target, Target::Points(_)) {
                    push(&mut fields, name, comps, data);
                }
            }
            _ => {
                return Err(format!(
                    "unknown keyword \"{word}\" at byte {}",
                    c.pos - word.len()
                ));
            }
        }
    }
    let Some(coords) = coords else {
        return Err("no POINTS section: no points".into());
    };
    let n = coords.len() / 3;
    if n == 0 {
        return Err("POINTS 0: no points".into());
    }
    if let Some(bad) = fields.iter().find(|f| match &f.values {
        Values::Numbers { components, data } => data.len() != n * components,
        Values::Text(_) => false,
    }) {
        return Err(format!(
            "POINT_DATA field {} does not have one value per point ({n} points)",
            bad.name
        ));
    }
    Ok(Table::of_points(
        coords.chunks_exact(3).map(<[f64]>::to_vec).collect(),
        fields,
    ))
}

fn push(fields: &mut Vec<Field>, name: String, components: usize, data: Vec<f64>) {
    fields.push(Field {
        name,
        values: Values::Numbers { components, data },
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary_file(points: &[f32], ids: &[u32], extra: &[u8]) -> Vec<u8> {
        let n = points.len() / 3;
        let mut b = format!(
            "# vtk DataFile Version 3.0\ntest\nBINARY\nDATASET POLYDATA\nPOINTS {n} float\n"
        )
        .into_bytes();
        for p in points {
            b.extend(p.to_be_bytes());
        }
        b.extend(
            format!("\nPOINT_DATA {n}\nSCALARS Idp unsigned_int\nLOOKUP_TABLE default\n").bytes(),
        );
        for i in ids {
            b.extend(i.to_be_bytes());
        }
        b.extend(extra);
        b
    }

    #[test]
    fn big_endian_binary_points_and_scalars() {
        // 10.0f32 starts with 0x41 0x20: a space right after the keyword line's newline.
        let pts = [10.0f32, 1.0, 0.0, 2.5, -3.0, 0.0];
        let t = parse(&binary_file(&pts, &[7, 0x0a0a0a0a], b"\n")).unwrap();
        assert_eq!(t.coords, vec![vec![10.0, 1.0, 0.0], vec![2.5, -3.0, 0.0]]);
        assert_eq!(
            t.fields[0].values,
            Values::Numbers {
                components: 1,
                data: vec![7.0, 168430090.0]
            }
        );
    }

    #[test]
    fn truncated_binary_data_is_named() {
        let mut b = binary_file(&[1.0, 2.0, 0.0, 3.0, 4.0, 0.0], &[1, 2], b"");
        b.truncate(b.len() - 3);
        let e = parse(&b).unwrap_err();
        assert!(e.contains("SCALARS Idp: truncated binary data"), "{e}");
    }

    #[test]
    fn ascii_field_arrays_and_version_5_cells() {
        let text = b"# vtk DataFile Version 5.1\nvtk output\nASCII\nDATASET POLYDATA\n\
POINTS 2 double\n0 0 0 1 0 0\nVERTICES 3 2\nOFFSETS vtktypeint64\n0 1 2\n\
CONNECTIVITY vtktypeint64\n0 1\nPOINT_DATA 2\nFIELD FieldData 2\nType 1 2 unsigned_char\n3 0\n\
Vel 3 2 float\n1 2 3 4 5 6\nVECTORS n float\n0 0 1 0 0 1\n";
        let t = parse(text).unwrap();
        let names: Vec<&str> = t.fields.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["Type", "Vel", "n"]);
        assert!(
            parse(b"# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\n")
                .unwrap_err()
                .contains("no POINTS")
        );
        assert!(
            parse(b"# vtk DataFile Version 3.0\nx\nASCII\nDATASET STRUCTURED_POINTS\n")
                .unwrap_err()
                .contains("has no POINTS")
        );
    }
}
