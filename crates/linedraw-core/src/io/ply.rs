//! PLY reader: `ascii`, `binary_little_endian` and `binary_big_endian` 1.0.
//!
//! Reads `vertex` (x, y, z and optionally nx, ny, nz, any scalar types, extra properties
//! ignored), `face` (list `vertex_indices` or `vertex_index`, fan-triangulated) and trimesh2
//! `tristrips` (one index list, strips separated by -1, unrolled as trimesh2 does). Any other
//! element is skipped, in binary too, list properties included.
//!
//! Face groups ([`Mesh::groups`]): the first of [`GROUP_PROPERTIES`] that the `face` element
//! has, an integer scalar property, gives each face its group id (a polygon's triangles share
//! it; faces from `tristrips` get group 0). Ids must lie in 0 ..= 4294967295; a negative or
//! larger id is an error naming the face (and line, in ASCII files), and a group property of a
//! floating-point or list type is an error naming the header.

use super::{
    Ctx, Tokens, capacity, parse_f32, parse_f64, parse_i64, parse_u64, push_polygon, show,
};
use crate::error::LoadError;
use crate::mesh::Mesh;
use glam::Vec3;
use rayon::prelude::*;

/// Face properties read as the face's group id, in order of preference (Blender and assimp
/// write `material_index`; segmentation data sets `segment` or `label`).
pub const GROUP_PROPERTIES: [&str; 6] = [
    "material_index",
    "material",
    "group",
    "segment",
    "part",
    "label",
];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_int(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// The largest value of an unsigned type (a `-1` written into it), if unsigned.
    fn unsigned_max(self) -> Option<i64> {
        match self {
            Scalar::U8 => Some(u8::MAX as i64),
            Scalar::U16 => Some(u16::MAX as i64),
            Scalar::U32 => Some(u32::MAX as i64),
            _ => None,
        }
    }
}

#[derive(Clone, Copy, Debug)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
}

impl Element {
    /// Fixed record size if every property is a scalar.
    fn fixed_stride(&self) -> Option<usize> {
        self.props
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(t) => Some(t.size()),
                Kind::List { .. } => None,
            })
            .sum()
    }

    /// The fewest bytes one item can take (binary), or tokens (ASCII).
    fn min_item(&self, ascii: bool) -> usize {
        self.props
            .iter()
            .map(|p| match (p.kind, ascii) {
                (_, true) => 2,
                (Kind::Scalar(t), false) => t.size(),
                (Kind::List { count, .. }, false) => count.size(),
            })
            .sum()
    }

    fn find(&self, names: &[&str]) -> Option<usize> {
        self.props
            .iter()
            .position(|p| names.contains(&p.name.as_str()))
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Le,
    Be,
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Offset of the first body byte.
    body: usize,
    /// Number of header lines (the body starts on line `lines + 1`).
    lines: usize,
}

fn parse_header(bytes: &[u8], ctx: Ctx) -> Result<Header, LoadError> {
    if bytes.is_empty() {
        return Err(ctx.err("header", "empty file (expected a PLY header)"));
    }
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let Some(rest) = bytes.get(pos..).filter(|r| !r.is_empty()) else {
            return Err(ctx.err(
                format!("header line {}", line_no + 1),
                "unexpected end of file before 'end_header'",
            ));
        };
        let (raw, next, at_eof) = match rest.iter().position(|&b| b == b'\n') {
            Some(e) => (&rest[..e], pos + e + 1, false),
            None => (rest, bytes.len(), true),
        };
        pos = next;
        line_no += 1;
        let raw = super::strip_cr(raw);
        let loc = format!("header line {line_no}");
        if line_no == 1 {
            if raw != b"ply" && super::trim_end(raw) != b"ply" {
                return Err(ctx.err(
                    "header",
                    format!("not a PLY file: first line is {}, not 'ply'", show(raw)),
                ));
            }
            continue;
        }
        let Ok(text) = std::str::from_utf8(raw) else {
            return Err(ctx.err(loc, "header line is not ASCII text"));
        };
        let mut w = text.split_ascii_whitespace();
        if at_eof && text.trim() != "end_header" {
            return Err(ctx.err(loc, "unexpected end of file before 'end_header'"));
        }
        match w.next() {
            None => {}
            Some("comment") | Some("obj_info") => {}
            Some("format") => {
                if encoding.is_some() {
                    return Err(ctx.err(loc, "second 'format' line"));
                }
                let enc = match w.next() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::Le,
                    Some("binary_big_endian") => Encoding::Be,
                    Some(other) => {
                        return Err(ctx.err(
                            loc,
                            format!(
                                "unknown PLY format '{other}' (expected ascii, \
                                 binary_little_endian or binary_big_endian)"
                            ),
                        ));
                    }
                    None => return Err(ctx.err(loc, "'format' line without a format")),
                };
                match w.next().map(str::parse::<f64>) {
                    Some(Ok(1.0)) => {}
                    Some(_) => {
                        return Err(ctx.err(loc, "unsupported PLY version (expected 1.0)"));
                    }
                    None => return Err(ctx.err(loc, "'format' line without a version")),
                }
                encoding = Some(enc);
            }
            Some("element") => {
                let (Some(name), Some(count)) = (w.next(), w.next()) else {
                    return Err(ctx.err(loc, "'element' line needs a name and a count"));
                };
                let Some(count) = parse_u64(count.as_bytes()) else {
                    return Err(ctx.err(loc, format!("bad count '{count}' of element '{name}'")));
                };
                if elements.iter().any(|e| e.name == name) {
                    return Err(ctx.err(loc, format!("element '{name}' declared twice")));
                }
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            Some("property") => {
                let Some(el) = elements.last_mut() else {
                    return Err(ctx.err(loc, "'property' before any 'element'"));
                };
                let ty = |s: Option<&str>| -> Result<Scalar, LoadError> {
                    match s {
                        Some(s) => Scalar::from_name(s)
                            .ok_or_else(|| ctx.err(&loc, format!("unknown property type '{s}'"))),
                        None => Err(ctx.err(&loc, "incomplete 'property' line")),
                    }
                };
                let first = w.next();
                let kind = if first == Some("list") {
                    let count = ty(w.next())?;
                    let item = ty(w.next())?;
                    if !count.is_int() {
                        return Err(ctx.err(&loc, "list count type must be an integer type"));
                    }
                    Kind::List { count, item }
                } else {
                    Kind::Scalar(ty(first)?)
                };
                let Some(name) = w.next() else {
                    return Err(ctx.err(loc, "property without a name"));
                };
                el.props.push(Property {
                    name: name.to_string(),
                    kind,
                });
            }
            Some("end_header") => break,
            Some(other) => {
                return Err(ctx.err(
                    loc,
                    format!("unknown header keyword {}", show(other.as_bytes())),
                ));
            }
        }
    }
    let Some(encoding) = encoding else {
        return Err(ctx.err("header", "missing 'format' line"));
    };
    Ok(Header {
        encoding,
        elements,
        body: pos,
        lines: line_no,
    })
}

/// What went wrong reading one value.
enum ReadErr {
    Eof,
    Bad(String),
}

/// A stream of typed values: binary (either byte order) or ASCII tokens.
trait Source {
    fn int(&mut self, t: Scalar) -> Result<i64, ReadErr>;
    fn float(&mut self, t: Scalar) -> Result<f64, ReadErr>;
    fn skip_n(&mut self, t: Scalar, n: u64) -> Result<(), ReadErr>;
    /// Where the reader is, for messages (` (line 12)`), or empty.
    fn here(&self) -> String;
}

fn arr<const N: usize>(s: &[u8]) -> [u8; N] {
    let mut a = [0u8; N];
    a.copy_from_slice(&s[..N]);
    a
}

/// Decodes an integer of type `t` from `s` (which holds at least `t.size()` bytes).
#[inline]
fn decode_int(s: &[u8], t: Scalar, be: bool) -> i64 {
    macro_rules! rd {
        ($ty:ty, $n:literal) => {{
            let a = arr::<$n>(s);
            if be {
                <$ty>::from_be_bytes(a)
            } else {
                <$ty>::from_le_bytes(a)
            }
        }};
    }
    match t {
        Scalar::I8 => s[0] as i8 as i64,
        Scalar::U8 => s[0] as i64,
        Scalar::I16 => rd!(i16, 2) as i64,
        Scalar::U16 => rd!(u16, 2) as i64,
        Scalar::I32 => rd!(i32, 4) as i64,
        Scalar::U32 => rd!(u32, 4) as i64,
        Scalar::F32 => rd!(f32, 4) as i64,
        Scalar::F64 => rd!(f64, 8) as i64,
    }
}

/// Decodes a number of type `t` from `s` as `f64` (exact for every type).
#[inline]
fn decode_float(s: &[u8], t: Scalar, be: bool) -> f64 {
    match t {
        Scalar::F32 => {
            let a = arr::<4>(s);
            (if be {
                f32::from_be_bytes(a)
            } else {
                f32::from_le_bytes(a)
            }) as f64
        }
        Scalar::F64 => {
            let a = arr::<8>(s);
            if be {
                f64::from_be_bytes(a)
            } else {
                f64::from_le_bytes(a)
            }
        }
        _ => decode_int(s, t, be) as f64,
    }
}

struct Binary<'a> {
    bytes: &'a [u8],
    pos: usize,
    be: bool,
}

impl<'a> Binary<'a> {
    #[inline]
    fn take(&mut self, n: usize) -> Result<&'a [u8], ReadErr> {
        let end = self.pos.checked_add(n).ok_or(ReadErr::Eof)?;
        let s = self.bytes.get(self.pos..end).ok_or(ReadErr::Eof)?;
        self.pos = end;
        Ok(s)
    }
}

impl Source for Binary<'_> {
    #[inline]
    fn int(&mut self, t: Scalar) -> Result<i64, ReadErr> {
        let be = self.be;
        self.take(t.size()).map(|s| decode_int(s, t, be))
    }

    #[inline]
    fn float(&mut self, t: Scalar) -> Result<f64, ReadErr> {
        let be = self.be;
        self.take(t.size()).map(|s| decode_float(s, t, be))
    }

    fn skip_n(&mut self, t: Scalar, n: u64) -> Result<(), ReadErr> {
        let len = usize::try_from(n)
            .ok()
            .and_then(|n| n.checked_mul(t.size()))
            .ok_or(ReadErr::Eof)?;
        self.take(len).map(|_| ())
    }

    fn here(&self) -> String {
        String::new()
    }
}

struct Ascii<'a> {
    tokens: Tokens<'a>,
}

impl Ascii<'_> {
    fn token(&mut self) -> Result<&[u8], ReadErr> {
        self.tokens.next_token().ok_or(ReadErr::Eof)
    }
}

impl Source for Ascii<'_> {
    fn int(&mut self, _t: Scalar) -> Result<i64, ReadErr> {
        let tok = self.token()?;
        parse_i64(tok).ok_or_else(|| ReadErr::Bad(format!("bad integer {}", show(tok))))
    }

    fn float(&mut self, t: Scalar) -> Result<f64, ReadErr> {
        let tok = self.token()?;
        let v = match t {
            // Parse as f32 directly, so that the value is the correctly rounded f32.
            Scalar::F32 => parse_f32(tok).map(f64::from),
            Scalar::F64 => parse_f64(tok),
            _ => parse_i64(tok).map(|i| i as f64),
        };
        v.ok_or_else(|| ReadErr::Bad(format!("bad number {}", show(tok))))
    }

    fn skip_n(&mut self, _t: Scalar, n: u64) -> Result<(), ReadErr> {
        for _ in 0..n {
            self.token()?;
        }
        Ok(())
    }

    fn here(&self) -> String {
        format!(" (line {})", self.tokens.token_line())
    }
}

/// Which vertex property feeds which coordinate.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Slot {
    Pos(usize),
    Normal(usize),
    Other,
}

/// The output being built, and the facts every element reader needs.
struct Out<'c> {
    ctx: Ctx<'c>,
    vertex_count: u64,
    positions: Vec<Vec3>,
    normals: Option<Vec<Vec3>>,
    faces: Vec<[u32; 3]>,
    corners: Vec<u32>,
    /// Per-face group ids, when the face element has a group property.
    groups: Option<Vec<u32>>,
}

impl Out<'_> {
    fn read_err<S: Source>(&self, src: &S, location: String, e: ReadErr) -> LoadError {
        match e {
            ReadErr::Eof => self.ctx.err(location, "unexpected end of file"),
            ReadErr::Bad(m) => self.ctx.err(location, format!("{m}{}", src.here())),
        }
    }

    /// A checked vertex index.
    #[inline]
    fn index<S: Source>(
        &self,
        src: &S,
        idx: i64,
        location: impl FnOnce() -> String,
    ) -> Result<u32, LoadError> {
        if idx >= 0 && (idx as u64) < self.vertex_count {
            Ok(idx as u32)
        } else {
            Err(self.ctx.err(
                location(),
                format!(
                    "vertex index {idx} out of range (mesh has {} vertices){}",
                    self.vertex_count,
                    src.here()
                ),
            ))
        }
    }

    fn push_vertex<S: Source>(
        &mut self,
        src: &S,
        i: u64,
        p: [f64; 3],
        n: [f64; 3],
    ) -> Result<(), LoadError> {
        let p = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
        if !p.is_finite() {
            return Err(self.ctx.err(
                format!("vertex {i}"),
                format!(
                    "non-finite coordinate ({}, {}, {}){}",
                    p.x,
                    p.y,
                    p.z,
                    src.here()
                ),
            ));
        }
        self.positions.push(p);
        if let Some(normals) = &mut self.normals {
            normals.push(Vec3::new(n[0] as f32, n[1] as f32, n[2] as f32));
        }
        Ok(())
    }
}

fn vertex_slots(el: &Element) -> Vec<Slot> {
    el.props
        .iter()
        .map(|p| match p.name.as_str() {
            "x" => Slot::Pos(0),
            "y" => Slot::Pos(1),
            "z" => Slot::Pos(2),
            "nx" => Slot::Normal(0),
            "ny" => Slot::Normal(1),
            "nz" => Slot::Normal(2),
            _ => Slot::Other,
        })
        .collect()
}

/// Reads the vertex element, any encoding (one value at a time).
fn read_vertices<S: Source>(src: &mut S, el: &Element, out: &mut Out) -> Result<(), LoadError> {
    let slots = vertex_slots(el);
    for i in 0..el.count {
        let mut p = [0.0f64; 3];
        let mut n = [0.0f64; 3];
        for (prop, slot) in el.props.iter().zip(&slots) {
            let r = match (prop.kind, *slot) {
                (Kind::Scalar(t), Slot::Pos(k)) => src.float(t).map(|v| p[k] = v),
                (Kind::Scalar(t), Slot::Normal(k)) => src.float(t).map(|v| n[k] = v),
                (Kind::Scalar(t), Slot::Other) => src.skip_n(t, 1),
                (Kind::List { count, item }, _) => src.int(count).and_then(|c| {
                    src.skip_n(
                        item,
                        u64::try_from(c)
                            .map_err(|_| ReadErr::Bad(format!("negative list length {c}")))?,
                    )
                }),
            };
            r.map_err(|e| out.read_err(src, format!("vertex {i}"), e))?;
        }
        out.push_vertex(src, i, p, n)?;
    }
    Ok(())
}

/// Binary vertex element whose properties are all scalars: fixed-stride records.
fn read_vertices_fixed(
    bin: &mut Binary,
    el: &Element,
    stride: usize,
    out: &mut Out,
) -> Result<(), LoadError> {
    let slots = vertex_slots(el);
    let mut pos_at = [(0usize, Scalar::F32); 3];
    let mut nrm_at = [(0usize, Scalar::F32); 3];
    let mut off = 0;
    for (prop, slot) in el.props.iter().zip(&slots) {
        if let Kind::Scalar(t) = prop.kind {
            match *slot {
                Slot::Pos(k) => pos_at[k] = (off, t),
                Slot::Normal(k) => nrm_at[k] = (off, t),
                Slot::Other => {}
            }
            off += t.size();
        }
    }
    let count = usize::try_from(el.count).unwrap_or(usize::MAX);
    let rest = bin.bytes.get(bin.pos..).unwrap_or_default();
    let avail = rest.len() / stride.max(1);
    let body = &rest[..avail.min(count) * stride];
    let be = bin.be;
    let start = out.positions.len();
    let records = body.chunks_exact(stride.max(1));
    if !be && pos_at.iter().all(|&(_, t)| t == Scalar::F32) {
        // The common layout: decode straight into the positions, check finiteness after.
        let [ox, oy, oz] = pos_at.map(|(o, _)| o);
        let f = |rec: &[u8], o: usize| f32::from_le_bytes(arr::<4>(&rec[o..]));
        let stride = stride.max(1);
        out.positions
            .resize(start + body.len() / stride, Vec3::ZERO);
        body.par_chunks(stride * FACE_BLOCK)
            .zip(out.positions[start..].par_chunks_mut(FACE_BLOCK))
            .for_each(|(recs, ps)| {
                for (rec, p) in recs.chunks_exact(stride).zip(ps) {
                    *p = Vec3::new(f(rec, ox), f(rec, oy), f(rec, oz));
                }
            });
    } else {
        out.positions.extend(records.clone().map(|rec| {
            let [x, y, z] = pos_at.map(|(o, t)| decode_float(&rec[o..], t, be) as f32);
            Vec3::new(x, y, z)
        }));
    }
    if let Some(normals) = &mut out.normals {
        normals.extend(records.map(|rec| {
            let [x, y, z] = nrm_at.map(|(o, t)| decode_float(&rec[o..], t, be) as f32);
            Vec3::new(x, y, z)
        }));
    }
    if let Some(k) = out.positions[start..]
        .par_iter()
        .position_first(|p| !p.is_finite())
    {
        let p = out.positions[start + k];
        return Err(out.ctx.err(
            format!("vertex {}", start + k),
            format!("non-finite coordinate ({}, {}, {})", p.x, p.y, p.z),
        ));
    }
    if avail < count {
        return Err(out
            .ctx
            .err(format!("vertex {avail}"), "unexpected end of file"));
    }
    bin.pos += body.len();
    Ok(())
}

/// Reads a face element, any encoding; `group` is the index of its group property, if any.
fn read_faces<S: Source>(
    src: &mut S,
    el: &Element,
    list: usize,
    group: Option<usize>,
    out: &mut Out,
) -> Result<(), LoadError> {
    for i in 0..el.count {
        let before = out.faces.len();
        let mut gid = 0u32;
        for (k, prop) in el.props.iter().enumerate() {
            let loc = || format!("face {i}");
            match prop.kind {
                Kind::Scalar(t) if Some(k) == group => {
                    let g = src.int(t).map_err(|e| out.read_err(src, loc(), e))?;
                    gid = u32::try_from(g).map_err(|_| {
                        out.ctx.err(
                            loc(),
                            format!(
                                "group id {g} in '{}' out of range (0 to {}){}",
                                prop.name,
                                u32::MAX,
                                src.here()
                            ),
                        )
                    })?;
                }
                Kind::List { count, item } if k == list => {
                    let n = src.int(count).map_err(|e| out.read_err(src, loc(), e))?;
                    if n < 3 {
                        return Err(out.ctx.err(
                            loc(),
                            format!("face with {n} corners (needs at least 3){}", src.here()),
                        ));
                    }
                    out.corners.clear();
                    for _ in 0..n {
                        let idx = src.int(item).map_err(|e| out.read_err(src, loc(), e))?;
                        let v = out.index(src, idx, loc)?;
                        out.corners.push(v);
                    }
                    push_polygon(&mut out.faces, &out.corners);
                }
                kind => skip_property(src, kind).map_err(|e| out.read_err(src, loc(), e))?,
            }
        }
        let n = out.faces.len() - before;
        if let Some(g) = &mut out.groups {
            g.resize(before, 0);
            g.extend(std::iter::repeat_n(gid, n));
        }
    }
    Ok(())
}

/// The group property of a face element (see [`GROUP_PROPERTIES`]), which must be an integer
/// scalar.
fn group_property(el: &Element, ctx: Ctx) -> Result<Option<usize>, LoadError> {
    let Some(k) = GROUP_PROPERTIES.iter().find_map(|n| el.find(&[n])) else {
        return Ok(None);
    };
    match el.props[k].kind {
        Kind::Scalar(t) if t.is_int() => Ok(Some(k)),
        _ => Err(ctx.err(
            "header",
            format!(
                "face property '{}' (a group id) must be an integer scalar",
                el.props[k].name
            ),
        )),
    }
}

/// Binary face element made of only a `uchar`-counted list of 4-byte indices (the common case).
fn read_faces_fast(
    bin: &mut Binary,
    el: &Element,
    item: Scalar,
    out: &mut Out,
) -> Result<(), LoadError> {
    // One monomorphized loop per index decoding, so that the inner loop has no type dispatch.
    match (item, bin.be) {
        (Scalar::I32, false) => faces_loop(bin, el, out, |a| i32::from_le_bytes(a) as i64),
        (Scalar::I32, true) => faces_loop(bin, el, out, |a| i32::from_be_bytes(a) as i64),
        (_, false) => faces_loop(bin, el, out, |a| u32::from_le_bytes(a) as i64),
        (_, true) => faces_loop(bin, el, out, |a| u32::from_be_bytes(a) as i64),
    }
}

/// Faces from which the binary reader decodes triangles in parallel (below, one thread).
const PARALLEL_FACES: usize = 1 << 16;

/// Faces (or vertices) per block of the parallel binary decoding.
const FACE_BLOCK: usize = 1 << 14;

fn faces_loop(
    bin: &mut Binary,
    el: &Element,
    out: &mut Out,
    idx: impl Fn([u8; 4]) -> i64 + Sync,
) -> Result<(), LoadError> {
    let bytes = bin.bytes;
    let mut pos = bin.pos;
    let nv = out.vertex_count;
    // Parallel lane: a file of valid triangles only, 13-byte records, is decoded in parallel
    // blocks; at the first record that is anything else, all of it is left to the serial
    // loop below (which gives the errors their face numbers).
    let whole = usize::try_from(el.count)
        .ok()
        .and_then(|n| Some((n, n.checked_mul(13)?)))
        .and_then(|(n, len)| Some((n, bytes.get(pos..pos.checked_add(len)?)?)));
    if let Some((n, body)) = whole
        && n >= PARALLEL_FACES
    {
        let start = out.faces.len();
        out.faces.resize(start + n, [0; 3]);
        let ok = body
            .par_chunks(13 * FACE_BLOCK)
            .zip(out.faces[start..].par_chunks_mut(FACE_BLOCK))
            .all(|(recs, faces)| {
                recs.chunks_exact(13).zip(faces).all(|(rec, f)| {
                    let t = [1, 5, 9].map(|o| idx(arr::<4>(&rec[o..])));
                    *f = t.map(|v| v as u32);
                    rec[0] == 3 && t.iter().all(|&v| (v as u64) < nv)
                })
            });
        if ok {
            bin.pos = pos + body.len();
            return Ok(());
        }
        out.faces.truncate(start);
    }
    let mut i = 0u64;
    while i < el.count {
        // Fast lane: a triangle with valid indices (a negative index is huge as u64).
        if let Some(rec) = bytes.get(pos..pos + 13)
            && rec[0] == 3
        {
            let a = idx(arr::<4>(&rec[1..]));
            let b = idx(arr::<4>(&rec[5..]));
            let c = idx(arr::<4>(&rec[9..]));
            if (a as u64) < nv && (b as u64) < nv && (c as u64) < nv {
                out.faces.push([a as u32, b as u32, c as u32]);
                pos += 13;
                i += 1;
                continue;
            }
        }
        // Anything else: polygons, errors, the end of the file.
        let loc = || format!("face {i}");
        let Some(&n) = bytes.get(pos) else {
            return Err(out.ctx.err(loc(), "unexpected end of file"));
        };
        pos += 1;
        let n = n as usize;
        let Some(s) = bytes.get(pos..pos + 4 * n) else {
            return Err(out.ctx.err(loc(), "unexpected end of file"));
        };
        pos += 4 * n;
        if n < 3 {
            return Err(out
                .ctx
                .err(loc(), format!("face with {n} corners (needs at least 3)")));
        }
        out.corners.clear();
        for c in s.chunks_exact(4) {
            let v = idx(arr::<4>(c));
            if v < 0 || v as u64 >= nv {
                return Err(out.ctx.err(
                    loc(),
                    format!("vertex index {v} out of range (mesh has {nv} vertices)"),
                ));
            }
            out.corners.push(v as u32);
        }
        push_polygon(&mut out.faces, &out.corners);
        i += 1;
    }
    bin.pos = pos;
    Ok(())
}

/// Reads a trimesh2 `tristrips` element: each item's index list holds strips separated by -1.
///
/// Unrolled as trimesh2 does: with `len` the number of entries since the last -1, every entry
/// with `len >= 3` makes a triangle, `(s[i-2], s[i-1], s[i])` when `len` is odd and
/// `(s[i-1], s[i-2], s[i])` when even, so that all triangles of a strip wind the same way.
/// (The even case is the same triangle as `(s[i-2], s[i], s[i-1])`, rotated; this corner order
/// is the one of the triangle-PLY conversions in `shared/models`, e.g. `igea.ply` and
/// `cow.ply`, which the tests check face for face.)
fn read_strips<S: Source>(
    src: &mut S,
    el: &Element,
    list: usize,
    out: &mut Out,
) -> Result<(), LoadError> {
    for i in 0..el.count {
        for (k, prop) in el.props.iter().enumerate() {
            let loc = || format!("{} {i}", el.name);
            match prop.kind {
                Kind::List { count, item } if k == list => {
                    let n = src.int(count).map_err(|e| out.read_err(src, loc(), e))?;
                    let n = u64::try_from(n)
                        .map_err(|_| out.ctx.err(loc(), format!("negative list length {n}")))?;
                    let sep = item.unsigned_max();
                    let (mut a, mut b) = (0u32, 0u32);
                    let mut len = 0u64;
                    for j in 0..n {
                        let loc = || format!("{} {i}: entry {j}", el.name);
                        let v = src.int(item).map_err(|e| out.read_err(src, loc(), e))?;
                        if v == -1 || Some(v) == sep {
                            len = 0;
                            continue;
                        }
                        let v = out.index(src, v, loc)?;
                        len += 1;
                        if len >= 3 {
                            out.faces
                                .push(if len % 2 == 1 { [a, b, v] } else { [b, a, v] });
                        }
                        a = b;
                        b = v;
                    }
                }
                kind => skip_property(src, kind).map_err(|e| out.read_err(src, loc(), e))?,
            }
        }
    }
    Ok(())
}

/// Skips one property value (a scalar, or a list with its count).
fn skip_property<S: Source>(src: &mut S, kind: Kind) -> Result<(), ReadErr> {
    match kind {
        Kind::Scalar(t) => src.skip_n(t, 1),
        Kind::List { count, item } => {
            let c = src.int(count)?;
            let c =
                u64::try_from(c).map_err(|_| ReadErr::Bad(format!("negative list length {c}")))?;
            src.skip_n(item, c)
        }
    }
}

/// Skips an element of no interest.
fn skip_element<S: Source>(src: &mut S, el: &Element, out: &Out) -> Result<(), LoadError> {
    if el.props.is_empty() {
        // Items without properties take no bytes; do not loop over an absurd count.
        return Ok(());
    }
    for i in 0..el.count {
        for prop in &el.props {
            skip_property(src, prop.kind)
                .map_err(|e| out.read_err(src, format!("{} {i}", el.name), e))?;
        }
    }
    Ok(())
}

#[derive(Clone, Copy)]
enum Role {
    Vertex,
    Face(usize, Option<usize>),
    Strips(usize),
    Skip,
}

/// The index list property of a face or tristrips element.
fn index_list(el: &Element, ctx: Ctx) -> Result<usize, LoadError> {
    let Some(k) = el.find(&["vertex_indices", "vertex_index"]) else {
        return Err(ctx.err(
            "header",
            format!(
                "element '{}' has no 'vertex_indices' list property",
                el.name
            ),
        ));
    };
    match el.props[k].kind {
        Kind::List { item, .. } if item.is_int() => Ok(k),
        Kind::List { .. } => Err(ctx.err(
            "header",
            format!(
                "element '{}': vertex indices must have an integer type",
                el.name
            ),
        )),
        Kind::Scalar(_) => Err(ctx.err(
            "header",
            format!(
                "element '{}': '{}' must be a list property",
                el.name, el.props[k].name
            ),
        )),
    }
}

pub(super) fn parse(bytes: &[u8], ctx: Ctx) -> Result<Mesh, LoadError> {
    let header = parse_header(bytes, ctx)?;
    let body = bytes.get(header.body..).unwrap_or_default();
    let ascii = header.encoding == Encoding::Ascii;

    // Roles, and the checks that can be made on the header alone.
    let Some(vertex) = header.elements.iter().find(|e| e.name == "vertex") else {
        return Err(ctx.err("header", "no 'vertex' element"));
    };
    for axis in ["x", "y", "z"] {
        match vertex.find(&[axis]).map(|k| vertex.props[k].kind) {
            Some(Kind::Scalar(_)) => {}
            Some(Kind::List { .. }) => {
                return Err(ctx.err("header", format!("vertex property '{axis}' is a list")));
            }
            None => {
                return Err(ctx.err("header", format!("vertex element has no property '{axis}'")));
            }
        }
    }
    if vertex.count > u32::MAX as u64 {
        return Err(ctx.err("header", format!("absurd vertex count {}", vertex.count)));
    }
    let has_normals = ["nx", "ny", "nz"].iter().all(|n| {
        matches!(
            vertex.find(&[n]).map(|k| vertex.props[k].kind),
            Some(Kind::Scalar(_))
        )
    });
    let mut roles = Vec::with_capacity(header.elements.len());
    for el in &header.elements {
        roles.push(match el.name.as_str() {
            "vertex" => Role::Vertex,
            "face" => Role::Face(index_list(el, ctx)?, group_property(el, ctx)?),
            "tristrips" => Role::Strips(index_list(el, ctx)?),
            _ => Role::Skip,
        });
    }

    // The smallest body the header's counts allow; a shorter file is truncated (or its counts
    // absurd), and is rejected before anything is allocated.
    let mut needed: u64 = 0;
    let avail = body.len() as u64 + u64::from(ascii);
    for el in &header.elements {
        let min = el.min_item(ascii) as u64;
        let fits = avail
            .saturating_sub(needed)
            .checked_div(min)
            .unwrap_or(u64::MAX);
        if fits < el.count {
            return Err(ctx.err(
                format!("{} {fits}", el.name),
                format!(
                    "file truncated: the header declares {} {} elements, which need at least \
                     {} bytes, but only {} bytes follow the header",
                    el.count,
                    el.name,
                    needed.saturating_add(min.saturating_mul(el.count)),
                    body.len()
                ),
            ));
        }
        needed += min * el.count;
    }

    let face_count: u64 = header
        .elements
        .iter()
        .zip(&roles)
        .filter(|(_, r)| matches!(r, Role::Face(..)))
        .fold(0u64, |n, (e, _)| n.saturating_add(e.count));
    let nv_cap = capacity(vertex.count, body.len(), vertex.min_item(ascii));
    let mut out = Out {
        ctx,
        vertex_count: vertex.count,
        positions: Vec::with_capacity(nv_cap),
        normals: has_normals.then(|| Vec::with_capacity(nv_cap)),
        faces: Vec::with_capacity(capacity(face_count, body.len(), 4)),
        corners: Vec::new(),
        groups: roles
            .iter()
            .any(|r| matches!(r, Role::Face(_, Some(_))))
            .then(Vec::new),
    };

    match header.encoding {
        Encoding::Ascii => {
            let mut src = Ascii {
                tokens: Tokens::new(body, header.lines + 1),
            };
            for (el, role) in header.elements.iter().zip(&roles) {
                match *role {
                    Role::Vertex => read_vertices(&mut src, el, &mut out)?,
                    Role::Face(k, g) => read_faces(&mut src, el, k, g, &mut out)?,
                    Role::Strips(k) => read_strips(&mut src, el, k, &mut out)?,
                    Role::Skip => skip_element(&mut src, el, &out)?,
                }
            }
        }
        Encoding::Le | Encoding::Be => {
            let mut src = Binary {
                bytes: body,
                pos: 0,
                be: header.encoding == Encoding::Be,
            };
            for (el, role) in header.elements.iter().zip(&roles) {
                match *role {
                    Role::Vertex => match el.fixed_stride() {
                        Some(stride) => read_vertices_fixed(&mut src, el, stride, &mut out)?,
                        None => read_vertices(&mut src, el, &mut out)?,
                    },
                    Role::Face(k, g) => match (el.props.len(), el.props[k].kind) {
                        (
                            1,
                            Kind::List {
                                count: Scalar::U8,
                                item: item @ (Scalar::I32 | Scalar::U32),
                            },
                        ) => read_faces_fast(&mut src, el, item, &mut out)?,
                        _ => read_faces(&mut src, el, k, g, &mut out)?,
                    },
                    Role::Strips(k) => read_strips(&mut src, el, k, &mut out)?,
                    Role::Skip => match el.fixed_stride() {
                        Some(stride) => {
                            let len = usize::try_from(el.count)
                                .ok()
                                .and_then(|c| c.checked_mul(stride));
                            match len.and_then(|l| src.take(l).ok()) {
                                Some(_) => {}
                                None => {
                                    return Err(ctx.err(
                                        format!(
                                            "{} {}",
                                            el.name,
                                            (body.len() - src.pos) / stride.max(1)
                                        ),
                                        "unexpected end of file",
                                    ));
                                }
                            }
                        }
                        None => skip_element(&mut src, el, &out)?,
                    },
                }
            }
        }
    }
    // Faces from tristrips (or a second face element without groups) get group 0.
    let groups = out.groups.map(|mut g| {
        g.resize(out.faces.len(), 0);
        g
    });
    Ok(Mesh {
        positions: out.positions,
        faces: out.faces,
        normals: out.normals,
        groups,
    })
}
