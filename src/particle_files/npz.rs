//! numpy `.npz` archives: PySPH's output files, and plain `numpy.savez` of numeric arrays.
//!
//! PySPH (`pysph/solver/output.py`, `NumpyOutput`) writes `numpy.savez(fname, version=2,
//! particles=..., solver_data=...)`: `particles` is a dict {array name: {..., 'arrays':
//! {property: ndarray}}} that numpy stores as a pickled 0-d object array. The older version
//! 1 stores `arrays` = {array name: {property: ndarray}}. Reading either takes a pickle
//! reader, so neither npyz nor ndarray-npy (numeric arrays only) is used: the archive is read
//! with `zip`, the `.npy` headers and the pickles here. The pickle reader knows the opcodes
//! of protocols 2 to 5 and builds plain values, numpy arrays and dtypes only; it runs no code.
//!
//! Without `particles` or `arrays`, every 1-D numeric member `PREFIX/NAME` (or `NAME`) is
//! property `NAME` of particle array `PREFIX` (`particles/P/arrays/NAME` is array `P`).
//!
//! The particle array is the one `--select array=NAME` names, else the only one, else
//! `fluid`; its one-value-per-particle properties are its fields. 2D PySPH runs store z = 0.

use super::bytes::{Scalar, decode};
use super::{Field, Table, Values};
use std::collections::HashMap;
use std::io::Read as _;

/// The pseudo-field of `--select` that names the particle array of a PySPH file.
pub const ARRAY_FIELD: &str = "array";

/// One particle array: its name and its numeric properties.
type ParticleArray = (String, Vec<(String, Vec<f64>)>);

/// Reads the particle array `array` (or the only one, or `fluid`).
pub fn parse(bytes: &[u8], array: Option<&str>) -> Result<Table, String> {
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes))
        .map_err(|e| format!("not a readable zip archive: {e}"))?;
    let names: Vec<String> = zip
        .file_names()
        .map(|n| n.map(|n| n.into_owned()))
        .collect::<Result<_, _>>()
        .map_err(|e| format!("corrupt zip directory: {e}"))?;
    let mut member = |name: &str| -> Result<Vec<u8>, String> {
        let mut f = zip
            .by_name(name)
            .map_err(|e| format!("member {name}: {e}"))?;
        let mut out = Vec::new();
        f.read_to_end(&mut out)
            .map_err(|e| format!("member {name}: corrupt data: {e}"))?;
        Ok(out)
    };
    let has = |key: &str| names.iter().any(|n| n == &format!("{key}.npy"));
    let arrays: Vec<ParticleArray> = if has("particles") {
        let data = member("particles.npy")?;
        pysph(&data, "particles.npy", 2)?
    } else if has("arrays") {
        let data = member("arrays.npy")?;
        pysph(&data, "arrays.npy", 1)?
    } else {
        let mut groups: Vec<ParticleArray> = Vec::new();
        for name in &names {
            let Some(key) = name.strip_suffix(".npy") else {
                continue;
            };
            let data = member(name)?;
            let npy = Npy::parse(&data).map_err(|e| format!("member {name}: {e}"))?;
            let Ok(values) = npy.numbers() else {
                continue;
            };
            if npy.shape.len() != 1 {
                continue;
            }
            let (prefix, prop) = key.rsplit_once('/').unwrap_or(("", key));
            let group = prefix
                .strip_prefix("particles/")
                .and_then(|p| p.strip_suffix("/arrays"))
                .unwrap_or(prefix);
            match groups.iter_mut().find(|g| g.0 == group) {
                Some(g) => g.1.push((prop.to_string(), values)),
                None => groups.push((group.to_string(), vec![(prop.to_string(), values)])),
            }
        }
        groups.retain(|g| g.1.iter().any(|p| p.0 == "x"));
        groups
    };
    let list = || {
        arrays
            .iter()
            .map(|a| if a.0.is_empty() { "\"\"" } else { a.0.as_str() })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let chosen = match array {
        Some(want) => arrays.iter().find(|a| a.0 == want).ok_or_else(|| {
            format!(
                "--select {ARRAY_FIELD}={want}: no particle array {want} (the file has: {})",
                list()
            )
        })?,
        None => match arrays.as_slice() {
            [] => return Err("no particle arrays with x and y: no points".into()),
            [one] => one,
            _ => arrays.iter().find(|a| a.0 == "fluid").ok_or_else(|| {
                format!(
                    "{} particle arrays ({}): choose one with --select {ARRAY_FIELD}=NAME",
                    arrays.len(),
                    list()
                )
            })?,
        },
    };
    table(chosen)
}

fn table((name, props): &ParticleArray) -> Result<Table, String> {
    let get = |k: &str| props.iter().find(|p| p.0 == k).map(|p| &p.1);
    let (Some(x), Some(y)) = (get("x"), get("y")) else {
        let have: Vec<&str> = props.iter().map(|p| p.0.as_str()).collect();
        return Err(format!(
            "particle array {name} has no x and y (it has: {})",
            have.join(", ")
        ));
    };
    let n = x.len();
    if n == 0 {
        return Err(format!("particle array {name} has no particles: no points"));
    }
    let zeros = vec![0.0; n];
    let z = get("z").unwrap_or(&zeros);
    if y.len() != n || z.len() != n {
        return Err(format!(
            "particle array {name}: x, y and z differ in length ({n}, {}, {})",
            y.len(),
            z.len()
        ));
    }
    let coords = (0..n).map(|i| vec![x[i], y[i], z[i]]).collect();
    let fields = props
        .iter()
        .filter(|p| p.1.len() == n)
        .map(|p| Field {
            name: p.0.clone(),
            values: Values::Numbers {
                components: 1,
                data: p.1.clone(),
            },
        })
        .collect();
    Ok(Table::of_points(coords, fields))
}

/// The particle arrays of PySPH's pickled `particles` (version 2) or `arrays` (version 1).
fn pysph(data: &[u8], member: &str, version: u32) -> Result<Vec<ParticleArray>, String> {
    let npy = Npy::parse(data).map_err(|e| format!("member {member}: {e}"))?;
    let p = Pickle::load(npy.data).map_err(|e| format!("member {member}: pickle: {e}"))?;
    let bad = |what: &str| format!("member {member}: {what} (not PySPH's layout)");
    // A 0-d object array holding one dict.
    let root = match p.get(p.root) {
        Obj::Array(a) => match &a.data {
            ArrayData::Objects(o) if o.len() == 1 => o[0],
            _ => return Err(bad("not a 0-d object array")),
        },
        _ => p.root,
    };
    let Obj::Dict(entries) = p.get(root) else {
        return Err(bad("not a dict"));
    };
    let mut out = Vec::new();
    for &(k, v) in entries {
        let name = p
            .text(k)
            .ok_or_else(|| bad("a particle array name is not text"))?;
        let props = if version == 2 {
            p.lookup(v, "arrays")
                .ok_or_else(|| bad(&format!("particle array {name} has no 'arrays'")))?
        } else {
            v
        };
        let Obj::Dict(pe) = p.get(props) else {
            return Err(bad(&format!("the properties of {name} are not a dict")));
        };
        let mut list = Vec::new();
        for &(pk, pv) in pe {
            let (Some(prop), Obj::Array(a)) = (p.text(pk), p.get(pv)) else {
                continue;
            };
            if a.shape.len() != 1 {
                continue;
            }
            if let ArrayData::Bytes(raw) = &a.data {
                let (ty, big) =
                    dtype(&a.descr).map_err(|e| format!("member {member}: {prop}: {e}"))?;
                let values = decode(raw, ty, big, a.shape[0]).ok_or_else(|| {
                    format!("member {member}: property {prop} of {name}: truncated data")
                })?;
                list.push((prop, values));
            }
        }
        out.push((name, list));
    }
    Ok(out)
}

/// The element type and byte order of a numeric dtype string such as `<f8` or `|u1`.
fn dtype(descr: &str) -> Result<(Scalar, bool), String> {
    let (order, rest) = match descr.chars().next() {
        Some(c @ ('<' | '>' | '|' | '=')) => (c, &descr[1..]),
        _ => ('=', descr),
    };
    let kind = rest.chars().next().unwrap_or(' ');
    let size: usize = rest.get(1..).and_then(|s| s.parse().ok()).unwrap_or(0);
    let ty = match (kind, size) {
        ('f', 4 | 8) => Scalar::Float(size),
        ('i', 1 | 2 | 4 | 8) => Scalar::Int(size),
        ('u' | 'b', 1 | 2 | 4 | 8) => Scalar::UInt(size),
        _ => return Err(format!("dtype {descr} is not read (numbers only)")),
    };
    Ok((ty, order == '>'))
}

/// A `.npy` member: header and data.
struct Npy<'a> {
    descr: String,
    fortran: bool,
    shape: Vec<usize>,
    data: &'a [u8],
}

impl<'a> Npy<'a> {
    fn parse(b: &'a [u8]) -> Result<Self, String> {
        if !b.starts_with(b"\x93NUMPY") || b.len() < 10 {
            return Err("not a .npy array".into());
        }
        let (len, start) = match b[6] {
            1 => (u16::from_le_bytes([b[8], b[9]]) as usize, 10),
            2 | 3 if b.len() >= 12 => (u32::from_le_bytes([b[8], b[9], b[10], b[11]]) as usize, 12),
            v => return Err(format!(".npy version {v} is not read")),
        };
        let header = b.get(start..start + len).ok_or("truncated .npy header")?;
        let header = String::from_utf8_lossy(header);
        let value = |key: &str| -> Option<&str> {
            let at = header.find(&format!("'{key}'"))? + key.len() + 2;
            Some(header[at..].trim_start().strip_prefix(':')?.trim_start())
        };
        let descr = value("descr")
            .and_then(|v| {
                let q = v.chars().next().filter(|c| *c == '\'' || *c == '"')?;
                let v = &v[1..];
                Some(v[..v.find(q)?].to_string())
            })
            .ok_or("a structured or missing dtype in the .npy header is not read")?;
        let fortran = value("fortran_order").is_some_and(|v| v.starts_with("True"));
        let shape = value("shape")
            .and_then(|v| {
                let inner = v.strip_prefix('(')?;
                let inner = &inner[..inner.find(')')?];
                inner
                    .split(',')
                    .map(str::trim)
                    .filter(|s| !s.is_empty())
                    .map(|s| s.trim_end_matches('L').parse().ok())
                    .collect::<Option<Vec<usize>>>()
            })
            .ok_or("no shape in the .npy header")?;
        Ok(Npy {
            descr,
            fortran,
            shape,
            data: &b[start + len..],
        })
    }

    fn numbers(&self) -> Result<Vec<f64>, String> {
        let (ty, big) = dtype(&self.descr)?;
        if self.fortran && self.shape.len() > 1 {
            return Err("Fortran-ordered arrays are not read".into());
        }
        let count = self.shape.iter().product();
        decode(self.data, ty, big, count).ok_or_else(|| "truncated array data".into())
    }
}

/// A value built by the pickle reader; children are indices into [`Pickle::objs`], so that
/// memoized objects mutated later (dicts filled, dtypes built) stay one object.
#[derive(Debug, Clone)]
enum Obj {
    None,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
    Bytes(Vec<u8>),
    List(Vec<usize>),
    Dict(Vec<(usize, usize)>),
    Global(String, String),
    /// A callable applied to arguments, other than those below.
    Opaque,
    /// `numpy.core.multiarray._reconstruct(...)`, waiting for its state.
    PendingArray,
    /// `numpy.dtype(descr, ...)` with its byte order from the state.
    Dtype(String, char),
    Array(NdArray),
}

#[derive(Debug, Clone)]
struct NdArray {
    descr: String,
    shape: Vec<usize>,
    data: ArrayData,
}

#[derive(Debug, Clone)]
enum ArrayData {
    Bytes(Vec<u8>),
    Objects(Vec<usize>),
}

#[derive(Clone, Copy)]
enum Slot {
    Mark,
    Obj(usize),
}

struct Pickle {
    objs: Vec<Obj>,
    root: usize,
}

impl Pickle {
    fn get(&self, i: usize) -> &Obj {
        &self.objs[i]
    }

    fn text(&self, i: usize) -> Option<String> {
        match self.get(i) {
            Obj::Str(s) => Some(s.clone()),
            // Python 2 pickles hold byte strings.
            Obj::Bytes(b) => String::from_utf8(b.clone()).ok(),
            _ => None,
        }
    }

    fn number(&self, i: usize) -> Option<f64> {
        match self.get(i) {
            Obj::Bool(b) => Some(f64::from(u8::from(*b))),
            Obj::Int(v) => Some(*v as f64),
            Obj::Float(v) => Some(*v),
            _ => None,
        }
    }

    fn lookup(&self, dict: usize, key: &str) -> Option<usize> {
        match self.get(dict) {
            Obj::Dict(e) => e
                .iter()
                .find(|(k, _)| self.text(*k).as_deref() == Some(key))
                .map(|e| e.1),
            _ => None,
        }
    }

    fn load(b: &[u8]) -> Result<Pickle, String> {
        let mut p = Pickle {
            objs: Vec::new(),
            root: 0,
        };
        let mut stack: Vec<Slot> = Vec::new();
        let mut memo: HashMap<u64, usize> = HashMap::new();
        let mut pos = 0usize;
        let take = |pos: &mut usize, n: usize| -> Result<&[u8], String> {
            let s = pos
                .checked_add(n)
                .and_then(|end| b.get(*pos..end))
                .ok_or("truncated")?;
            *pos += n;
            Ok(s)
        };
        let uint = |s: &[u8]| s.iter().rev().fold(0u64, |a, &x| (a << 8) | x as u64);
        macro_rules! push {
            ($o:expr) => {{
                p.objs.push($o);
                stack.push(Slot::Obj(p.objs.len() - 1));
            }};
        }
        macro_rules! pop {
            () => {
                match stack.pop() {
                    Some(Slot::Obj(i)) => i,
                    _ => return Err("stack underflow".into()),
                }
            };
        }
        let pop_mark = |stack: &mut Vec<Slot>| -> Result<Vec<usize>, String> {
            let at = stack
                .iter()
                .rposition(|s| matches!(s, Slot::Mark))
                .ok_or("no MARK")?;
            let items = stack
                .drain(at..)
                .skip(1)
                .map(|s| match s {
                    Slot::Obj(i) => i,
                    Slot::Mark => 0,
                })
                .collect();
            Ok(items)
        };
        loop {
            let op = take(&mut pos, 1)?[0];
            match op {
                0x80 => {
                    take(&mut pos, 1)?;
                }
                0x95 => {
                    take(&mut pos, 8)?;
                }
                b'.' => {
                    p.root = pop!();
                    return Ok(p);
                }
                b'(' => stack.push(Slot::Mark),
                b'0' => {
                    stack.pop();
                }
                b'1' => {
                    pop_mark(&mut stack)?;
                }
                b'2' => {
                    let top = *stack.last().ok_or("stack underflow")?;
                    stack.push(top);
                }
                b'N' => push!(Obj::None),
                0x88 => push!(Obj::Bool(true)),
                0x89 => push!(Obj::Bool(false)),
                b'J' => {
                    let v = i32::from_le_bytes(take(&mut pos, 4)?.try_into().map_err(|_| "int")?);
                    push!(Obj::Int(v as i64))
                }
                b'K' => push!(Obj::Int(take(&mut pos, 1)?[0] as i64)),
                b'M' => push!(Obj::Int(uint(take(&mut pos, 2)?) as i64)),
                0x8a | 0x8b => {
                    let n = if op == 0x8a {
                        take(&mut pos, 1)?[0] as usize
                    } else {
                        uint(take(&mut pos, 4)?) as usize
                    };
                    let s = take(&mut pos, n)?;
                    let v = if n == 0 {
                        0
                    } else if n <= 8 {
                        let shift = 64 - 8 * n as u32;
                        ((uint(s) << shift) as i64) >> shift
                    } else {
                        i64::MAX
                    };
                    push!(Obj::Int(v))
                }
                b'G' => {
                    let v = f64::from_be_bytes(take(&mut pos, 8)?.try_into().map_err(|_| "float")?);
                    push!(Obj::Float(v))
                }
                b'X' | 0x8c | 0x8d => {
                    let w = match op {
                        b'X' => 4,
                        0x8c => 1,
                        _ => 8,
                    };
                    let n = uint(take(&mut pos, w)?) as usize;
                    let s = String::from_utf8_lossy(take(&mut pos, n)?).into_owned();
                    push!(Obj::Str(s))
                }
                b'C' | b'B' | 0x8e | b'U' | b'T' | 0x96 => {
                    let w = match op {
                        b'C' | b'U' => 1,
                        b'B' | b'T' => 4,
                        _ => 8,
                    };
                    let n = uint(take(&mut pos, w)?) as usize;
                    push!(Obj::Bytes(take(&mut pos, n)?.to_vec()))
                }
                b']' | b')' | 0x8f => push!(Obj::List(Vec::new())),
                b'}' => push!(Obj::Dict(Vec::new())),
                b'l' | b't' | 0x91 => {
                    let items = pop_mark(&mut stack)?;
                    push!(Obj::List(items))
                }
                b'd' => {
                    let items = pop_mark(&mut stack)?;
                    let pairs = items.chunks_exact(2).map(|c| (c[0], c[1])).collect();
                    push!(Obj::Dict(pairs))
                }
                0x85..=0x87 => {
                    let n = (op - 0x84) as usize;
                    let mut items = Vec::with_capacity(n);
                    for _ in 0..n {
                        items.push(pop!());
                    }
                    items.reverse();
                    push!(Obj::List(items))
                }
                b'a' => {
                    let v = pop!();
                    let l = *stack.last().ok_or("stack underflow")?;
                    if let Slot::Obj(l) = l
                        && let Obj::List(items) = &mut p.objs[l]
                    {
                        items.push(v);
                    }
                }
                b'e' | 0x90 => {
                    let items = pop_mark(&mut stack)?;
                    if let Some(Slot::Obj(l)) = stack.last()
                        && let Obj::List(list) = &mut p.objs[*l]
                    {
                        list.extend(items);
                    }
                }
                b's' | b'u' => {
                    let items = if op == b's' {
                        let v = pop!();
                        let k = pop!();
                        vec![k, v]
                    } else {
                        pop_mark(&mut stack)?
                    };
                    if let Some(Slot::Obj(d)) = stack.last()
                        && let Obj::Dict(e) = &mut p.objs[*d]
                    {
                        e.extend(items.chunks_exact(2).map(|c| (c[0], c[1])));
                    }
                }
                b'c' => {
                    let mut line = || -> Result<String, String> {
                        let end = b[pos..]
                            .iter()
                            .position(|&c| c == b'\n')
                            .ok_or("truncated")?;
                        let s = String::from_utf8_lossy(&b[pos..pos + end]).into_owned();
                        pos += end + 1;
                        Ok(s)
                    };
                    let module = line()?;
                    let name = line()?;
                    push!(Obj::Global(module, name))
                }
                0x93 => {
                    let name = pop!();
                    let module = pop!();
                    let (Some(m), Some(n)) = (p.text(module), p.text(name)) else {
                        return Err("STACK_GLOBAL of non-strings".into());
                    };
                    push!(Obj::Global(m, n))
                }
                b'R' | 0x81 => {
                    let args = pop!();
                    let func = pop!();
                    let o = p.apply(func, args);
                    push!(o)
                }
                0x92 => {
                    let _kwargs = pop!();
                    let args = pop!();
                    let func = pop!();
                    let o = p.apply(func, args);
                    push!(o)
                }
                b'b' => {
                    let state = pop!();
                    let Some(&Slot::Obj(target)) = stack.last() else {
                        return Err("BUILD without an object".into());
                    };
                    p.build(target, state)?;
                }
                b'q' | b'r' | 0x94 => {
                    let key = match op {
                        b'q' => take(&mut pos, 1)?[0] as u64,
                        b'r' => uint(take(&mut pos, 4)?),
                        _ => memo.len() as u64,
                    };
                    let Some(&Slot::Obj(top)) = stack.last() else {
                        return Err("memo of a MARK".into());
                    };
                    memo.insert(key, top);
                }
                b'h' | b'j' => {
                    let key = if op == b'h' {
                        take(&mut pos, 1)?[0] as u64
                    } else {
                        uint(take(&mut pos, 4)?)
                    };
                    let i = *memo.get(&key).ok_or("memo key not found")?;
                    stack.push(Slot::Obj(i));
                }
                other => {
                    return Err(format!(
                        "opcode 0x{other:02x} at byte {} is not read",
                        pos - 1
                    ));
                }
            }
        }
    }

    /// The few callables numpy's pickles apply, evaluated as data; anything else is opaque.
    fn apply(&mut self, func: usize, args: usize) -> Obj {
        let Obj::Global(module, name) = self.get(func).clone() else {
            return Obj::Opaque;
        };
        let args: Vec<usize> = match self.get(args) {
            Obj::List(a) => a.clone(),
            _ => Vec::new(),
        };
        let numpy = module == "numpy" || module.starts_with("numpy.");
        match (module.as_str(), name.as_str()) {
            (_, "_reconstruct") if numpy => Obj::PendingArray,
            (_, "dtype") if numpy => match args.first().and_then(|&a| self.text(a)) {
                Some(d) => Obj::Dtype(d, '='),
                None => Obj::Opaque,
            },
            (_, "scalar") if numpy => {
                // A numpy scalar: its dtype and its bytes.
                let (Some(&d), Some(&v)) = (args.first(), args.get(1)) else {
                    return Obj::Opaque;
                };
                let (Obj::Dtype(descr, order), Obj::Bytes(raw)) = (self.get(d), self.get(v)) else {
                    return Obj::Opaque;
                };
                match dtype(&format!("{order}{descr}")) {
                    Ok((ty, big)) => match decode(raw, ty, big, 1) {
                        Some(x) => Obj::Float(x[0]),
                        None => Obj::Opaque,
                    },
                    Err(_) => Obj::Opaque,
                }
            }
            ("_codecs", "encode") => match args.first().and_then(|&a| self.text(a)) {
                // Protocol 2 writes bytes as latin-1 text.
                Some(s) => Obj::Bytes(s.chars().map(|c| c as u32 as u8).collect()),
                None => Obj::Opaque,
            },
            ("collections", "OrderedDict") | ("builtins", "dict") | ("__builtin__", "dict") => {
                Obj::Dict(Vec::new())
            }
            _ => Obj::Opaque,
        }
    }

    fn build(&mut self, target: usize, state: usize) -> Result<(), String> {
        let items = match self.get(state) {
            Obj::List(s) => s.clone(),
            _ => return Ok(()),
        };
        match self.get(target).clone() {
            Obj::Dtype(d, _) => {
                if let Some(order) = items.get(1).and_then(|&o| self.text(o)) {
                    self.objs[target] = Obj::Dtype(d, order.chars().next().unwrap_or('='));
                }
            }
            Obj::PendingArray => {
                // (version, shape, dtype, is_fortran, data), the version optional.
                let s = if items.len() == 5 {
                    &items[1..]
                } else {
                    &items[..]
                };
                let [shape, dt, _fortran, data] = s else {
                    return Err("an ndarray state that is not (shape, dtype, order, data)".into());
                };
                let shape = match self.get(*shape) {
                    Obj::List(d) => d
                        .iter()
                        .map(|&i| {
                            let v = self.number(i)?;
                            (v >= 0.0 && v.fract() == 0.0).then_some(v as usize)
                        })
                        .collect::<Option<Vec<usize>>>()
                        .ok_or("an ndarray shape that is not integers")?,
                    _ => return Err("an ndarray shape that is not a tuple".into()),
                };
                let Obj::Dtype(descr, order) = self.get(*dt).clone() else {
                    return Err("an ndarray without a dtype".into());
                };
                let data = match self.get(*data) {
                    Obj::Bytes(b) => ArrayData::Bytes(b.clone()),
                    Obj::List(o) => ArrayData::Objects(o.clone()),
                    _ => return Err("ndarray data that is neither bytes nor a list".into()),
                };
                self.objs[target] = Obj::Array(NdArray {
                    descr: format!("{order}{descr}"),
                    shape,
                    data,
                });
            }
            _ => {}
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_headers() {
        let mut b = b"\x93NUMPY\x01\x00".to_vec();
        let h = "{'descr': '>f4', 'fortran_order': False, 'shape': (2,), }    \n";
        b.extend((h.len() as u16).to_le_bytes());
        b.extend(h.bytes());
        b.extend(1.5f32.to_be_bytes());
        b.extend((-2.0f32).to_be_bytes());
        let npy = Npy::parse(&b).unwrap();
        assert_eq!(
            (npy.descr.as_str(), npy.shape.as_slice()),
            (">f4", &[2usize][..])
        );
        assert_eq!(npy.numbers().unwrap(), vec![1.5, -2.0]);
        b.truncate(b.len() - 1);
        assert!(Npy::parse(&b).unwrap().numbers().is_err());
    }

    #[test]
    fn protocol_2_pickle_of_a_dict_of_ndarrays() {
        // pickle.dumps({'x': numpy.array([1.0, 2.0])}, protocol=2): the array's bytes are
        // written as _codecs.encode(latin-1 text), the dtype is memoized before its BUILD.
        let b = b"\x80\x02\x7d\x71\x00\x58\x01\x00\x00\x00\x78\x71\x01\x63\x6e\x75\x6d\x70\x79\x2e\x63\x6f\x72\x65\
\x2e\x6d\x75\x6c\x74\x69\x61\x72\x72\x61\x79\x0a\x5f\x72\x65\x63\x6f\x6e\x73\x74\x72\x75\x63\x74\
\x0a\x71\x02\x63\x6e\x75\x6d\x70\x79\x0a\x6e\x64\x61\x72\x72\x61\x79\x0a\x71\x03\x4b\x00\x85\x71\
\x04\x63\x5f\x63\x6f\x64\x65\x63\x73\x0a\x65\x6e\x63\x6f\x64\x65\x0a\x71\x05\x58\x01\x00\x00\x00\
\x62\x71\x06\x58\x06\x00\x00\x00\x6c\x61\x74\x69\x6e\x31\x71\x07\x86\x71\x08\x52\x71\x09\x87\x71\
\x0a\x52\x71\x0b\x28\x4b\x01\x4b\x02\x85\x71\x0c\x63\x6e\x75\x6d\x70\x79\x0a\x64\x74\x79\x70\x65\
\x0a\x71\x0d\x58\x02\x00\x00\x00\x66\x38\x71\x0e\x89\x88\x87\x71\x0f\x52\x71\x10\x28\x4b\x03\x58\
\x01\x00\x00\x00\x3c\x71\x11\x4e\x4e\x4e\x4a\xff\xff\xff\xff\x4a\xff\xff\xff\xff\x4b\x00\x74\x71\
\x12\x62\x89\x68\x05\x58\x11\x00\x00\x00\x00\x00\x00\x00\x00\x00\xc3\xb0\x3f\x00\x00\x00\x00\x00\
\x00\x00\x40\x71\x13\x68\x07\x86\x71\x14\x52\x71\x15\x74\x71\x16\x62\x73\x2e";
        let p = Pickle::load(b).unwrap();
        let x = p.lookup(p.root, "x").unwrap();
        let Obj::Array(a) = p.get(x) else {
            panic!("{:?}", p.get(x))
        };
        assert_eq!(
            (a.descr.as_str(), a.shape.as_slice()),
            ("<f8", &[2usize][..])
        );
        let ArrayData::Bytes(d) = &a.data else {
            panic!()
        };
        assert_eq!(decode(d, Scalar::Float(8), false, 2), Some(vec![1.0, 2.0]));
        assert!(Pickle::load(&b[..b.len() - 3]).is_err());
    }
}
