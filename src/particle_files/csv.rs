//! CSV with a header naming the columns: `x,y` (2D) or `x,y,z` (3D), any case, any order,
//! other columns kept as fields for `--select`.

use super::{Field, Place, Table, Values};

fn columns(header: &str) -> Vec<String> {
    header
        .split(',')
        .map(|c| c.trim().to_ascii_lowercase())
        .collect()
}

/// Whether the first non-empty line is a header naming columns `x` and `y`.
pub fn has_coordinate_header(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(4096)];
    let text = String::from_utf8_lossy(head);
    let Some(line) = text.lines().find(|l| !l.trim().is_empty()) else {
        return false;
    };
    let cols = columns(line);
    cols.iter().any(|c| c == "x") && cols.iter().any(|c| c == "y")
}

/// Reads the table; errors name the line.
pub fn parse(bytes: &[u8]) -> Result<Table, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("not UTF-8 text: {e}"))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err("empty file".into());
    };
    let cols = columns(header);
    let find = |name: &str| cols.iter().position(|c| c == name);
    let (Some(ix), Some(iy)) = (find("x"), find("y")) else {
        return Err(format!(
            "line 1: the header must name columns x and y (found: {header})"
        ));
    };
    let idx: Vec<usize> = match find("z") {
        Some(z) => vec![ix, iy, z],
        None => vec![ix, iy],
    };
    let names: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
    let others: Vec<usize> = (0..cols.len()).filter(|k| !idx.contains(k)).collect();
    let mut cells: Vec<Vec<String>> = vec![Vec::new(); others.len()];
    let mut coords = Vec::new();
    let mut places = Vec::new();
    for (n, line) in lines {
        let fields: Vec<&str> = line.split(',').map(|f| f.trim()).collect();
        let mut p = Vec::with_capacity(idx.len());
        for (&k, name) in idx.iter().zip(["x", "y", "z"]) {
            let Some(f) = fields.get(k) else {
                return Err(format!("line {}: missing column {name}", n + 1));
            };
            let v: f64 = f
                .parse()
                .map_err(|_| format!("line {}: {name} = \"{f}\" is not a number", n + 1))?;
            p.push(v);
        }
        for (c, &k) in cells.iter_mut().zip(&others) {
            c.push(fields.get(k).map_or(String::new(), |s| s.to_string()));
        }
        coords.push(p);
        places.push(Place::Line(n + 1));
    }
    let fields = others
        .iter()
        .zip(cells)
        .map(|(&k, c)| Field {
            name: names[k].clone(),
            values: Values::Text(c),
        })
        .collect();
    Ok(Table {
        dim: Some(idx.len()),
        coords,
        fields,
        places,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_other_columns_as_text_fields() {
        let t = parse(b"id,X,y,wall\n1,0.5,1.5,0\n\n2,2,3,1\n").unwrap();
        assert_eq!(t.dim, Some(2));
        assert_eq!(t.coords, vec![vec![0.5, 1.5], vec![2.0, 3.0]]);
        assert_eq!(t.places, vec![Place::Line(2), Place::Line(4)]);
        let names: Vec<&str> = t.fields.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["id", "wall"]);
        assert_eq!(
            t.fields[1].values,
            Values::Text(vec!["0".into(), "1".into()])
        );
    }

    #[test]
    fn names_the_bad_line() {
        let e = parse(b"x,y,z\n1,2,3\n1,two,3\n").unwrap_err();
        assert_eq!(e, "line 3: y = \"two\" is not a number");
        let e = parse(b"x,y,z\n1,2\n").unwrap_err();
        assert_eq!(e, "line 2: missing column z");
        assert!(
            parse(b"a,b\n1,2\n")
                .unwrap_err()
                .contains("must name columns x and y")
        );
    }
}
