//! VTK XML files: `.vtu` (UnstructuredGrid) and `.vtp` (PolyData), or any other kind whose
//! pieces hold `<Points>`; the points and the `<PointData>` arrays of every piece.
//!
//! Read by hand with quick-xml rather than with vtkio: vtkio 0.6.3 (the current release)
//! fails on three of the five XML files of tests/data/particle_files: on the appended raw
//! data that WriteVTK.jl, and so TrixiParticles.jl, writes by default (`disc2d_trixi.vtu`:
//! "UnexpectedEof", it parses the raw bytes as XML), on zlib data of several blocks
//! (`disc2d_dsph.vtp`) and on uncompressed inline binary (`disc2d_binary.vtu`: "size
//! mismatch"). The raw data is not XML, so the parser here stops at `<AppendedData>` and
//! reads the bytes after its `_` itself.
//!
//! Data arrays may be `ascii`, `binary` (base64 of a header of sizes and the data) or
//! `appended` (the same blocks after `<AppendedData>`, raw or base64, at each array's
//! `offset`); headers are UInt32 (the default) or UInt64 per `header_type`; blocks may be
//! zlib-compressed (`compressor="vtkZLibDataCompressor"`), each compressed block listed in
//! the header. Other compressors (LZ4, LZMA) are refused by name.

use super::bytes::{Scalar, decode};
use super::{Field, Table, Values};
use base64::Engine as _;
use quick_xml::events::{BytesStart, Event};
use std::io::Read as _;

/// The integer type of block headers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeaderType {
    /// 4-byte sizes (the default).
    U32,
    /// 8-byte sizes.
    U64,
}

impl HeaderType {
    fn size(self) -> usize {
        match self {
            HeaderType::U32 => 4,
            HeaderType::U64 => 8,
        }
    }
}

/// How the blocks of binary data are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Encoding {
    /// Header integer type.
    pub header: HeaderType,
    /// Byte order of headers and data.
    pub big_endian: bool,
    /// zlib-compressed blocks.
    pub zlib: bool,
}

#[derive(Debug, Clone, PartialEq)]
enum Payload {
    Ascii(Vec<u8>),
    Binary(Vec<u8>),
    Appended(usize),
}

#[derive(Debug, Clone)]
struct ArrayDesc {
    name: String,
    ty: Option<Scalar>,
    type_name: String,
    components: usize,
    payload: Payload,
}

#[derive(Debug, Default)]
struct Piece {
    points: usize,
    coords: Option<ArrayDesc>,
    data: Vec<ArrayDesc>,
}

#[derive(Clone, Copy, PartialEq)]
enum Section {
    Elsewhere,
    Points,
    PointData,
}

fn attr(e: &BytesStart, key: &str) -> Option<String> {
    e.attributes()
        .flatten()
        .find(|a| a.key.as_ref() == key)
        .map(|a| a.value.to_string())
}

fn scalar(name: &str) -> Option<Scalar> {
    Some(match name {
        "Int8" | "Char" => Scalar::Int(1),
        "UInt8" | "UChar" => Scalar::UInt(1),
        "Int16" | "Short" => Scalar::Int(2),
        "UInt16" | "UShort" => Scalar::UInt(2),
        "Int32" | "Int" => Scalar::Int(4),
        "UInt32" | "UInt" => Scalar::UInt(4),
        "Int64" | "Long" => Scalar::Int(8),
        "UInt64" | "ULong" => Scalar::UInt(8),
        "Float32" | "Float" => Scalar::Float(4),
        "Float64" | "Double" => Scalar::Float(8),
        _ => return None,
    })
}

fn data_array(e: &BytesStart, index: usize) -> Result<ArrayDesc, String> {
    let name = attr(e, "Name").unwrap_or_else(|| format!("#{index}"));
    let type_name = attr(e, "type").unwrap_or_default();
    let components = match attr(e, "NumberOfComponents") {
        None => 1,
        Some(c) => c
            .trim()
            .parse()
            .ok()
            .filter(|&c: &usize| c >= 1)
            .ok_or_else(|| format!("DataArray {name}: NumberOfComponents = \"{c}\""))?,
    };
    let format = attr(e, "format").unwrap_or_else(|| "ascii".into());
    let payload = match format.as_str() {
        "ascii" => Payload::Ascii(Vec::new()),
        "binary" => Payload::Binary(Vec::new()),
        "appended" => {
            let off = attr(e, "offset").unwrap_or_default();
            Payload::Appended(off.trim().parse().map_err(|_| {
                format!("DataArray {name}: format=\"appended\" with offset = \"{off}\"")
            })?)
        }
        f => return Err(format!("DataArray {name}: unknown format \"{f}\"")),
    };
    Ok(ArrayDesc {
        name,
        ty: scalar(&type_name),
        type_name,
        components,
        payload,
    })
}

struct Document {
    encoding: Encoding,
    pieces: Vec<Piece>,
    /// Every appended offset in the file (cell arrays too): each one ends the block before.
    offsets: Vec<usize>,
    /// `encoding` attribute of `<AppendedData>` and the bytes after its `_`.
    appended: Option<(String, usize)>,
}

fn structure(bytes: &[u8]) -> Result<Document, String> {
    let mut reader = quick_xml::Reader::from_reader(bytes);
    let mut doc = Document {
        encoding: Encoding {
            header: HeaderType::U32,
            big_endian: false,
            zlib: false,
        },
        pieces: Vec::new(),
        offsets: Vec::new(),
        appended: None,
    };
    let mut section = Section::Elsewhere;
    let mut open: Option<(ArrayDesc, Section)> = None;
    let mut count = 0;
    loop {
        let event = reader
            .read_event()
            .map_err(|e| format!("XML: {e} (near byte {})", reader.buffer_position()))?;
        let (e, empty) = match &event {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::Text(t) => {
                if let Some((a, _)) = &mut open
                    && let Payload::Ascii(s) | Payload::Binary(s) = &mut a.payload
                {
                    s.extend_from_slice(t.as_ref().as_bytes());
                }
                continue;
            }
            Event::CData(t) => {
                if let Some((a, _)) = &mut open
                    && let Payload::Ascii(s) | Payload::Binary(s) = &mut a.payload
                {
                    s.extend_from_slice(t.as_ref().as_bytes());
                }
                continue;
            }
            Event::End(e) => {
                match e.name().as_ref() {
                    "DataArray" => {
                        if let Some((a, s)) = open.take() {
                            keep(&mut doc, a, s)?;
                        }
                    }
                    "Points" | "PointData" => section = Section::Elsewhere,
                    _ => {}
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        match e.name().as_ref() {
            "VTKFile" => {
                doc.encoding.big_endian = attr(e, "byte_order").as_deref() == Some("BigEndian");
                doc.encoding.header = match attr(e, "header_type").as_deref() {
                    None | Some("UInt32") => HeaderType::U32,
                    Some("UInt64") => HeaderType::U64,
                    Some(h) => {
                        return Err(format!("header_type \"{h}\": expected UInt32 or UInt64"));
                    }
                };
                doc.encoding.zlib = match attr(e, "compressor").as_deref() {
                    None | Some("") => false,
                    Some("vtkZLibDataCompressor") => true,
                    Some(c) => {
                        return Err(format!(
                            "compressor \"{c}\": only vtkZLibDataCompressor (zlib) is read"
                        ));
                    }
                };
            }
            "Piece" => {
                let n = attr(e, "NumberOfPoints").unwrap_or_default();
                let points = n.trim().parse().map_err(|_| {
                    format!("Piece {}: NumberOfPoints = \"{n}\"", doc.pieces.len() + 1)
                })?;
                doc.pieces.push(Piece {
                    points,
                    ..Piece::default()
                });
            }
            "Points" if !empty => section = Section::Points,
            "PointData" if !empty => section = Section::PointData,
            "DataArray" => {
                count += 1;
                let a = data_array(e, count)?;
                if let Payload::Appended(off) = a.payload {
                    doc.offsets.push(off);
                }
                if empty {
                    keep(&mut doc, a, section)?;
                } else {
                    open = Some((a, section));
                }
            }
            "AppendedData" => {
                let encoding = attr(e, "encoding").unwrap_or_else(|| "raw".into());
                let at = usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX);
                let rest = bytes.get(at..).unwrap_or(&[]);
                let Some(underscore) = rest.iter().position(|&b| b == b'_') else {
                    return Err("<AppendedData> without the '_' that starts its data".into());
                };
                doc.appended = Some((encoding, at + underscore + 1));
                // What follows may be raw bytes, not XML.
                break;
            }
            _ => {}
        }
    }
    Ok(doc)
}

fn keep(doc: &mut Document, a: ArrayDesc, section: Section) -> Result<(), String> {
    let Some(piece) = doc.pieces.last_mut() else {
        return Ok(());
    };
    match section {
        Section::Points => piece.coords = Some(a),
        Section::PointData => piece.data.push(a),
        Section::Elsewhere => {}
    }
    Ok(())
}

/// Reads the points and point data of every piece, one after the other.
pub fn parse(bytes: &[u8]) -> Result<Table, String> {
    let doc = structure(bytes)?;
    if doc.pieces.is_empty() {
        return Err("no <Piece>: no points".into());
    }
    let total: usize = doc.pieces.iter().map(|p| p.points).sum();
    if total == 0 {
        return Err("NumberOfPoints = 0: no points".into());
    }
    let mut offsets = doc.offsets.clone();
    offsets.sort_unstable();
    offsets.dedup();
    let ctx = Context {
        bytes,
        doc: &doc,
        offsets: &offsets,
    };
    let mut coords = Vec::with_capacity(total);
    // Fields present in every piece with the same components, in the first piece's order.
    let mut fields: Option<Vec<Field>> = None;
    for (k, piece) in doc.pieces.iter().enumerate() {
        if piece.points == 0 {
            continue;
        }
        let Some(pa) = &piece.coords else {
            return Err(format!(
                "Piece {}: NumberOfPoints = {} but no <Points> array",
                k + 1,
                piece.points
            ));
        };
        if pa.components > 3 {
            return Err(format!("Points: {} components, expected 3", pa.components));
        }
        let xyz = ctx.values(pa, piece.points)?;
        coords.extend(xyz.chunks_exact(pa.components).map(|c| {
            let mut p = c.to_vec();
            p.resize(3, 0.0);
            p
        }));
        let mut here = Vec::new();
        for a in &piece.data {
            // Strings and other non-numeric arrays cannot be selected on: left out.
            if a.ty.is_none() {
                continue;
            }
            here.push(Field {
                name: a.name.clone(),
                values: Values::Numbers {
                    components: a.components,
                    data: ctx.values(a, piece.points)?,
                },
            });
        }
        fields = Some(match fields {
            None => here,
            Some(before) => before
                .into_iter()
                .filter_map(|mut f| {
                    let more = here.iter().find(|g| g.name == f.name)?;
                    match (&mut f.values, &more.values) {
                        (
                            Values::Numbers {
                                components: a,
                                data,
                            },
                            Values::Numbers {
                                components: b,
                                data: d,
                            },
                        ) if *a == *b => data.extend_from_slice(d),
                        _ => return None,
                    }
                    Some(f)
                })
                .collect(),
        });
    }
    Ok(Table::of_points(coords, fields.unwrap_or_default()))
}

struct Context<'a> {
    bytes: &'a [u8],
    doc: &'a Document,
    offsets: &'a [usize],
}

impl Context<'_> {
    fn values(&self, a: &ArrayDesc, points: usize) -> Result<Vec<f64>, String> {
        let name = &a.name;
        let Some(ty) = a.ty else {
            return Err(format!(
                "DataArray {name}: type \"{}\" is not numeric",
                a.type_name
            ));
        };
        let count = points
            .checked_mul(a.components)
            .ok_or_else(|| format!("DataArray {name}: too many values"))?;
        let nbytes = count * ty.size();
        let enc = self.doc.encoding;
        let raw = match &a.payload {
            Payload::Ascii(text) => {
                return ascii(text, count).map_err(|e| format!("DataArray {name}: {e}"));
            }
            Payload::Binary(text) => base64_block(text, enc, nbytes),
            Payload::Appended(off) => {
                let Some((encoding, start)) = &self.doc.appended else {
                    return Err(format!(
                        "DataArray {name}: format=\"appended\" but no <AppendedData>"
                    ));
                };
                let data = self.bytes.get(start + off..).unwrap_or(&[]);
                match encoding.as_str() {
                    "raw" => raw_block(data, enc, nbytes),
                    "base64" => {
                        // The block runs to the next array's offset or to the closing tag.
                        let next = self.offsets.iter().find(|&&o| o > *off);
                        let end = match next {
                            Some(n) => n - off,
                            None => data.iter().position(|&b| b == b'<').unwrap_or(data.len()),
                        };
                        base64_block(&data[..end.min(data.len())], enc, nbytes)
                    }
                    e => Err(format!(
                        "<AppendedData encoding=\"{e}\">: expected raw or base64"
                    )),
                }
            }
        }
        .map_err(|e| format!("DataArray {name}: {e}"))?;
        decode(&raw, ty, enc.big_endian, count)
            .ok_or_else(|| format!("DataArray {name}: truncated data"))
    }
}

fn ascii(text: &[u8], count: usize) -> Result<Vec<f64>, String> {
    let text = std::str::from_utf8(text).map_err(|_| "ascii data is not text".to_string())?;
    let mut out = Vec::with_capacity(count);
    for tok in text.split_ascii_whitespace() {
        if out.len() == count {
            break;
        }
        out.push(
            tok.parse::<f64>()
                .map_err(|_| format!("\"{tok}\" is not a number"))?,
        );
    }
    if out.len() < count {
        return Err(format!("{} values, expected {count}", out.len()));
    }
    Ok(out)
}

fn uint(bytes: &[u8], enc: Encoding, index: usize) -> Option<u64> {
    let s = enc.header.size();
    let ty = Scalar::UInt(s);
    let v = decode(bytes.get(index * s..)?, ty, enc.big_endian, 1)?;
    Some(v[0] as u64)
}

fn header_len(first: &[u8], enc: Encoding) -> Result<usize, String> {
    let s = enc.header.size();
    if !enc.zlib {
        return Ok(s);
    }
    let blocks = uint(first, enc, 0).ok_or("truncated header")?;
    usize::try_from(blocks)
        .ok()
        .and_then(|b| b.checked_add(3)?.checked_mul(s))
        .ok_or_else(|| format!("header claims {blocks} blocks"))
}

/// One array's block of appended raw data: its header, then the data; `expected` is the
/// number of bytes the array's type and size call for.
pub fn raw_block(data: &[u8], enc: Encoding, expected: usize) -> Result<Vec<u8>, String> {
    let hl = header_len(data, enc)?;
    if data.len() < hl {
        return Err("truncated data: the block's header is cut off".into());
    }
    unpack(&data[..hl], &data[hl..], enc, expected)
}

fn engine() -> base64::engine::GeneralPurpose {
    base64::engine::GeneralPurpose::new(
        &base64::alphabet::STANDARD,
        base64::engine::GeneralPurposeConfig::new()
            .with_decode_padding_mode(base64::engine::DecodePaddingMode::Indifferent),
    )
}

fn b64(text: &[u8]) -> Result<Vec<u8>, String> {
    engine()
        .decode(text)
        .map_err(|e| format!("corrupt base64 data: {e}"))
}

/// One array's base64 block (inline `binary` data or appended base64). Writers encode the
/// header and the data either as one base64 string or as two (vtkXMLWriter for compressed
/// data); the padding at the end of the header's characters tells which.
pub fn base64_block(text: &[u8], enc: Encoding, expected: usize) -> Result<Vec<u8>, String> {
    let text: Vec<u8> = text
        .iter()
        .copied()
        .filter(|b| !b.is_ascii_whitespace())
        .collect();
    let chars = |bytes: usize| bytes.div_ceil(3) * 4;
    let s = enc.header.size();
    let first = b64(text.get(..chars(s)).ok_or("truncated data: no header")?)?;
    let hl = header_len(&first, enc)?;
    let hc = chars(hl);
    if text.len() < hc {
        return Err("truncated data: the block's header is cut off".into());
    }
    if hl % 3 == 0 || text[hc - 1] == b'=' {
        let head = b64(&text[..hc])?;
        let body = b64(&text[hc..])?;
        unpack(&head, &body, enc, expected)
    } else {
        let all = b64(&text)?;
        unpack(
            &all[..hl.min(all.len())],
            all.get(hl..).unwrap_or(&[]),
            enc,
            expected,
        )
    }
}

/// The data of one block given its header: the data itself, or zlib blocks inflated.
fn unpack(head: &[u8], body: &[u8], enc: Encoding, expected: usize) -> Result<Vec<u8>, String> {
    let at = |i: usize| uint(head, enc, i).ok_or_else(|| "truncated header".to_string());
    if !enc.zlib {
        let n = at(0)?;
        if n != expected as u64 {
            return Err(format!("the block holds {n} bytes, expected {expected}"));
        }
        return body
            .get(..expected)
            .map(<[u8]>::to_vec)
            .ok_or_else(|| format!("truncated data: {} of {expected} bytes", body.len()));
    }
    let (blocks, size, last) = (at(0)?, at(1)?, at(2)?);
    let last = if last == 0 { size } else { last };
    let total = blocks
        .checked_sub(1)
        .and_then(|b| b.checked_mul(size)?.checked_add(last))
        .unwrap_or(0);
    if total != expected as u64 {
        return Err(format!(
            "the compressed blocks hold {total} bytes, expected {expected}"
        ));
    }
    let mut out = Vec::with_capacity(expected);
    let mut pos = 0usize;
    for k in 0..blocks as usize {
        let c = usize::try_from(at(3 + k)?).map_err(|_| "corrupt header".to_string())?;
        let Some(z) = pos.checked_add(c).and_then(|end| body.get(pos..end)) else {
            return Err(format!(
                "truncated data: zlib block {} of {blocks} is cut off",
                k + 1
            ));
        };
        pos += c;
        let want = if k + 1 == blocks as usize { last } else { size } as usize;
        let before = out.len();
        flate2::read::ZlibDecoder::new(z)
            .take(want as u64 + 1)
            .read_to_end(&mut out)
            .map_err(|e| format!("corrupt zlib block {} of {blocks}: {e}", k + 1))?;
        if out.len() - before != want {
            return Err(format!(
                "corrupt zlib block {} of {blocks}: {} bytes, expected {want}",
                k + 1,
                out.len() - before
            ));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use flate2::Compression;
    use flate2::write::ZlibEncoder;
    use std::io::Write as _;

    const E: base64::engine::GeneralPurpose = base64::engine::general_purpose::STANDARD;

    fn enc(header: HeaderType, zlib: bool) -> Encoding {
        Encoding {
            header,
            big_endian: false,
            zlib,
        }
    }

    fn zlib(data: &[u8]) -> Vec<u8> {
        let mut z = ZlibEncoder::new(Vec::new(), Compression::default());
        z.write_all(data).unwrap();
        z.finish().unwrap()
    }

    #[test]
    fn base64_headers_of_both_sizes_in_one_string_or_two() {
        let data: Vec<u8> = (0..37).collect();
        for (h, head) in [
            (HeaderType::U32, 37u32.to_le_bytes().to_vec()),
            (HeaderType::U64, 37u64.to_le_bytes().to_vec()),
        ] {
            let one = E.encode([head.clone(), data.clone()].concat());
            let two = E.encode(&head) + &E.encode(&data);
            for text in [one, two] {
                let got = base64_block(text.as_bytes(), enc(h, false), 37).unwrap();
                assert_eq!(got, data, "{h:?} {text}");
            }
            let short = E.encode([head.clone(), data[..30].to_vec()].concat());
            let e = base64_block(short.as_bytes(), enc(h, false), 37).unwrap_err();
            assert!(e.contains("truncated"), "{e}");
        }
    }

    #[test]
    fn zlib_blocks_with_a_short_last_block() {
        let data: Vec<u8> = (0..2500u32).map(|i| (i * 7 % 251) as u8).collect();
        let blocks: Vec<Vec<u8>> = data.chunks(1024).map(zlib).collect();
        for h in [HeaderType::U32, HeaderType::U64] {
            let e = enc(h, true);
            let word = |v: usize| match h {
                HeaderType::U32 => (v as u32).to_le_bytes().to_vec(),
                HeaderType::U64 => (v as u64).to_le_bytes().to_vec(),
            };
            let mut head = [word(3), word(1024), word(2500 - 2048)].concat();
            for b in &blocks {
                head.extend(word(b.len()));
            }
            let body = blocks.concat();
            let raw = [head.clone(), body.clone()].concat();
            assert_eq!(raw_block(&raw, e, 2500).unwrap(), data);
            let text = E.encode(&head) + &E.encode(&body);
            assert_eq!(base64_block(text.as_bytes(), e, 2500).unwrap(), data);
            // A corrupt block and a cut-off one are named, not decoded into garbage.
            let mut bad = raw.clone();
            let n = bad.len();
            bad[n - 10] ^= 0xff;
            assert!(
                raw_block(&bad, e, 2500)
                    .unwrap_err()
                    .contains("corrupt zlib block 3")
            );
            let cut = &raw[..raw.len() - 5];
            assert!(raw_block(cut, e, 2500).unwrap_err().contains("truncated"));
            assert!(
                raw_block(&raw, e, 2000)
                    .unwrap_err()
                    .contains("expected 2000")
            );
        }
    }

    #[test]
    fn big_endian_files_have_big_endian_headers() {
        let e = Encoding {
            header: HeaderType::U32,
            big_endian: true,
            zlib: false,
        };
        let raw = [8u32.to_be_bytes().to_vec(), 2.5f64.to_be_bytes().to_vec()].concat();
        let got = raw_block(&raw, e, 8).unwrap();
        assert_eq!(decode(&got, Scalar::Float(8), true, 1), Some(vec![2.5]));
    }

    #[test]
    fn reads_ascii_points_and_point_data() {
        let xml = br#"<?xml version="1.0"?>
<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">
<PolyData><Piece NumberOfPoints="2" NumberOfVerts="0">
<PointData><DataArray type="UInt8" Name="wall" format="ascii">0 1</DataArray></PointData>
<Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">
0 1 0  2 3 0
</DataArray></Points>
</Piece></PolyData></VTKFile>"#;
        let t = parse(xml).unwrap();
        assert_eq!(t.coords, vec![vec![0.0, 1.0, 0.0], vec![2.0, 3.0, 0.0]]);
        assert_eq!(t.fields[0].name, "wall");
        let zero =
            String::from_utf8_lossy(xml).replace("NumberOfPoints=\"2\"", "NumberOfPoints=\"0\"");
        assert!(parse(zero.as_bytes()).unwrap_err().contains("no points"));
        let lz4 = String::from_utf8_lossy(xml).replace(
            "byte_order",
            "compressor=\"vtkLZ4DataCompressor\" byte_order",
        );
        assert!(
            parse(lz4.as_bytes())
                .unwrap_err()
                .contains("vtkLZ4DataCompressor")
        );
    }
}
