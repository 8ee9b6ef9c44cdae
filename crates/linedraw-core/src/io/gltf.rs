//! glTF 2.0 reader: `.gltf` (JSON, with external or base64 `data:` buffers) and `.glb`.
//!
//! What is read: every triangle primitive (`TRIANGLES`, `TRIANGLE_STRIP`, `TRIANGLE_FAN`, the
//! last two unrolled by the specification's rules) of every mesh placed by the nodes of the
//! default scene (`scene`, else scene 0, else every root node when the file has no scene).
//! `POINTS` and `LINES*` primitives are skipped with a note. Node transforms (`matrix`, or
//! `translation` · `rotation` · `scale`) are composed down the hierarchy in `f64` and applied to
//! the `f32` positions, which are rounded back to `f32`; a transform with a negative
//! determinant (a mirror) has its triangles' corners swapped so that they stay counter-clockwise
//! seen from outside. A mesh placed by several nodes, or by `EXT_mesh_gpu_instancing`, is
//! expanded once per placement. A skinned mesh is drawn in its bind pose: its positions as
//! stored, without its node's transform (the specification ignores that transform for skinned
//! meshes, and in the bind pose the joint matrices are the identity). Morph targets are ignored
//! (the base shape is drawn).
//!
//! glTF splits vertices at every UV or normal seam, which would cut contours there, so all
//! positions are welded by exact position after their transforms (`io/weld.rs`), numbered in
//! order of first appearance (every vertex of each placement's POSITION accessors, in accessor
//! order; unreferenced vertices are kept, as the other readers keep them). Each
//! material is a face group ([`Mesh::groups`], ids by first appearance; primitives without a
//! material share one group), set only when there is more than one group.
//!
//! Nothing is trusted before it is checked: the GLB container, every index into the JSON's
//! arrays, each accessor's offset, stride and count against its buffer view and buffer (with
//! checked `u64` arithmetic, before anything is allocated), component types, every vertex index
//! and every coordinate (NaN and infinities are refused). Errors name the file and the GLB
//! chunk, JSON line, accessor (and row), buffer view, buffer (and URI), node, mesh and
//! primitive concerned. Draco and meshopt compressed data are refused, naming the extension.
//! Positions (and instancing's columns) stored as 8- or 16-bit integers by
//! `KHR_mesh_quantization` are converted to `f32` by that extension's rules; the node
//! transforms that undo the quantization's scale and offset apply as to any mesh.
//! The `gltf` crate parses the JSON only (`gltf::json`); its document wrapper and its
//! validation index arrays without checks, so they are not used.

use super::weld::Welder;
use super::{Ctx, FileBytes, GltfStats, LoadReport, trim_start};
use crate::error::LoadError;
use crate::mesh::Mesh;
use glam::{DMat4, DQuat, DVec3, Vec3};
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;
use gltf::json::{self, Accessor};
use std::borrow::Cow;
use std::collections::{HashMap, HashSet};
use std::io::Read;
use std::path::Path;
use std::rc::Rc;

/// At most this many vertices before welding, summed over every placed primitive: a small
/// file that places a large mesh many times must not run for hours.
const MAX_VERTICES: u64 = 1 << 28;

/// At most this many triangles after instancing (3 GiB of faces).
const MAX_TRIANGLES: u64 = 1 << 28;

/// At most this many elements in an accessor that has no buffer view (zeros plus sparse
/// values): such a count is backed by no bytes.
const MAX_UNBACKED: u64 = 1 << 24;

/// Extensions that compress geometry, which this reader does not decode.
const COMPRESSION: [&str; 3] = [
    "KHR_draco_mesh_compression",
    "EXT_meshopt_compression",
    "KHR_meshopt_compression",
];

/// The GPU instancing extension, expanded into one placement per instance.
const INSTANCING: &str = "EXT_mesh_gpu_instancing";

/// The extension that lets vertex attributes (and instancing's columns) be stored as 8- and
/// 16-bit integers, normalized or not, decoded here to `f32` by the specification's rules.
const QUANTIZATION: &str = "KHR_mesh_quantization";

/// Whether the bytes look like glTF: the GLB magic `glTF`, or a JSON object with an `"asset"`
/// key in its first 64 KiB.
pub(super) fn looks_like_gltf(bytes: &[u8]) -> bool {
    if bytes.starts_with(b"glTF") {
        return true;
    }
    let text = trim_start(strip_bom(bytes));
    let head = &text[..text.len().min(1 << 16)];
    text.starts_with(b"{") && head.windows(7).any(|w| w == b"\"asset\"")
}

fn strip_bom(b: &[u8]) -> &[u8] {
    b.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(b)
}

/// Reads a glTF or GLB file held in memory; external buffers are looked up next to
/// `ctx.path`.
pub(super) fn parse(bytes: &[u8], ctx: Ctx) -> Result<(Mesh, LoadReport), LoadError> {
    let (json_bytes, bin) = if bytes.starts_with(b"glTF") {
        split_glb(bytes, ctx)?
    } else {
        (bytes, None)
    };
    // Some exporters pad the GLB JSON chunk with NULs instead of spaces.
    let json_bytes = json_bytes.strip_suffix(b"\0").map_or(json_bytes, |j| {
        let n = j.iter().rev().take_while(|&&c| c == 0).count();
        &j[..j.len() - n]
    });
    let root: json::Root = json::deserialize::from_slice(strip_bom(json_bytes))
        .map_err(|e| ctx.err("JSON", format!("not valid glTF JSON: {e}")))?;
    let mut reader = Reader {
        root: &root,
        ctx,
        bin,
        buffers: root.buffers.iter().map(|_| None).collect(),
        notes: Vec::new(),
    };
    reader.read()
}

// ---------------------------------------------------------------------------------------------
// The GLB container.

/// The JSON chunk and the BIN chunk (if any) of a GLB file.
fn split_glb<'a>(bytes: &'a [u8], ctx: Ctx) -> Result<(&'a [u8], Option<&'a [u8]>), LoadError> {
    let u32_at = |b: &[u8], o: usize| {
        b.get(o..o + 4)
            .map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
    };
    let (Some(version), Some(length)) = (u32_at(bytes, 4), u32_at(bytes, 8)) else {
        return Err(ctx.err(
            "GLB header",
            format!("truncated: {} bytes, the header needs 12", bytes.len()),
        ));
    };
    if version != 2 {
        return Err(ctx.err(
            "GLB header",
            format!("GLB version {version} (only version 2 is supported)"),
        ));
    }
    let length = length as usize;
    if length < 12 {
        return Err(ctx.err(
            "GLB header",
            format!("declared length {length} is less than the 12-byte header"),
        ));
    }
    if length > bytes.len() {
        return Err(ctx.err(
            "GLB header",
            format!(
                "truncated: the header declares {length} bytes but the file has {}",
                bytes.len()
            ),
        ));
    }
    let body = &bytes[12..length];
    let mut pos = 0usize;
    let mut json = None;
    let mut bin = None;
    let mut k = 0usize;
    while pos < body.len() {
        let rest = &body[pos..];
        let (Some(clen), Some(ty)) = (u32_at(rest, 0), rest.get(4..8)) else {
            return Err(ctx.err(
                format!("GLB chunk {k}"),
                format!(
                    "truncated chunk header: {} bytes left, a chunk header needs 8",
                    rest.len()
                ),
            ));
        };
        let name = match ty {
            b"JSON" => "JSON",
            b"BIN\0" => "BIN",
            _ => "unknown type",
        };
        let clen = clen as usize;
        let Some(data) = rest.get(8..8 + clen) else {
            return Err(ctx.err(
                format!("GLB chunk {k} ({name})"),
                format!(
                    "truncated: the chunk declares {clen} bytes but only {} remain",
                    rest.len() - 8
                ),
            ));
        };
        match (k, ty) {
            (0, b"JSON") => json = Some(data),
            (0, _) => {
                return Err(ctx.err(
                    "GLB chunk 0",
                    format!("the first chunk must be JSON, found {}", show_tag(ty)),
                ));
            }
            (1, b"BIN\0") => bin = Some(data),
            // Further or unknown chunks are ignored, as the specification asks.
            _ => {}
        }
        pos += 8 + clen;
        k += 1;
    }
    match json {
        Some(j) => Ok((j, bin)),
        None => Err(ctx.err("GLB chunk 0", "missing: the file has no JSON chunk")),
    }
}

/// A 4-byte chunk tag for a message: text when printable, else hex.
fn show_tag(t: &[u8]) -> String {
    if t.iter().all(|c| c.is_ascii_graphic()) {
        format!("'{}'", String::from_utf8_lossy(t))
    } else {
        format!(
            "0x{}",
            t.iter().map(|b| format!("{b:02x}")).collect::<String>()
        )
    }
}

// ---------------------------------------------------------------------------------------------
// Buffers, URIs.

/// A URI shortened for messages (data URIs can be megabytes long).
fn show_uri(uri: &str) -> String {
    if uri.chars().count() > 60 {
        format!("'{}...'", uri.chars().take(60).collect::<String>())
    } else {
        format!("'{uri}'")
    }
}

/// Decodes standard base64 (`A-Z a-z 0-9 + /`, optional `=` padding).
fn decode_base64(s: &[u8]) -> Result<Vec<u8>, String> {
    let s = s
        .strip_suffix(b"==")
        .or_else(|| s.strip_suffix(b"="))
        .unwrap_or(s);
    let mut out = Vec::with_capacity(s.len() / 4 * 3 + 3);
    let mut acc = 0u32;
    let mut bits = 0u32;
    for (i, &c) in s.iter().enumerate() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => {
                return Err(format!(
                    "bad base64 character {:?} at offset {i}",
                    char::from(c)
                ));
            }
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    if bits >= 6 {
        return Err("truncated base64 data".into());
    }
    Ok(out)
}

/// Decodes `%XX` escapes of a relative URI into a path string.
fn percent_decode(uri: &str) -> Result<String, String> {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok());
            match hex {
                Some(v) => out.push(v),
                None => return Err(format!("bad percent escape at offset {i}")),
            }
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| "percent escapes decode to invalid UTF-8".to_string())
}

/// Whether a URI starts with a scheme (`http:`, `file:`, ...).
fn has_scheme(uri: &str) -> bool {
    let Some(colon) = uri.find(':') else {
        return false;
    };
    let scheme = &uri[..colon];
    scheme
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic())
        && scheme
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
}

// ---------------------------------------------------------------------------------------------
// The reader.

/// An accessor's rows decoded, shared by every placement of the primitives that use it.
type Rows<T> = Rc<Vec<T>>;

struct Reader<'a> {
    root: &'a json::Root,
    ctx: Ctx<'a>,
    /// The GLB BIN chunk.
    bin: Option<&'a [u8]>,
    /// Each buffer's bytes (its declared byteLength), once resolved.
    buffers: Vec<Option<BufferBytes<'a>>>,
    notes: Vec<String>,
}

/// A buffer's bytes, its declared byteLength of them: the GLB BIN chunk's, a data URI's decoded,
/// or a file's ([`FileBytes`]: mapped where it is large).
enum BufferBytes<'a> {
    /// Part of the GLB BIN chunk or a decoded data URI.
    Memory(Cow<'a, [u8]>),
    /// The first `.1` bytes of an external file (all of it where it is shorter, which
    /// [`Reader::resolve`] refuses).
    File(FileBytes, usize),
}

impl std::ops::Deref for BufferBytes<'_> {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        match self {
            BufferBytes::Memory(m) => m,
            BufferBytes::File(f, len) => &f[..(*len).min(f.len())],
        }
    }
}

/// One placement of a mesh: the mesh, the node placing it and the transform to apply.
struct Placement {
    mesh: usize,
    node: usize,
    transform: DMat4,
}

impl<'a> Reader<'a> {
    fn err(&self, location: impl std::fmt::Display, message: impl std::fmt::Display) -> LoadError {
        self.ctx.err(location, message)
    }

    fn read(&mut self) -> Result<(Mesh, LoadReport), LoadError> {
        let root = self.root;
        let version = &root.asset.version;
        if !version.starts_with("2.") {
            return Err(self.err(
                "asset",
                format!("glTF version '{version}' is not supported (only 2.x)"),
            ));
        }
        for ext in &root.extensions_required {
            if COMPRESSION.contains(&ext.as_str()) {
                return Err(self.err(
                    "extensionsRequired",
                    format!("the file is compressed with {ext}, which linedraw does not decode"),
                ));
            }
            if ext != INSTANCING && ext != QUANTIZATION {
                self.notes.push(format!(
                    "required extension {ext} is not supported and was ignored"
                ));
            }
        }
        let placements = self.placements()?;
        self.assemble(&placements)
    }

    /// Every mesh placement of the default scene, in depth-first node order.
    fn placements(&mut self) -> Result<Vec<Placement>, LoadError> {
        let root = self.root;
        let nodes = &root.nodes;
        // The hierarchy must be a forest: every child exists and has one parent.
        let mut parent: Vec<Option<usize>> = vec![None; nodes.len()];
        for (i, n) in nodes.iter().enumerate() {
            for c in n.children.iter().flatten() {
                let c = c.value();
                if c >= nodes.len() {
                    return Err(self.err(
                        format!("node {i}"),
                        format!("child {c} does not exist ({} nodes)", nodes.len()),
                    ));
                }
                if let Some(p) = parent[c] {
                    return Err(self.err(
                        format!("node {c}"),
                        format!("has two parents, nodes {p} and {i} (glTF nodes form trees)"),
                    ));
                }
                parent[c] = Some(i);
            }
        }
        let roots: Vec<usize> = match (root.scene, root.scenes.first()) {
            (Some(s), _) => {
                let s = s.value();
                let Some(scene) = root.scenes.get(s) else {
                    return Err(self.err(
                        "scene",
                        format!(
                            "default scene {s} does not exist ({} scenes)",
                            root.scenes.len()
                        ),
                    ));
                };
                self.scene_nodes(s, scene)?
            }
            (None, Some(scene)) => self.scene_nodes(0, scene)?,
            (None, None) => (0..nodes.len()).filter(|&n| parent[n].is_none()).collect(),
        };
        let mut out = Vec::new();
        // The root ordinal that last visited each node: a node seen twice from one root is on
        // a cycle.
        let mut seen = vec![usize::MAX; nodes.len()];
        for (k, &r) in roots.iter().enumerate() {
            let mut stack = vec![(r, DMat4::IDENTITY)];
            while let Some((n, above)) = stack.pop() {
                if seen[n] == k {
                    return Err(self.err(
                        format!("node {n}"),
                        "is its own ancestor (a cycle in the node hierarchy)",
                    ));
                }
                seen[n] = k;
                let node = &nodes[n];
                let global = above * self.local_transform(n, node)?;
                if let Some(m) = node.mesh {
                    self.place(n, node, m.value(), global, &mut out)?;
                }
                for c in node.children.iter().flatten().rev() {
                    stack.push((c.value(), global));
                }
            }
        }
        Ok(out)
    }

    /// The root nodes of scene `s`, checked.
    fn scene_nodes(&self, s: usize, scene: &json::Scene) -> Result<Vec<usize>, LoadError> {
        scene
            .nodes
            .iter()
            .map(|n| {
                let n = n.value();
                if n < self.root.nodes.len() {
                    Ok(n)
                } else {
                    Err(self.err(
                        format!("scene {s}"),
                        format!("node {n} does not exist ({} nodes)", self.root.nodes.len()),
                    ))
                }
            })
            .collect()
    }

    /// A node's own transform: its `matrix` (column-major), else T · R · S.
    fn local_transform(&self, n: usize, node: &json::Node) -> Result<DMat4, LoadError> {
        let m = match node.matrix {
            Some(m) => DMat4::from_cols_array(&m.map(f64::from)),
            None => {
                let t = DVec3::from_array(node.translation.unwrap_or([0.0; 3]).map(f64::from));
                let s = DVec3::from_array(node.scale.unwrap_or([1.0; 3]).map(f64::from));
                let r = self
                    .rotation(node.rotation.map_or([0.0, 0.0, 0.0, 1.0], |q| q.0), || {
                        format!("node {n}")
                    })?;
                DMat4::from_scale_rotation_translation(s, r, t)
            }
        };
        if !m.is_finite() {
            return Err(self.err(format!("node {n}"), "non-finite transform"));
        }
        Ok(m)
    }

    /// A rotation quaternion `[x, y, z, w]`, normalised (an error if it is zero or not finite).
    fn rotation(&self, q: [f32; 4], at: impl Fn() -> String) -> Result<DQuat, LoadError> {
        let q = DQuat::from_array(q.map(f64::from));
        let len = q.length();
        if !(len.is_finite() && len > 0.0) {
            return Err(self.err(
                at(),
                format!("rotation {q} is not a valid quaternion (length {len})"),
            ));
        }
        Ok(q / len)
    }

    /// Records the placements of mesh `m` by node `n` whose global transform is `global`.
    fn place(
        &mut self,
        n: usize,
        node: &json::Node,
        m: usize,
        global: DMat4,
        out: &mut Vec<Placement>,
    ) -> Result<(), LoadError> {
        if m >= self.root.meshes.len() {
            return Err(self.err(
                format!("node {n}"),
                format!(
                    "mesh {m} does not exist ({} meshes)",
                    self.root.meshes.len()
                ),
            ));
        }
        let transform = match node.skin {
            Some(s) if s.value() >= self.root.skins.len() => {
                return Err(self.err(
                    format!("node {n}"),
                    format!(
                        "skin {} does not exist ({} skins)",
                        s.value(),
                        self.root.skins.len()
                    ),
                ));
            }
            Some(_) => {
                self.notes.push(format!(
                    "node {n}: skinned mesh {m} drawn in its bind pose (the node's transform \
                     is ignored, as the glTF specification asks)"
                ));
                DMat4::IDENTITY
            }
            None => global,
        };
        let instancing = node
            .extensions
            .as_ref()
            .and_then(|e| e.others.get(INSTANCING));
        match instancing {
            None => out.push(Placement {
                mesh: m,
                node: n,
                transform,
            }),
            Some(ext) => {
                for t in self.instances(n, ext)? {
                    out.push(Placement {
                        mesh: m,
                        node: n,
                        transform: transform * t,
                    });
                }
            }
        }
        Ok(())
    }

    /// The per-instance transforms of `EXT_mesh_gpu_instancing` on node `n`.
    fn instances(&mut self, n: usize, ext: &json::Value) -> Result<Vec<DMat4>, LoadError> {
        let at = format!("node {n} {INSTANCING}");
        let Some(attrs) = ext.get("attributes").and_then(|a| a.as_object()) else {
            return Err(self.err(at, "has no 'attributes' object"));
        };
        let mut columns: [Option<Vec<f32>>; 3] = [None, None, None];
        for (k, (name, ty)) in [
            ("TRANSLATION", Type::Vec3),
            ("ROTATION", Type::Vec4),
            ("SCALE", Type::Vec3),
        ]
        .into_iter()
        .enumerate()
        {
            if let Some(v) = attrs.get(name) {
                let Some(a) = v.as_u64().and_then(|a| usize::try_from(a).ok()) else {
                    return Err(self.err(&at, format!("{name} is not an accessor index")));
                };
                let role = format!("{name} of node {n}");
                columns[k] = Some(self.floats(a, ty, &role)?);
            }
        }
        let counts: Vec<usize> = columns
            .iter()
            .zip([3, 4, 3])
            .filter_map(|(c, w)| c.as_ref().map(|c| c.len() / w))
            .collect();
        let Some(&count) = counts.first() else {
            return Err(self.err(at, "names no TRANSLATION, ROTATION or SCALE accessor"));
        };
        if counts.iter().any(|&c| c != count) {
            return Err(self.err(
                at,
                format!("its accessors have different counts {counts:?}"),
            ));
        }
        let [t, r, s] = &columns;
        (0..count)
            .map(|i| {
                let v3 = |c: &Option<Vec<f32>>, d: f64| {
                    c.as_ref().map_or(DVec3::splat(d), |c| {
                        DVec3::new(c[3 * i] as f64, c[3 * i + 1] as f64, c[3 * i + 2] as f64)
                    })
                };
                let q = match r {
                    Some(r) => self
                        .rotation([r[4 * i], r[4 * i + 1], r[4 * i + 2], r[4 * i + 3]], || {
                            format!("{at} instance {i}")
                        })?,
                    None => DQuat::IDENTITY,
                };
                Ok(DMat4::from_scale_rotation_translation(
                    v3(s, 1.0),
                    q,
                    v3(t, 0.0),
                ))
            })
            .collect()
    }

    /// The triangles of every placement, welded, with material groups.
    fn assemble(&mut self, placements: &[Placement]) -> Result<(Mesh, LoadReport), LoadError> {
        let root = self.root;
        let mut positions_cache: HashMap<usize, Rows<Vec3>> = HashMap::new();
        let mut indices_cache: HashMap<usize, (Rows<u32>, u32)> = HashMap::new();
        let mut primitives: HashSet<(usize, usize)> = HashSet::new();
        let mut skipped: HashSet<(usize, usize)> = HashSet::new();
        let mut weld = Welder::new(0);
        let mut faces: Vec<[u32; 3]> = Vec::new();
        let mut groups: Vec<u32> = Vec::new();
        let mut group_ids: HashMap<Option<usize>, u32> = HashMap::new();
        let mut before_weld = 0u64;
        for pl in placements {
            let mesh = &root.meshes[pl.mesh];
            let flip = pl.transform.determinant() < 0.0;
            // Per POSITION accessor of this placement: its vertices' welded indices.
            let mut maps: Vec<(usize, Vec<u32>)> = Vec::new();
            for (p, prim) in mesh.primitives.iter().enumerate() {
                let at = format!("mesh {} primitive {p}", pl.mesh);
                if let Some(ext) = prim
                    .extensions
                    .as_ref()
                    .and_then(|e| COMPRESSION.iter().find(|c| e.others.contains_key(**c)))
                {
                    return Err(self.err(
                        at,
                        format!("compressed with {ext}, which linedraw does not decode"),
                    ));
                }
                let mode = match prim.mode {
                    Checked::Valid(m) => m,
                    Checked::Invalid => return Err(self.err(at, "unknown primitive mode")),
                };
                let skip = match mode {
                    Mode::Points => Some("POINTS"),
                    Mode::Lines => Some("LINES"),
                    Mode::LineLoop => Some("LINE_LOOP"),
                    Mode::LineStrip => Some("LINE_STRIP"),
                    Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan => None,
                };
                if let Some(name) = skip {
                    if skipped.insert((pl.mesh, p)) {
                        self.notes
                            .push(format!("{at}: {name} skipped (only triangles are drawn)"));
                    }
                    continue;
                }
                if primitives.insert((pl.mesh, p))
                    && prim.targets.as_ref().is_some_and(|t| !t.is_empty())
                {
                    self.notes.push(format!(
                        "{at}: morph targets ignored (the base shape is drawn)"
                    ));
                }
                let Some(pa) = prim.attributes.get(&Checked::Valid(Semantic::Positions)) else {
                    return Err(self.err(at, "has no POSITION attribute"));
                };
                let pa = pa.value();
                let positions = match positions_cache.get(&pa) {
                    Some(p) => p.clone(),
                    None => {
                        let p = Rc::new(self.positions(pa, &format!("POSITION of {at}"))?);
                        positions_cache.insert(pa, p.clone());
                        p
                    }
                };
                let nv = positions.len();
                let corners: Rows<u32> = match prim.indices {
                    Some(ia) => {
                        let ia = ia.value();
                        let (rows, max) = match indices_cache.get(&ia) {
                            Some(c) => c.clone(),
                            None => {
                                let rows = self.indices(ia, &format!("indices of {at}"))?;
                                let max = rows.iter().copied().max().unwrap_or(0);
                                let c = (Rc::new(rows), max);
                                indices_cache.insert(ia, c.clone());
                                c
                            }
                        };
                        if !rows.is_empty() && max as usize >= nv {
                            let (row, v) = rows
                                .iter()
                                .enumerate()
                                .find(|&(_, &v)| v as usize >= nv)
                                .map_or((0, max), |(r, &v)| (r, v));
                            return Err(self.err(
                                format!("accessor {ia}"),
                                format!(
                                    "row {row}: index {v} out of range (the POSITION accessor \
                                     {pa} of {at} has {nv} vertices)"
                                ),
                            ));
                        }
                        rows
                    }
                    None => Rc::new((0..nv as u32).collect()),
                };
                let tris = self.triangles(mode, &corners, &at)?;
                if (faces.len() + tris.len()) as u64 > MAX_TRIANGLES {
                    return Err(self.err(
                        "scene",
                        format!("the scene places more than {MAX_TRIANGLES} triangles"),
                    ));
                }
                // The welded index of each vertex of the POSITION accessor, once per placement
                // (primitives of one mesh often share their vertices).
                let map: &[u32] = match maps.iter().position(|(a, _)| *a == pa) {
                    Some(k) => &maps[k].1,
                    None => {
                        before_weld += nv as u64;
                        if before_weld > MAX_VERTICES {
                            return Err(self.err(
                                "scene",
                                format!(
                                    "the scene places more than {MAX_VERTICES} vertices (before \
                                     welding)"
                                ),
                            ));
                        }
                        let mut map = Vec::with_capacity(nv);
                        for (i, &q) in positions.iter().enumerate() {
                            let w = pl.transform.transform_point3(q.as_dvec3()).as_vec3();
                            if !w.is_finite() {
                                return Err(self.err(
                                    format!("node {}", pl.node),
                                    format!(
                                        "vertex {i} of accessor {pa} ({at}) is not finite after \
                                         the node's transform: ({}, {}, {})",
                                        w.x, w.y, w.z
                                    ),
                                ));
                            }
                            map.push(weld.index(w));
                        }
                        maps.push((pa, map));
                        &maps[maps.len() - 1].1
                    }
                };
                let material = match prim.material {
                    Some(mi) if mi.value() >= root.materials.len() => {
                        return Err(self.err(
                            at,
                            format!(
                                "material {} does not exist ({} materials)",
                                mi.value(),
                                root.materials.len()
                            ),
                        ));
                    }
                    mi => mi.map(|m| m.value()),
                };
                let next = group_ids.len() as u32;
                let g = *group_ids.entry(material).or_insert(next);
                faces.reserve(tris.len());
                for [a, b, c] in tris {
                    let (a, b, c) = (map[a as usize], map[b as usize], map[c as usize]);
                    faces.push(if flip { [a, c, b] } else { [a, b, c] });
                }
                groups.resize(faces.len(), g);
            }
        }
        let stats = GltfStats {
            primitives: primitives.len(),
            instances: placements.len(),
            materials: group_ids.keys().filter(|m| m.is_some()).count(),
            vertices_before_weld: before_weld as usize,
            vertices_after_weld: weld.len(),
            skipped_primitives: skipped.len(),
        };
        let mut mesh = Mesh::new(weld.into_positions(), faces);
        if group_ids.len() > 1 {
            mesh.groups = Some(groups);
        }
        let report = LoadReport {
            notes: std::mem::take(&mut self.notes),
            gltf: Some(stats),
        };
        Ok((mesh, report))
    }

    /// The triangles of a primitive from its corner list (indices into its vertices).
    fn triangles(&self, mode: Mode, c: &[u32], at: &str) -> Result<Vec<[u32; 3]>, LoadError> {
        let n = c.len();
        Ok(match mode {
            Mode::TriangleStrip => (0..n.saturating_sub(2))
                .map(|i| {
                    if i % 2 == 0 {
                        [c[i], c[i + 1], c[i + 2]]
                    } else {
                        [c[i], c[i + 2], c[i + 1]]
                    }
                })
                .collect(),
            Mode::TriangleFan => (0..n.saturating_sub(2))
                .map(|i| [c[i + 1], c[i + 2], c[0]])
                .collect(),
            _ => {
                if !n.is_multiple_of(3) {
                    return Err(self.err(
                        at,
                        format!("TRIANGLES with {n} vertices, not a multiple of 3"),
                    ));
                }
                c.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect()
            }
        })
    }

    /// The accessor `a`, checked to exist.
    fn accessor(&self, a: usize, role: &str) -> Result<&'a Accessor, LoadError> {
        self.root.accessors.get(a).ok_or_else(|| {
            self.err(
                format!("accessor {a}"),
                format!(
                    "does not exist ({} accessors), named as {role}",
                    self.root.accessors.len()
                ),
            )
        })
    }

    /// A `POSITION` accessor's rows: FLOAT VEC3, every coordinate finite.
    fn positions(&mut self, a: usize, role: &str) -> Result<Vec<Vec3>, LoadError> {
        let f = self.floats(a, Type::Vec3, role)?;
        let rows: Vec<Vec3> = f
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect();
        if let Some((i, p)) = rows.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(self.err(
                format!("accessor {a}"),
                format!(
                    "row {i} ({role}) has a non-finite coordinate ({}, {}, {})",
                    p.x, p.y, p.z
                ),
            ));
        }
        Ok(rows)
    }

    /// Whether the file declares [`QUANTIZATION`] (in `extensionsUsed` or
    /// `extensionsRequired`).
    fn quantized(&self) -> bool {
        let root = self.root;
        (root.extensions_used.iter()).any(|e| e == QUANTIZATION)
            || (root.extensions_required.iter()).any(|e| e == QUANTIZATION)
    }

    /// A FLOAT accessor of type `ty`, its components flattened row by row; where the file
    /// declares `KHR_mesh_quantization`, also BYTE, UNSIGNED_BYTE, SHORT or UNSIGNED_SHORT
    /// components, converted as the specification says (normalized: `c / 127`, `c / 255`,
    /// `c / 32767`, `c / 65535`, the signed ones no less than −1; else the integer's value).
    fn floats(&mut self, a: usize, ty: Type, role: &str) -> Result<Vec<f32>, LoadError> {
        let acc = self.accessor(a, role)?;
        let at = format!("accessor {a}");
        let (ct, t) = self.kind(a, acc, role)?;
        let integer = matches!(
            ct,
            ComponentType::I8 | ComponentType::U8 | ComponentType::I16 | ComponentType::U16
        );
        if t != ty || !(ct == ComponentType::F32 || integer && self.quantized()) {
            let hint = if integer && t == ty {
                format!(" (integer components need {QUANTIZATION} in extensionsUsed)")
            } else {
                String::new()
            };
            return Err(self.err(
                at,
                format!(
                    "{role} must be FLOAT {}, found {} {}{hint}",
                    type_name(ty),
                    component_name(ct),
                    type_name(t)
                ),
            ));
        }
        if acc.normalized && ct == ComponentType::F32 {
            return Err(self.err(at, format!("{role}: a FLOAT accessor cannot be normalized")));
        }
        let size = match ct {
            ComponentType::I8 | ComponentType::U8 => 1,
            ComponentType::I16 | ComponentType::U16 => 2,
            _ => 4,
        };
        let raw = self.packed(a, acc, size * components(ty), role)?;
        Ok(dequantize(&raw, ct, acc.normalized))
    }

    /// An index accessor's rows: SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT.
    fn indices(&mut self, a: usize, role: &str) -> Result<Vec<u32>, LoadError> {
        let acc = self.accessor(a, role)?;
        let (ct, t) = self.kind(a, acc, role)?;
        let size = match ct {
            ComponentType::U8 => 1,
            ComponentType::U16 => 2,
            ComponentType::U32 => 4,
            _ => 0,
        };
        if size == 0 || t != Type::Scalar {
            return Err(self.err(
                format!("accessor {a}"),
                format!(
                    "{role} must be SCALAR UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT, \
                     found {} {}",
                    component_name(ct),
                    type_name(t)
                ),
            ));
        }
        let raw = self.packed(a, acc, size, role)?;
        Ok(decode_uints(&raw, size))
    }

    /// An accessor's component type and element type, checked to be known.
    fn kind(
        &self,
        a: usize,
        acc: &Accessor,
        role: &str,
    ) -> Result<(ComponentType, Type), LoadError> {
        let at = || format!("accessor {a}");
        let ct = match acc.component_type {
            Checked::Valid(c) => c.0,
            Checked::Invalid => {
                return Err(self.err(at(), format!("{role}: unknown componentType")));
            }
        };
        let t = match acc.type_ {
            Checked::Valid(t) => t,
            Checked::Invalid => return Err(self.err(at(), format!("{role}: unknown type"))),
        };
        Ok((ct, t))
    }

    /// An accessor's elements of `elem` bytes each, packed (stride removed, sparse values
    /// substituted). Every offset, stride and count is checked against the bytes behind it
    /// before anything is allocated.
    fn packed(
        &mut self,
        a: usize,
        acc: &Accessor,
        elem: u64,
        role: &str,
    ) -> Result<Vec<u8>, LoadError> {
        let at = format!("accessor {a}");
        let count = acc.count.0;
        let Some(total) = count.checked_mul(elem) else {
            return Err(self.err(at, format!("{role}: count {count} is absurdly large")));
        };
        let mut out = match acc.buffer_view {
            Some(v) => {
                let v = v.value();
                let (bytes, stride) = self.view(v, &at)?;
                let stride = stride.unwrap_or(elem);
                let offset = acc.byte_offset.map_or(0, |o| o.0);
                let len = bytes.len() as u64;
                if stride < elem {
                    return Err(self.err(
                        at,
                        format!(
                            "{role}: bufferView {v}'s byteStride {stride} is less than the \
                             element size {elem}"
                        ),
                    ));
                }
                let end = match count {
                    0 => Some(offset),
                    _ => (count - 1)
                        .checked_mul(stride)
                        .and_then(|x| x.checked_add(offset))
                        .and_then(|x| x.checked_add(elem)),
                };
                if end.is_none_or(|e| e > len) {
                    return Err(self.err(
                        at,
                        format!(
                            "{role}: {count} elements of {elem} bytes at stride {stride} from \
                             byteOffset {offset} run past the end of bufferView {v} ({len} bytes)"
                        ),
                    ));
                }
                // Now `total <= len`: the allocation is backed by the file.
                let (offset, stride, elem) = (offset as usize, stride as usize, elem as usize);
                if stride == elem {
                    bytes[offset..offset + total as usize].to_vec()
                } else {
                    let mut out = Vec::with_capacity(total as usize);
                    for i in 0..count as usize {
                        let s = offset + i * stride;
                        out.extend_from_slice(&bytes[s..s + elem]);
                    }
                    out
                }
            }
            None => {
                if acc.sparse.is_none() {
                    return Err(self.err(
                        at,
                        format!("{role}: the accessor has neither a bufferView nor sparse values"),
                    ));
                }
                if count > MAX_UNBACKED {
                    return Err(self.err(
                        at,
                        format!(
                            "{role}: count {count} without a bufferView (more than \
                             {MAX_UNBACKED} zeros)"
                        ),
                    ));
                }
                vec![0u8; total as usize]
            }
        };
        if let Some(sp) = &acc.sparse {
            self.apply_sparse(a, sp, count, elem, role, &mut out)?;
        }
        Ok(out)
    }

    /// Substitutes an accessor's sparse values into its packed elements.
    fn apply_sparse(
        &mut self,
        a: usize,
        sp: &json::accessor::sparse::Sparse,
        count: u64,
        elem: u64,
        role: &str,
        out: &mut [u8],
    ) -> Result<(), LoadError> {
        let at = format!("accessor {a} sparse");
        let n = sp.count.0;
        if n > count {
            return Err(self.err(
                at,
                format!("{role}: sparse count {n} exceeds the accessor's count {count}"),
            ));
        }
        let isize = match sp.indices.component_type {
            Checked::Valid(c) => match c.0 {
                ComponentType::U8 => 1,
                ComponentType::U16 => 2,
                ComponentType::U32 => 4,
                _ => 0,
            },
            Checked::Invalid => 0,
        };
        if isize == 0 {
            return Err(self.err(
                at,
                format!(
                    "{role}: sparse indices must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT"
                ),
            ));
        }
        let iv = sp.indices.buffer_view.value();
        let ctx = self.ctx;
        let idx = {
            let (bytes, _) = self.view(iv, &at)?;
            let off = sp.indices.byte_offset.0;
            let Some(raw) = sub(bytes, off, n * isize) else {
                return Err(ctx.err(
                    at,
                    format!(
                        "{role}: {n} sparse indices from byteOffset {off} run past the end of \
                         bufferView {iv} ({} bytes)",
                        bytes.len()
                    ),
                ));
            };
            decode_uints(raw, isize)
        };
        let vv = sp.values.buffer_view.value();
        let (bytes, _) = self.view(vv, &at)?;
        let Some(values) = sub(bytes, sp.values.byte_offset.0, n * elem) else {
            let len = bytes.len();
            return Err(self.err(
                at,
                format!(
                    "{role}: {n} sparse values of {elem} bytes from byteOffset {} run past the \
                     end of bufferView {vv} ({len} bytes)",
                    sp.values.byte_offset.0
                ),
            ));
        };
        let values = values.to_vec();
        let e = elem as usize;
        for (k, &i) in idx.iter().enumerate() {
            if i as u64 >= count {
                return Err(self.err(
                    at,
                    format!("{role}: row {k}: sparse index {i} out of range (count {count})"),
                ));
            }
            let i = i as usize;
            out[i * e..(i + 1) * e].copy_from_slice(&values[k * e..(k + 1) * e]);
        }
        Ok(())
    }

    /// The bytes of buffer view `v` (checked against its buffer) and its byteStride, if any.
    fn view(&mut self, v: usize, at: &str) -> Result<(&[u8], Option<u64>), LoadError> {
        let root = self.root;
        let Some(view) = root.buffer_views.get(v) else {
            return Err(self.err(
                at,
                format!(
                    "bufferView {v} does not exist ({} buffer views)",
                    root.buffer_views.len()
                ),
            ));
        };
        let vat = format!("bufferView {v}");
        if let Some(ext) = view
            .extensions
            .as_ref()
            .and_then(|e| COMPRESSION.iter().find(|c| e.others.contains_key(**c)))
        {
            return Err(self.err(
                vat,
                format!("compressed with {ext}, which linedraw does not decode"),
            ));
        }
        let stride = view.byte_stride.map(|s| s.0 as u64);
        if let Some(s) = stride
            && (!(4..=252).contains(&s) || !s.is_multiple_of(4))
        {
            return Err(self.err(
                vat,
                format!("byteStride {s} is not a multiple of 4 from 4 to 252"),
            ));
        }
        let b = view.buffer.value();
        let off = view.byte_offset.map_or(0, |o| o.0);
        let len = view.byte_length.0;
        let ctx = self.ctx;
        let data = self.buffer(b, &vat)?;
        let have = data.len();
        match sub(data, off, len) {
            Some(d) => Ok((d, stride)),
            None => Err(ctx.err(
                vat,
                format!(
                    "byteOffset {off} + byteLength {len} runs past the end of buffer {b} \
                     ({have} bytes)"
                ),
            )),
        }
    }

    /// The bytes of buffer `b` (exactly its declared byteLength), resolved once.
    fn buffer(&mut self, b: usize, at: &str) -> Result<&[u8], LoadError> {
        let root = self.root;
        let Some(buf) = root.buffers.get(b) else {
            return Err(self.err(
                at,
                format!("buffer {b} does not exist ({} buffers)", root.buffers.len()),
            ));
        };
        if self.buffers[b].is_none() {
            let data = self.resolve(b, buf)?;
            self.buffers[b] = Some(data);
        }
        match &self.buffers[b] {
            Some(d) => Ok(d),
            None => Err(self.err(format!("buffer {b}"), "could not be resolved")),
        }
    }

    /// Reads buffer `b`: the GLB BIN chunk, a `data:` URI or a file next to the glTF file.
    fn resolve(&self, b: usize, buf: &json::Buffer) -> Result<BufferBytes<'a>, LoadError> {
        let declared = buf.byte_length.0;
        let (data, at): (BufferBytes<'a>, String) = match &buf.uri {
            None => match (b, self.bin) {
                (0, Some(bin)) => (
                    BufferBytes::Memory(Cow::Borrowed(bin)),
                    format!("buffer {b} (GLB BIN chunk)"),
                ),
                _ => {
                    return Err(self.err(
                        format!("buffer {b}"),
                        "has no uri and is not the GLB BIN chunk",
                    ));
                }
            },
            Some(uri) if uri.starts_with("data:") => {
                let at = format!("buffer {b} (data URI {})", show_uri(uri));
                let Some((head, payload)) = uri.split_once(',') else {
                    return Err(self.err(at, "data URI without a ','"));
                };
                if !head.ends_with(";base64") {
                    return Err(self.err(at, "only base64 data URIs are supported"));
                }
                let data = decode_base64(payload.as_bytes()).map_err(|m| self.err(&at, m))?;
                (BufferBytes::Memory(Cow::Owned(data)), at)
            }
            Some(uri) => {
                let at = format!("buffer {b} (uri {})", show_uri(uri));
                let file = self.external(uri, declared, &at)?;
                (BufferBytes::File(file, declared as usize), at)
            }
        };
        if (data.len() as u64) < declared {
            return Err(self.err(
                at,
                format!(
                    "{} bytes, shorter than the declared byteLength {declared}",
                    data.len()
                ),
            ));
        }
        Ok(match data {
            BufferBytes::Memory(Cow::Borrowed(d)) => {
                BufferBytes::Memory(Cow::Borrowed(&d[..declared as usize]))
            }
            BufferBytes::Memory(Cow::Owned(mut d)) => {
                d.truncate(declared as usize);
                BufferBytes::Memory(Cow::Owned(d))
            }
            file @ BufferBytes::File(..) => file,
        })
    }

    /// The file a relative URI names, at least its first `declared` bytes (its size checked
    /// first, so that a short file, a device or a pipe is an error, not a huge read): mapped
    /// whole where `declared` is [`FileBytes::MAP_FROM`] or more, else those bytes read.
    fn external(&self, uri: &str, declared: u64, at: &str) -> Result<FileBytes, LoadError> {
        if has_scheme(uri) {
            return Err(self.err(at, "only relative file URIs and data: URIs are supported"));
        }
        let rel = percent_decode(uri).map_err(|m| self.err(at, m))?;
        let dir = self.ctx.path.parent().unwrap_or(Path::new(""));
        let file = dir.join(rel);
        let cannot =
            |e: std::io::Error| self.err(at, format!("cannot read {}: {e}", file.display()));
        let f = std::fs::File::open(&file).map_err(cannot)?;
        let meta = f.metadata().map_err(cannot)?;
        if !meta.is_file() {
            return Err(self.err(at, format!("{} is not a regular file", file.display())));
        }
        if meta.len() < declared {
            return Err(self.err(
                at,
                format!(
                    "{} has {} bytes, shorter than the declared byteLength {declared}",
                    file.display(),
                    meta.len()
                ),
            ));
        }
        if declared >= FileBytes::MAP_FROM {
            // (A file cut short since its size was read is refused by `resolve`.)
            return FileBytes::from_file(f).map_err(cannot);
        }
        let mut data = Vec::with_capacity(declared as usize);
        f.take(declared).read_to_end(&mut data).map_err(cannot)?;
        Ok(FileBytes::Read(data))
    }
}

/// `len` bytes of `b` from `off`, if they are all there.
fn sub(b: &[u8], off: u64, len: u64) -> Option<&[u8]> {
    let end = off.checked_add(len)?;
    if end > b.len() as u64 {
        return None;
    }
    Some(&b[off as usize..end as usize])
}

/// Little-endian unsigned integers of `size` bytes (1, 2 or 4).
fn decode_uints(raw: &[u8], size: u64) -> Vec<u32> {
    match size {
        1 => raw.iter().map(|&b| b as u32).collect(),
        2 => raw
            .chunks_exact(2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]) as u32)
            .collect(),
        _ => raw
            .chunks_exact(4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect(),
    }
}

/// Components per element of an accessor type.
fn components(t: Type) -> u64 {
    match t {
        Type::Scalar => 1,
        Type::Vec2 => 2,
        Type::Vec3 => 3,
        Type::Vec4 | Type::Mat2 => 4,
        Type::Mat3 => 9,
        Type::Mat4 => 16,
    }
}

fn type_name(t: Type) -> &'static str {
    match t {
        Type::Scalar => "SCALAR",
        Type::Vec2 => "VEC2",
        Type::Vec3 => "VEC3",
        Type::Vec4 => "VEC4",
        Type::Mat2 => "MAT2",
        Type::Mat3 => "MAT3",
        Type::Mat4 => "MAT4",
    }
}

/// Little-endian components of type `ct` as `f32`: floats as they are, integers as
/// `KHR_mesh_quantization` converts them (normalized or not).
fn dequantize(raw: &[u8], ct: ComponentType, normalized: bool) -> Vec<f32> {
    let n = normalized;
    match ct {
        ComponentType::I8 => (raw.iter())
            .map(|&b| {
                let c = b as i8 as f32;
                if n { (c / 127.0).max(-1.0) } else { c }
            })
            .collect(),
        ComponentType::U8 => (raw.iter())
            .map(|&b| if n { b as f32 / 255.0 } else { b as f32 })
            .collect(),
        ComponentType::I16 => (raw.chunks_exact(2))
            .map(|b| {
                let c = i16::from_le_bytes([b[0], b[1]]) as f32;
                if n { (c / 32767.0).max(-1.0) } else { c }
            })
            .collect(),
        ComponentType::U16 => (raw.chunks_exact(2))
            .map(|b| {
                let c = u16::from_le_bytes([b[0], b[1]]) as f32;
                if n { c / 65535.0 } else { c }
            })
            .collect(),
        ComponentType::U32 => (raw.chunks_exact(4))
            .map(|b| {
                let c = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
                if n {
                    c as f32 / u32::MAX as f32
                } else {
                    c as f32
                }
            })
            .collect(),
        ComponentType::F32 => (raw.chunks_exact(4))
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect(),
    }
}

fn component_name(c: ComponentType) -> &'static str {
    match c {
        ComponentType::I8 => "BYTE",
        ComponentType::U8 => "UNSIGNED_BYTE",
        ComponentType::I16 => "SHORT",
        ComponentType::U16 => "UNSIGNED_SHORT",
        ComponentType::U32 => "UNSIGNED_INT",
        ComponentType::F32 => "FLOAT",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        // RFC 4648 section 10.
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(decode_base64(coded.as_bytes()).unwrap(), plain.as_bytes());
        }
        assert!(decode_base64(b"Zm9v!").is_err());
        assert!(decode_base64(b"Z").is_err());
    }

    #[test]
    fn percent_decoding_and_schemes() {
        assert_eq!(percent_decode("a%20b%2Fc.bin").unwrap(), "a b/c.bin");
        assert!(percent_decode("a%2").is_err());
        assert!(percent_decode("a%zz").is_err());
        assert!(has_scheme("http://x/y.bin"));
        assert!(has_scheme("file:///y.bin"));
        assert!(!has_scheme("y.bin"));
        assert!(!has_scheme("../a:b.bin"));
    }
}
