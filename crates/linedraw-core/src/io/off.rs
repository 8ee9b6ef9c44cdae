//! Geomview OFF reader (ASCII): `OFF`, `COFF`, `NOFF`, `CNOFF`, `STOFF` ... headers.
//!
//! Line based: a header keyword line (counts may follow on the same line), a counts line
//! `vertices faces [edges]`, one vertex per line (`x y z`, then `nx ny nz` for `N` variants, any
//! colour or texture values ignored), one face per line (`n i0 ... i(n-1)`, any colour values
//! after the indices ignored). `#` starts a comment; blank lines are skipped. `4OFF`, `nOFF`
//! and `OFF BINARY` are rejected.

use super::{
    Ctx, capacity, parse_f32, parse_i64, parse_u64, push_polygon, show, strip_comment, strip_cr,
    words,
};
use crate::error::LoadError;
use crate::mesh::Mesh;
use glam::Vec3;

/// The OFF variant named by a header keyword such as `CNOFF`: `(has normals, dimension prefix)`.
fn keyword(tok: &[u8]) -> Option<(bool, bool)> {
    let prefix = tok.strip_suffix(b"OFF")?;
    let mut rest = prefix;
    rest = rest.strip_prefix(b"ST").unwrap_or(rest);
    rest = rest.strip_prefix(b"C").unwrap_or(rest);
    let normals = rest.starts_with(b"N");
    rest = rest.strip_prefix(b"N").unwrap_or(rest);
    rest = rest.strip_prefix(b"4").unwrap_or(rest);
    let n_dim = rest.starts_with(b"n");
    rest = rest.strip_prefix(b"n").unwrap_or(rest);
    rest.is_empty()
        .then_some((normals, n_dim || prefix.contains(&b'4')))
}

/// Whether the first meaningful token is an OFF header keyword.
pub(super) fn looks_like_off(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(4096)];
    head.split(|&b| b == b'\n')
        .flat_map(|l| words(strip_comment(l)))
        .next()
        .is_some_and(|t| keyword(t).is_some())
}

pub(super) fn parse(bytes: &[u8], ctx: Ctx) -> Result<Mesh, LoadError> {
    let mut lines = bytes
        .split(|&b| b == b'\n')
        .enumerate()
        .map(|(i, l)| (i + 1, strip_comment(strip_cr(l))))
        .filter(|(_, l)| words(l).next().is_some());
    let Some((hl, header)) = lines.next() else {
        return Err(ctx.err("header", "empty file (expected an 'OFF' header)"));
    };
    let mut hw = words(header);
    let kw = hw.next().unwrap_or_default();
    let Some((normals, other_dim)) = keyword(kw) else {
        return Err(ctx.err(
            format!("line {hl}"),
            format!("missing OFF header: found {} instead of 'OFF'", show(kw)),
        ));
    };
    if other_dim {
        return Err(ctx.err(
            format!("line {hl}"),
            format!("{} (4D or n-dimensional OFF) is not supported", show(kw)),
        ));
    }
    let mut counts: Vec<&[u8]> = hw.collect();
    if counts.first() == Some(&&b"BINARY"[..]) {
        return Err(ctx.err(format!("line {hl}"), "binary OFF is not supported"));
    }
    let mut cl = hl;
    if counts.is_empty() {
        let Some((l, c)) = lines.next() else {
            return Err(ctx.err("header", "unexpected end of file before the counts line"));
        };
        cl = l;
        counts = words(c).collect();
    }
    let count = |k: usize, what: &str| -> Result<u64, LoadError> {
        let tok = counts.get(k).copied().unwrap_or_default();
        parse_u64(tok).ok_or_else(|| {
            ctx.err(
                format!("line {cl}"),
                format!("bad or missing {what} count {}", show(tok)),
            )
        })
    };
    let nv = count(0, "vertex")?;
    let nf = count(1, "face")?;
    if nv > u32::MAX as u64 {
        return Err(ctx.err(format!("line {cl}"), format!("absurd vertex count {nv}")));
    }

    let mut positions = Vec::with_capacity(capacity(nv, bytes.len(), 6));
    let mut stored = normals.then(|| Vec::with_capacity(capacity(nv, bytes.len(), 12)));
    let want = if normals { 6 } else { 3 };
    for i in 0..nv {
        let Some((l, line)) = lines.next() else {
            return Err(ctx.err(
                format!("vertex {i}"),
                format!("unexpected end of file (the header declares {nv} vertices)"),
            ));
        };
        let loc = || format!("vertex {i} (line {l})");
        let mut v = [0.0f32; 6];
        let mut w = words(line);
        for c in &mut v[..want] {
            let Some(tok) = w.next() else {
                return Err(ctx.err(loc(), format!("expected {want} numbers")));
            };
            *c = parse_f32(tok)
                .ok_or_else(|| ctx.err(loc(), format!("bad number {}", show(tok))))?;
        }
        let p = Vec3::new(v[0], v[1], v[2]);
        if !p.is_finite() {
            return Err(ctx.err(
                loc(),
                format!("non-finite coordinate ({}, {}, {})", p.x, p.y, p.z),
            ));
        }
        positions.push(p);
        if let Some(n) = &mut stored {
            n.push(Vec3::new(v[3], v[4], v[5]));
        }
    }

    let mut faces = Vec::with_capacity(capacity(nf, bytes.len(), 8));
    let mut corners: Vec<u32> = Vec::new();
    for i in 0..nf {
        let Some((l, line)) = lines.next() else {
            return Err(ctx.err(
                format!("face {i}"),
                format!("unexpected end of file (the header declares {nf} faces)"),
            ));
        };
        let loc = || format!("face {i} (line {l})");
        let mut w = words(line);
        let tok = w.next().unwrap_or_default();
        let n = parse_i64(tok)
            .ok_or_else(|| ctx.err(loc(), format!("bad corner count {}", show(tok))))?;
        if n < 3 {
            return Err(ctx.err(loc(), format!("face with {n} corners (needs at least 3)")));
        }
        corners.clear();
        for _ in 0..n {
            let Some(tok) = w.next() else {
                return Err(ctx.err(loc(), format!("expected {n} vertex indices")));
            };
            let idx = parse_i64(tok)
                .ok_or_else(|| ctx.err(loc(), format!("bad vertex index {}", show(tok))))?;
            if idx < 0 || idx as u64 >= nv {
                return Err(ctx.err(
                    loc(),
                    format!("vertex index {idx} out of range (mesh has {nv} vertices)"),
                ));
            }
            corners.push(idx as u32);
        }
        push_polygon(&mut faces, &corners);
    }
    Ok(Mesh {
        positions,
        faces,
        normals: stored,
        groups: None,
    })
}
