//! STL reader, ASCII and binary, welding vertices by exact position.
//!
//! Binary: 80-byte header, `u32` triangle count, 50-byte records (normal, 3 corners, attribute
//! word). A file is binary when its size is exactly `84 + 50 n`, even if it starts with `solid`;
//! otherwise text starting with `solid` is ASCII. Facet normals are ignored. Corners are welded
//! by exact position (`io/weld.rs`).

use super::weld::Welder;
use super::{Ctx, Tokens, capacity, parse_f32, push_polygon, show, trim_start};
use crate::error::LoadError;
use crate::mesh::Mesh;
use glam::Vec3;

/// The triangle count stored at byte 80, if the file is long enough to have one.
fn binary_count(bytes: &[u8]) -> Option<u32> {
    let b = bytes.get(80..84)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// Whether the file size is exactly that of a binary STL with the count it holds.
pub(super) fn binary_size_matches(bytes: &[u8]) -> bool {
    binary_size_matches_len(bytes, bytes.len() as u64)
}

/// Whether a file of `len` bytes starting with `head` has exactly the size of the binary STL
/// its header's triangle count declares.
pub(super) fn binary_size_matches_len(head: &[u8], len: u64) -> bool {
    binary_count(head).is_some_and(|n| 84 + 50 * n as u64 == len)
}

/// Whether the start of the file is plain text (no NUL or other control bytes).
pub(super) fn looks_like_text(bytes: &[u8]) -> bool {
    bytes[..bytes.len().min(512)]
        .iter()
        .all(|&b| b >= 0x20 || matches!(b, b'\t' | b'\n' | b'\r' | 0x0c))
}

pub(super) fn parse(bytes: &[u8], ctx: Ctx) -> Result<Mesh, LoadError> {
    if binary_size_matches(bytes) {
        return parse_binary(bytes, ctx);
    }
    let text = trim_start(bytes);
    if text.starts_with(b"solid") && looks_like_text(bytes) {
        return parse_ascii(bytes, ctx);
    }
    if bytes.len() >= 84 {
        return parse_binary(bytes, ctx);
    }
    if bytes.is_empty() {
        return Err(ctx.err("header", "empty file"));
    }
    Err(ctx.err(
        "header",
        "not an STL file: too short for binary STL and does not begin with 'solid'",
    ))
}

fn parse_binary(bytes: &[u8], ctx: Ctx) -> Result<Mesh, LoadError> {
    let Some(n) = binary_count(bytes) else {
        return Err(ctx.err("header", "file too short for a binary STL header"));
    };
    let body = bytes.get(84..).unwrap_or_default();
    let fits = body.len() / 50;
    if (n as usize) > fits {
        return Err(ctx.err(
            format!("facet {fits}"),
            format!(
                "binary STL truncated: the header declares {n} triangles ({} bytes) but the file \
                 has {} bytes",
                84 + 50 * n as u64,
                bytes.len()
            ),
        ));
    }
    let mut weld = Welder::new(capacity(n as u64 / 2 + 3, body.len(), 25));
    let mut faces = Vec::with_capacity(n as usize);
    for (i, rec) in body.chunks_exact(50).take(n as usize).enumerate() {
        let f = |o: usize| f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]]);
        let mut face = [0u32; 3];
        for (k, v) in face.iter_mut().enumerate() {
            let o = 12 + 12 * k;
            let p = Vec3::new(f(o), f(o + 4), f(o + 8));
            if !p.is_finite() {
                return Err(ctx.err(
                    format!("facet {i}"),
                    format!("non-finite vertex coordinate ({}, {}, {})", p.x, p.y, p.z),
                ));
            }
            *v = weld.index(p);
        }
        faces.push(face);
    }
    Ok(Mesh::new(weld.into_positions(), faces))
}

fn parse_ascii(bytes: &[u8], ctx: Ctx) -> Result<Mesh, LoadError> {
    let mut t = Tokens::new(bytes, 1);
    let mut weld = Welder::new(capacity(u64::MAX, bytes.len(), 200));
    let mut faces = Vec::with_capacity(capacity(u64::MAX, bytes.len(), 250));
    let mut corners: Vec<u32> = Vec::new();
    let mut facet = 0usize;
    let at = |t: &Tokens| format!("line {}", t.token_line());
    // `solid name...`
    t.next_token();
    t.skip_line();
    // A missing `endsolid` is accepted: the facets read are complete.
    while let Some(tok) = t.next_token() {
        match tok {
            b"facet" => {}
            b"endsolid" => {
                t.skip_line();
                match t.next_token() {
                    Some(b"solid") => {
                        t.skip_line();
                        continue;
                    }
                    // Anything after the last solid is ignored.
                    _ => break,
                }
            }
            other => {
                return Err(ctx.err(
                    at(&t),
                    format!("expected 'facet' or 'endsolid', found {}", show(other)),
                ));
            }
        }
        let expect = |t: &mut Tokens, word: &[u8]| -> Result<(), LoadError> {
            match t.next_token() {
                Some(w) if w == word => Ok(()),
                Some(w) => Err(ctx.err(
                    at(t),
                    format!("facet {facet}: expected {}, found {}", show(word), show(w)),
                )),
                None => Err(ctx.err(
                    at(t),
                    format!(
                        "facet {facet}: unexpected end of file, expected {}",
                        show(word)
                    ),
                )),
            }
        };
        expect(&mut t, b"normal")?;
        for _ in 0..3 {
            // Facet normals are not used (and are often wrong or NaN): not parsed.
            if t.next_token().is_none() {
                return Err(ctx.err(at(&t), format!("facet {facet}: unexpected end of file")));
            }
        }
        expect(&mut t, b"outer")?;
        expect(&mut t, b"loop")?;
        corners.clear();
        loop {
            match t.next_token() {
                Some(b"vertex") => {
                    let mut c = [0.0f32; 3];
                    for v in &mut c {
                        let Some(tok) = t.next_token() else {
                            return Err(
                                ctx.err(at(&t), format!("facet {facet}: unexpected end of file"))
                            );
                        };
                        *v = parse_f32(tok).ok_or_else(|| {
                            ctx.err(at(&t), format!("facet {facet}: bad number {}", show(tok)))
                        })?;
                    }
                    let p = Vec3::from_array(c);
                    if !p.is_finite() {
                        return Err(ctx.err(
                            at(&t),
                            format!(
                                "facet {facet}: non-finite vertex coordinate ({}, {}, {})",
                                p.x, p.y, p.z
                            ),
                        ));
                    }
                    corners.push(weld.index(p));
                }
                Some(b"endloop") => break,
                Some(other) => {
                    return Err(ctx.err(
                        at(&t),
                        format!(
                            "facet {facet}: expected 'vertex' or 'endloop', found {}",
                            show(other)
                        ),
                    ));
                }
                None => {
                    return Err(ctx.err(at(&t), format!("facet {facet}: unexpected end of file")));
                }
            }
        }
        if corners.len() < 3 {
            return Err(ctx.err(
                at(&t),
                format!(
                    "facet {facet}: face with {} corners (needs at least 3)",
                    corners.len()
                ),
            ));
        }
        expect(&mut t, b"endfacet")?;
        push_polygon(&mut faces, &corners);
        facet += 1;
    }
    Ok(Mesh::new(weld.into_positions(), faces))
}
