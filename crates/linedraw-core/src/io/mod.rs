//! Mesh file input and output: PLY, OBJ, OFF, STL and glTF 2.0 readers, and a binary PLY
//! writer.
//!
//! Every reader keeps the file's vertex and face order exactly: polygons with more than three
//! corners are fan-triangulated in place (`(v0,v1,v2), (v0,v2,v3), ...`), triangle strips are
//! unrolled in order, degenerate faces and unreferenced vertices are kept. Coordinates are the
//! file's own (object space, file units); nothing is scaled, centred or re-oriented. The one
//! exceptions are STL, which stores every triangle's corners separately, and glTF, which splits
//! vertices at every UV or normal seam: their vertices are welded by exact position and
//! numbered in order of first appearance (`weld.rs`). glTF files are scenes: their node
//! transforms are applied, so their positions are in the scene's frame (see [`Format::Gltf`]).
//!
//! Malformed input is an error ([`LoadError::Parse`]) naming the file and the element or line;
//! no input makes a reader panic or allocate much more than the file's own size.

use crate::error::LoadError;
use crate::memory;
use crate::mesh::Mesh;
use std::fmt::Display;
use std::path::Path;

mod gltf;
mod obj;
mod off;
mod ply;
mod stl;
mod weld;

/// A supported mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// Stanford PLY: `ascii`, `binary_little_endian` or `binary_big_endian` 1.0, with `face`
    /// and/or trimesh2 `tristrips` elements.
    Ply,
    /// Wavefront OBJ (`v` and `f` statements, and `usemtl`, `g`, `o` for face groups).
    Obj,
    /// Geomview OFF (`OFF`, `COFF`, `NOFF`, `STOFF` ... ASCII variants).
    Off,
    /// STL, ASCII or binary; vertices are welded by exact position.
    Stl,
    /// glTF 2.0, `.gltf` (JSON with external or base64 `data:` buffers) or `.glb`: the
    /// triangle primitives of the default scene with their node transforms applied (composed
    /// in `f64`, rounded to `f32`), instances expanded, skinned meshes in their bind pose,
    /// vertices welded by exact position, one face group per material. Units and axes are the
    /// file's (glTF: metres, +Y up).
    Gltf,
}

impl Format {
    /// The format named by the file's extension (`.ply`, `.obj`, `.off`, `.stl`, `.gltf`,
    /// `.glb`, any case).
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "ply" => Some(Format::Ply),
            "obj" => Some(Format::Obj),
            "off" => Some(Format::Off),
            "stl" => Some(Format::Stl),
            "gltf" | "glb" => Some(Format::Gltf),
            _ => None,
        }
    }

    /// The format the contents look like, for files without a known extension: `ply` magic
    /// line, GLB magic `glTF` or a JSON object with an `"asset"` key (glTF), binary STL whose
    /// size is exactly `84 + 50 n`, `OFF`-family keyword, text starting with `solid` (ASCII
    /// STL), or a line starting with `v ` (OBJ). `None` if none matches.
    pub fn detect(bytes: &[u8]) -> Option<Format> {
        if bytes.starts_with(b"ply\n") || bytes.starts_with(b"ply\r\n") {
            return Some(Format::Ply);
        }
        if gltf::looks_like_gltf(bytes) {
            return Some(Format::Gltf);
        }
        if stl::binary_size_matches(bytes) {
            return Some(Format::Stl);
        }
        if off::looks_like_off(bytes) {
            return Some(Format::Off);
        }
        if trim_start(bytes).starts_with(b"solid") && stl::looks_like_text(bytes) {
            return Some(Format::Stl);
        }
        if obj::looks_like_obj(bytes) {
            return Some(Format::Obj);
        }
        None
    }

    /// The usual file extension, lower case, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Ply => "ply",
            Format::Obj => "obj",
            Format::Off => "off",
            Format::Stl => "stl",
            Format::Gltf => "gltf",
        }
    }
}

/// What loading a file noticed besides the mesh itself.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LoadReport {
    /// Things the user may want to know, one sentence each: skipped primitives, ignored
    /// extensions, skinned meshes drawn in their bind pose, ... Empty for most files.
    pub notes: Vec<String>,
    /// The counts of a glTF scene; `None` for the other formats.
    pub gltf: Option<GltfStats>,
}

/// The counts of a glTF scene as loaded ([`Format::Gltf`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GltfStats {
    /// Distinct triangle primitives (mesh, primitive) drawn, each counted once however many
    /// times it is placed.
    pub primitives: usize,
    /// Mesh placements: one per node with a mesh, or per `EXT_mesh_gpu_instancing` instance.
    pub instances: usize,
    /// Distinct materials of the drawn primitives (primitives without one not counted).
    pub materials: usize,
    /// Vertices of every placed triangle primitive, before welding.
    pub vertices_before_weld: usize,
    /// Vertices after welding by exact position: the mesh's vertex count.
    pub vertices_after_weld: usize,
    /// Distinct `POINTS` and `LINES*` primitives skipped.
    pub skipped_primitives: usize,
}

/// Loads what a model argument names, for the command line and the viewer alike: a mesh file,
/// or `builtin:NAME` for a procedural shape ([`crate::mesh::shapes::BUILTIN_NAMES`]). Returns
/// a short name (the file stem or the shape's name) with the mesh.
///
/// A mesh whose loading and preparation would need more memory than is available
/// ([`crate::memory`]) is refused with [`LoadError::TooBig`]: before reading, where the
/// file's header declares its counts ([`header_counts`]), else right after loading.
pub fn load_spec(spec: &str) -> Result<(String, Mesh), LoadError> {
    load_spec_with_report(spec).map(|(name, mesh, _)| (name, mesh))
}

/// [`load_spec`], with what loading noticed ([`LoadReport`]; empty for built-in shapes).
pub fn load_spec_with_report(spec: &str) -> Result<(String, Mesh, LoadReport), LoadError> {
    use crate::mesh::shapes;
    if let Some(name) = spec.strip_prefix(BUILTIN_PREFIX) {
        let mesh = shapes::builtin(name).ok_or_else(|| LoadError::UnknownBuiltin {
            name: name.to_string(),
            expected: shapes::BUILTIN_NAMES.join(", "),
        })?;
        check_fits(Path::new(spec), &mesh)?;
        return Ok((name.to_string(), mesh, LoadReport::default()));
    }
    let path = Path::new(spec);
    // Before reading: a header that declares the counts (PLY, OFF, binary STL) is enough to
    // refuse a mesh that will not fit.
    header_fits(path)?;
    let (mesh, report) = load_with_report(path)?;
    check_fits(path, &mesh)?;
    let name = path
        .file_stem()
        .map_or_else(|| "model".into(), |s| s.to_string_lossy().into_owned());
    Ok((name, mesh, report))
}

/// The vertex and face counts the header of the file at `path` declares ([`header_counts`]),
/// once loading and preparing that many is known to fit in the memory available (else
/// [`LoadError::TooBig`]); `None` where the header declares no counts.
pub fn header_fits(path: &Path) -> Result<Option<(usize, usize)>, LoadError> {
    let Some((v, f, len)) = header_counts(path) else {
        return Ok(None);
    };
    let needed = memory::load_bytes(len, v, f).max(memory::prepare_bytes(v, f));
    memory::check(path, f, needed)?;
    Ok(Some((v, f)))
}

/// Refuses (as [`LoadError::TooBig`]) a loaded mesh whose preparation would not fit in the
/// memory available: the memory left with the mesh loaded, plus what the mesh holds (part of
/// the need already met; [`memory::check_holding`]).
fn check_fits(path: &Path, mesh: &Mesh) -> Result<(), LoadError> {
    let needed = memory::prepare_bytes(mesh.vertex_count(), mesh.face_count());
    memory::check_holding(path, mesh.face_count(), needed, mesh.heap_bytes())
}

/// The vertex and face counts a file's header declares, with the file's size: PLY (`element
/// vertex`, `element face` or `tristrips`), OFF (the counts line) and binary STL (its triangle
/// count; vertices taken as half the triangles, as welding leaves a closed mesh). Reads only
/// the first 64 KiB; `None` for other formats or an unreadable header (the loader then says
/// what is wrong).
pub fn header_counts(path: &Path) -> Option<(usize, usize, u64)> {
    use std::io::Read;
    let mut file = std::fs::File::open(path).ok()?;
    let len = file.metadata().ok()?.len();
    let mut head = Vec::with_capacity(64 << 10);
    file.by_ref().take(64 << 10).read_to_end(&mut head).ok()?;
    let text = String::from_utf8_lossy(&head);
    let format = Format::from_path(path).or_else(|| Format::detect(&head))?;
    let (v, f) = match format {
        Format::Ply => {
            let header = &text[..text.find("end_header")?];
            let count = |name: &str| {
                header.lines().find_map(|l| {
                    let mut w = l.split_whitespace();
                    (w.next() == Some("element") && w.next() == Some(name))
                        .then(|| w.next()?.parse::<usize>().ok())
                        .flatten()
                })
            };
            (
                count("vertex")?,
                count("face").or_else(|| count("tristrips"))?,
            )
        }
        Format::Off => {
            // The first words outside comments: the keyword, then the counts.
            let mut tokens = text
                .lines()
                .map(|l| l.split('#').next().unwrap_or(""))
                .flat_map(str::split_whitespace);
            let keyword = tokens.next()?;
            if !keyword.ends_with("OFF") {
                return None;
            }
            (tokens.next()?.parse().ok()?, tokens.next()?.parse().ok()?)
        }
        Format::Stl if stl::binary_size_matches_len(&head, len) => {
            let n = u32::from_le_bytes(head.get(80..84)?.try_into().ok()?) as usize;
            (n / 2, n)
        }
        _ => return None,
    };
    Some((v, f, len))
}

/// The prefix of a built-in shape's name in a model argument (`builtin:blob`).
pub const BUILTIN_PREFIX: &str = "builtin:";

/// The model that `linedraw render` and the viewer open when given none: the swirl, a
/// built-in shape whose drawing shows contours and suggestive contours together.
pub const DEFAULT_MODEL: &str = "builtin:swirl";

/// Loads a mesh file.
///
/// The whole file is read once: a regular file of [`FileBytes::MAP_FROM`] bytes or more through
/// a read-only memory map ([`FileBytes`]), any other (smaller, a pipe, a device) into memory.
/// The format is chosen by the extension (case-insensitive `.ply`, `.obj`, `.off`, `.stl`,
/// `.gltf`, `.glb`) or, when the extension is none of those, by the contents
/// ([`Format::detect`]). Positions are in the file's units and
/// frame (for glTF, the scene's: node transforms applied).
///
/// Errors: [`LoadError::Io`] if the file cannot be read, [`LoadError::UnknownFormat`] if no
/// format matches, [`LoadError::Parse`] (naming the element or line; for glTF the chunk,
/// accessor, buffer view, buffer or URI, node or primitive) if it is malformed, and
/// [`LoadError::NoFaces`] if it holds no triangles.
pub fn load(path: &Path) -> Result<Mesh, LoadError> {
    load_with_report(path).map(|(mesh, _)| mesh)
}

/// [`load`], with what loading noticed ([`LoadReport`]).
pub fn load_with_report(path: &Path) -> Result<(Mesh, LoadReport), LoadError> {
    let bytes = FileBytes::open(path).map_err(|source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let format = Format::from_path(path)
        .or_else(|| Format::detect(&bytes))
        .ok_or_else(|| LoadError::UnknownFormat {
            path: path.to_path_buf(),
        })?;
    load_bytes_with_report(&bytes, format, path)
}

/// The bytes of an input file: a read-only memory map of a regular file of
/// [`Self::MAP_FROM`] bytes or more, else the file read into memory.
///
/// A map costs no copy and no fresh memory: the parser reads the page cache's own pages. On a
/// virtual machine that hands freed memory back to its host (as this project's machines do,
/// Firecracker's free page reporting), every fresh page costs a fault in the host as well,
/// 1–3 ms a megabyte when it is touched by one thread: reading a 57 MB PLY file into a buffer
/// took 420–510 ms after the machine had been idle for a few seconds, 30–40 ms right after
/// another run. The map is private and read-only; as with any mapped input (ripgrep's, for
/// one), a file truncated by another program while it is being parsed can end the process
/// (SIGBUS), and one rewritten meanwhile can be read half old, half new. linedraw never
/// writes to its inputs.
pub enum FileBytes {
    /// A regular file, mapped.
    Mapped(memmap2::Mmap),
    /// Any other file, read.
    Read(Vec<u8>),
}

impl FileBytes {
    /// The smallest regular file mapped instead of read, bytes (below it a read costs less
    /// than setting up the map).
    pub const MAP_FROM: u64 = 1 << 20;

    /// The bytes of the file at `path`: mapped where it is a regular file of at least
    /// [`Self::MAP_FROM`] bytes (and the map succeeds), else read.
    pub fn open(path: &Path) -> std::io::Result<FileBytes> {
        Self::from_file(std::fs::File::open(path)?)
    }

    /// [`Self::open`] of a file already open (read from its current position where it is
    /// read).
    pub fn from_file(mut file: std::fs::File) -> std::io::Result<FileBytes> {
        use std::io::Read;
        let meta = file.metadata()?;
        if meta.is_file() && meta.len() >= Self::MAP_FROM {
            // SAFETY: a private read-only map of a file linedraw does not write; another
            // program changing the file meanwhile is the caveat the type's docs give.
            if let Ok(map) = unsafe { memmap2::MmapOptions::new().populate().map(&file) } {
                return Ok(FileBytes::Mapped(map));
            }
        }
        let mut bytes = Vec::with_capacity(meta.len().try_into().unwrap_or(0));
        file.read_to_end(&mut bytes)?;
        Ok(FileBytes::Read(bytes))
    }
}

impl std::ops::Deref for FileBytes {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        match self {
            FileBytes::Mapped(m) => m,
            FileBytes::Read(v) => v,
        }
    }
}

/// Parses a mesh held in memory in the given format; `path` is used in error messages and,
/// for glTF, to find external buffers (relative to its folder).
///
/// Same rules and errors as [`load`] (except `Io` and `UnknownFormat`).
pub fn load_bytes(bytes: &[u8], format: Format, path: &Path) -> Result<Mesh, LoadError> {
    load_bytes_with_report(bytes, format, path).map(|(mesh, _)| mesh)
}

/// [`load_bytes`], with what loading noticed ([`LoadReport`]).
pub fn load_bytes_with_report(
    bytes: &[u8],
    format: Format,
    path: &Path,
) -> Result<(Mesh, LoadReport), LoadError> {
    let ctx = Ctx { path };
    let plain = |m: Mesh| (m, LoadReport::default());
    let (mesh, report) = match format {
        Format::Ply => plain(ply::parse(bytes, ctx)?),
        Format::Obj => plain(obj::parse(bytes, ctx)?),
        Format::Off => plain(off::parse(bytes, ctx)?),
        Format::Stl => plain(stl::parse(bytes, ctx)?),
        Format::Gltf => gltf::parse(bytes, ctx)?,
    };
    if mesh.faces.is_empty() {
        return Err(LoadError::NoFaces {
            path: path.to_path_buf(),
        });
    }
    Ok((mesh, report))
}

/// Encodes a mesh as a binary little-endian PLY file ([`write_ply_to`] into memory).
///
/// Layout: `element vertex` with `float x, y, z` (plus `float nx, ny, nz` when the mesh has one
/// stored normal per vertex), `element face` with `list uchar int vertex_indices` (`uint` if an
/// index exceeds `i32::MAX`) and, when the mesh has one group id per face, `uint group`. Loading
/// the result gives back the same mesh, bit for bit.
pub fn write_ply(mesh: &Mesh) -> Vec<u8> {
    let mut out = Vec::with_capacity(ply_len(mesh));
    write_ply_to(mesh, &mut out).expect("writing to memory does not fail");
    out
}

/// [`write_ply`] streamed to `w` (a file, stdout) in blocks of 64 KiB or so, so that a mesh of
/// hundreds of millions of faces is written without a second copy of it in memory. The bytes
/// are [`write_ply`]'s.
pub fn write_ply_to(mesh: &Mesh, w: &mut impl std::io::Write) -> std::io::Result<()> {
    let normals = mesh
        .normals
        .as_ref()
        .filter(|n| n.len() == mesh.positions.len());
    let groups = mesh.groups.as_ref().filter(|g| g.len() == mesh.faces.len());
    let wide = mesh.faces.iter().flatten().any(|&i| i > i32::MAX as u32);
    let mut header = String::new();
    header.push_str("ply\nformat binary_little_endian 1.0\ncomment written by linedraw\n");
    header.push_str(&format!("element vertex {}\n", mesh.positions.len()));
    header.push_str("property float x\nproperty float y\nproperty float z\n");
    if normals.is_some() {
        header.push_str("property float nx\nproperty float ny\nproperty float nz\n");
    }
    header.push_str(&format!("element face {}\n", mesh.faces.len()));
    header.push_str(if wide {
        "property list uchar uint vertex_indices\n"
    } else {
        "property list uchar int vertex_indices\n"
    });
    if groups.is_some() {
        header.push_str("property uint group\n");
    }
    header.push_str("end_header\n");
    w.write_all(header.as_bytes())?;
    // Each block encoded into `buf`, then written.
    const BLOCK: usize = 4096;
    let mut buf = Vec::with_capacity(BLOCK * 24);
    for (b, block) in mesh.positions.chunks(BLOCK).enumerate() {
        buf.clear();
        for (i, p) in block.iter().enumerate() {
            for c in p.to_array() {
                buf.extend_from_slice(&c.to_le_bytes());
            }
            if let Some(n) = normals.and_then(|n| n.get(b * BLOCK + i)) {
                for c in n.to_array() {
                    buf.extend_from_slice(&c.to_le_bytes());
                }
            }
        }
        w.write_all(&buf)?;
    }
    for (b, block) in mesh.faces.chunks(BLOCK).enumerate() {
        buf.clear();
        for (k, f) in block.iter().enumerate() {
            buf.push(3);
            for i in f {
                buf.extend_from_slice(&i.to_le_bytes());
            }
            if let Some(g) = groups {
                buf.extend_from_slice(&g[b * BLOCK + k].to_le_bytes());
            }
        }
        w.write_all(&buf)?;
    }
    Ok(())
}

/// About the length of [`write_ply`]'s file for `mesh` (its header taken as 320 bytes).
fn ply_len(mesh: &Mesh) -> usize {
    let per_vertex = if mesh.normals.is_some() { 24 } else { 12 };
    let per_face = if mesh.groups.is_some() { 17 } else { 13 };
    320 + mesh.positions.len() * per_vertex + mesh.faces.len() * per_face
}

// ---------------------------------------------------------------------------------------------
// Helpers shared by the readers.

/// The file being read, for error messages.
#[derive(Clone, Copy)]
pub(crate) struct Ctx<'a> {
    pub(crate) path: &'a Path,
}

impl Ctx<'_> {
    /// A parse error at `location` (`face 3`, `line 12`, `header`).
    pub(crate) fn err(&self, location: impl Display, message: impl Display) -> LoadError {
        LoadError::Parse {
            path: self.path.to_path_buf(),
            location: location.to_string(),
            message: message.to_string(),
        }
    }
}

/// Appends the fan triangulation `(c0,c1,c2), (c0,c2,c3), ...` of a polygon (nothing if it has
/// fewer than 3 corners; callers reject those first).
pub(crate) fn push_polygon(faces: &mut Vec<[u32; 3]>, corners: &[u32]) {
    if let [first, rest @ ..] = corners {
        for w in rest.windows(2) {
            faces.push([*first, w[0], w[1]]);
        }
    }
}

/// A reservation for `count` items of at least `min_item_bytes` bytes each, capped by what
/// `available_bytes` can hold, so that absurd counts never allocate gigabytes.
pub(crate) fn capacity(count: u64, available_bytes: usize, min_item_bytes: usize) -> usize {
    let cap = available_bytes / min_item_bytes.max(1);
    usize::try_from(count).unwrap_or(usize::MAX).min(cap)
}

pub(crate) fn parse_f32(tok: &[u8]) -> Option<f32> {
    std::str::from_utf8(tok).ok()?.parse().ok()
}

pub(crate) fn parse_f64(tok: &[u8]) -> Option<f64> {
    std::str::from_utf8(tok).ok()?.parse().ok()
}

pub(crate) fn parse_i64(tok: &[u8]) -> Option<i64> {
    std::str::from_utf8(tok).ok()?.parse().ok()
}

pub(crate) fn parse_u64(tok: &[u8]) -> Option<u64> {
    std::str::from_utf8(tok).ok()?.parse().ok()
}

/// A token quoted for an error message (lossy, at most 40 bytes).
pub(crate) fn show(tok: &[u8]) -> String {
    let cut = &tok[..tok.len().min(40)];
    let s = String::from_utf8_lossy(cut);
    if cut.len() < tok.len() {
        format!("'{s}...'")
    } else {
        format!("'{s}'")
    }
}

pub(crate) fn trim_start(b: &[u8]) -> &[u8] {
    let n = b.iter().take_while(|c| c.is_ascii_whitespace()).count();
    &b[n..]
}

pub(crate) fn trim_end(b: &[u8]) -> &[u8] {
    let n = b
        .iter()
        .rev()
        .take_while(|c| c.is_ascii_whitespace())
        .count();
    &b[..b.len() - n]
}

/// Removes a trailing `\r` (CRLF line ends).
pub(crate) fn strip_cr(b: &[u8]) -> &[u8] {
    b.strip_suffix(b"\r").unwrap_or(b)
}

/// The part of a line before a `#` comment.
pub(crate) fn strip_comment(b: &[u8]) -> &[u8] {
    match b.iter().position(|&c| c == b'#') {
        Some(i) => &b[..i],
        None => b,
    }
}

/// The whitespace-separated tokens of a line.
pub(crate) fn words(b: &[u8]) -> impl Iterator<Item = &[u8]> {
    b.split(|c| c.is_ascii_whitespace())
        .filter(|t| !t.is_empty())
}

/// Whitespace-separated tokens of a whole text, tracking the line number of each token.
pub(crate) struct Tokens<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// Line (1-based) of the position `pos`.
    line: usize,
    /// Line of the last token returned.
    tok_line: usize,
}

impl<'a> Tokens<'a> {
    /// Tokens of `bytes`, whose first byte is on line `first_line`.
    pub(crate) fn new(bytes: &'a [u8], first_line: usize) -> Self {
        Self {
            bytes,
            pos: 0,
            line: first_line,
            tok_line: first_line,
        }
    }

    /// The next token, or `None` at the end.
    pub(crate) fn next_token(&mut self) -> Option<&'a [u8]> {
        let b = self.bytes;
        let mut i = self.pos;
        while let Some(&c) = b.get(i) {
            if c == b'\n' {
                self.line += 1;
            } else if !c.is_ascii_whitespace() {
                break;
            }
            i += 1;
        }
        if i >= b.len() {
            self.pos = i;
            return None;
        }
        let start = i;
        while let Some(&c) = b.get(i) {
            if c.is_ascii_whitespace() {
                break;
            }
            i += 1;
        }
        self.pos = i;
        self.tok_line = self.line;
        Some(&b[start..i])
    }

    /// Skips to the start of the next line (used for free-text names).
    pub(crate) fn skip_line(&mut self) {
        match self
            .bytes
            .get(self.pos..)
            .and_then(|r| r.iter().position(|&c| c == b'\n'))
        {
            Some(k) => {
                self.pos += k + 1;
                self.line += 1;
            }
            None => self.pos = self.bytes.len(),
        }
    }

    /// Line number (1-based) of the last token returned.
    pub(crate) fn token_line(&self) -> usize {
        self.tok_line
    }
}
