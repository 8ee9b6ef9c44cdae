//! NumPy `.npz` files written by hand: a zip archive of stored (uncompressed) `.npy` arrays,
//! with fixed timestamps (1980-01-01 00:00) and a hand-written CRC-32, so that the same lines
//! give the same bytes on every run. [`lines_npz`] holds a drawing's segments and camera.
//!
//! `.npy` is format version 1.0: the magic `\x93NUMPY`, a little-endian header length, and a
//! header dict (`descr`, `fortran_order`, `shape`) padded with spaces to a multiple of 64 bytes
//! and ended by a newline, then the C-order data.

use glam::Mat4;
use linedraw_core::{LineType, NO_EDGE, Segment};

/// An array's element type and bytes.
pub enum Data {
    /// `u8`.
    U8(Vec<u8>),
    /// `u32`, little-endian.
    U32(Vec<u32>),
    /// `i64`, little-endian.
    I64(Vec<i64>),
    /// `f32`, little-endian.
    F32(Vec<f32>),
    /// Fixed-width unicode strings (`<U{n}`, UTF-32 code points, zero padded).
    Str(Vec<String>),
}

/// One array of an archive.
pub struct Array {
    /// Name inside the archive, without `.npy`.
    pub name: &'static str,
    /// Shape (C order).
    pub shape: Vec<usize>,
    /// Elements.
    pub data: Data,
}

/// The archive could not be written.
#[derive(Debug, thiserror::Error)]
pub enum NpzError {
    /// The archive would need zip64 (more than 4 GiB or 65535 arrays).
    #[error("the .npz archive is too large ({0} bytes; at most 4 GiB without zip64)")]
    TooLarge(u64),
}

const CRC_TABLE: [u32; 256] = {
    let mut t = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
            k += 1;
        }
        t[i] = c;
        i += 1;
    }
    t
};

/// CRC-32 (IEEE 802.3, the zip checksum) of `bytes`.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c = CRC_TABLE[((c ^ u32::from(b)) & 0xff) as usize] ^ (c >> 8);
    }
    !c
}

/// The `.npy` file of one array.
pub fn npy(a: &Array) -> Vec<u8> {
    let (descr, body): (String, Vec<u8>) = match &a.data {
        Data::U8(v) => ("|u1".into(), v.clone()),
        Data::U32(v) => (
            "<u4".into(),
            v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        ),
        Data::I64(v) => (
            "<i8".into(),
            v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        ),
        Data::F32(v) => (
            "<f4".into(),
            v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        ),
        Data::Str(v) => {
            let n = v
                .iter()
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
                .max(1);
            let mut b = Vec::with_capacity(4 * n * v.len());
            for s in v {
                let mut k = 0;
                for c in s.chars() {
                    b.extend_from_slice(&(c as u32).to_le_bytes());
                    k += 1;
                }
                b.resize(b.len() + 4 * (n - k), 0);
            }
            (format!("<U{n}"), b)
        }
    };
    let shape = match a.shape.len() {
        1 => format!("({},)", a.shape[0]),
        _ => format!(
            "({})",
            a.shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    // magic (6) + version (2) + length (2) + header + '\n', a multiple of 64.
    let total = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - total % 64) % 64));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + body.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(&body);
    out
}

/// A stored zip archive of `files` (name, bytes), in their order, with fixed timestamps.
pub fn zip_stored(files: &[(String, Vec<u8>)]) -> Result<Vec<u8>, NpzError> {
    const DOS_TIME: u16 = 0;
    const DOS_DATE: u16 = 1 << 5 | 1; // 1980-01-01
    let total: u64 = files
        .iter()
        .map(|(n, b)| 76 + 2 * n.len() as u64 + b.len() as u64)
        .sum::<u64>()
        + 22;
    if total > u64::from(u32::MAX) || files.len() > usize::from(u16::MAX) {
        return Err(NpzError::TooLarge(total));
    }
    let mut out = Vec::with_capacity(total as usize);
    let mut central = Vec::new();
    let le16 = |v: &mut Vec<u8>, x: u16| v.extend_from_slice(&x.to_le_bytes());
    let le32 = |v: &mut Vec<u8>, x: u32| v.extend_from_slice(&x.to_le_bytes());
    for (name, bytes) in files {
        let offset = out.len() as u32;
        let crc = crc32(bytes);
        let size = bytes.len() as u32;
        // Local file header.
        le32(&mut out, 0x0403_4b50);
        le16(&mut out, 20); // version needed: 2.0
        le16(&mut out, 0); // flags
        le16(&mut out, 0); // method: stored
        le16(&mut out, DOS_TIME);
        le16(&mut out, DOS_DATE);
        le32(&mut out, crc);
        le32(&mut out, size);
        le32(&mut out, size);
        le16(&mut out, name.len() as u16);
        le16(&mut out, 0); // extra length
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(bytes);
        // Central directory entry.
        le32(&mut central, 0x0201_4b50);
        le16(&mut central, 20); // version made by
        le16(&mut central, 20); // version needed
        le16(&mut central, 0);
        le16(&mut central, 0);
        le16(&mut central, DOS_TIME);
        le16(&mut central, DOS_DATE);
        le32(&mut central, crc);
        le32(&mut central, size);
        le32(&mut central, size);
        le16(&mut central, name.len() as u16);
        le16(&mut central, 0); // extra
        le16(&mut central, 0); // comment
        le16(&mut central, 0); // disk
        le16(&mut central, 0); // internal attributes
        le32(&mut central, 0); // external attributes
        le32(&mut central, offset);
        central.extend_from_slice(name.as_bytes());
    }
    let cd_offset = out.len() as u32;
    let cd_size = central.len() as u32;
    out.extend_from_slice(&central);
    // End of central directory.
    le32(&mut out, 0x0605_4b50);
    le16(&mut out, 0);
    le16(&mut out, 0);
    le16(&mut out, files.len() as u16);
    le16(&mut out, files.len() as u16);
    le32(&mut out, cd_size);
    le32(&mut out, cd_offset);
    le16(&mut out, 0);
    Ok(out)
}

/// An `.npz` archive of `arrays`, each stored as `NAME.npy`.
pub fn npz(arrays: &[Array]) -> Result<Vec<u8>, NpzError> {
    let files: Vec<_> = arrays
        .iter()
        .map(|a| (format!("{}.npy", a.name), npy(a)))
        .collect();
    zip_stored(&files)
}

/// A drawing's lines as `.npz`: per segment (n of them) `type` (n, u8: the line-type id,
/// `LineType as u8`), `p0` and `p1` (n×3 f32, object space), `alpha` (n×2 f32), `face` (n,
/// u32), `edge` (n×2 i64: the mesh edge each end lies on, -1 for none); `type_names`
/// (the short name of each type id, `<U` strings); the camera's `view_matrix` and
/// `projection_matrix` (4×4 f32, row-major, OpenGL conventions: [`crate::views`]) and
/// `image_size` (2, u32: width, height).
pub fn lines_npz(
    segs: &[Segment],
    view: &Mat4,
    projection: &Mat4,
    size: (u32, u32),
) -> Result<Vec<u8>, NpzError> {
    let n = segs.len();
    let rows = |m: &Mat4| Data::F32(crate::views::rows(m).concat());
    let edge = |e: u32| if e == NO_EDGE { -1 } else { i64::from(e) };
    let arrays = [
        Array {
            name: "type",
            shape: vec![n],
            data: Data::U8(segs.iter().map(|s| s.kind as u8).collect()),
        },
        Array {
            name: "type_names",
            shape: vec![LineType::COUNT],
            data: Data::Str(
                LineType::ALL
                    .iter()
                    .map(|t| t.short_name().to_string())
                    .collect(),
            ),
        },
        Array {
            name: "p0",
            shape: vec![n, 3],
            data: Data::F32(segs.iter().flat_map(|s| s.p[0].to_array()).collect()),
        },
        Array {
            name: "p1",
            shape: vec![n, 3],
            data: Data::F32(segs.iter().flat_map(|s| s.p[1].to_array()).collect()),
        },
        Array {
            name: "alpha",
            shape: vec![n, 2],
            data: Data::F32(segs.iter().flat_map(|s| s.alpha).collect()),
        },
        Array {
            name: "face",
            shape: vec![n],
            data: Data::U32(segs.iter().map(|s| s.face).collect()),
        },
        Array {
            name: "edge",
            shape: vec![n, 2],
            data: Data::I64(segs.iter().flat_map(|s| s.edge.map(edge)).collect()),
        },
        Array {
            name: "view_matrix",
            shape: vec![4, 4],
            data: rows(view),
        },
        Array {
            name: "projection_matrix",
            shape: vec![4, 4],
            data: rows(projection),
        },
        Array {
            name: "image_size",
            shape: vec![2],
            data: Data::U32(vec![size.0, size.1]),
        },
    ];
    npz(&arrays)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_of_the_check_string() {
        // The standard check value of CRC-32/ISO-HDLC.
        assert_eq!(crc32(b"123456789"), 0xcbf4_3926);
        assert_eq!(crc32(b""), 0);
    }

    #[test]
    fn npy_header_is_aligned_and_describes_the_data() {
        let b = npy(&Array {
            name: "x",
            shape: vec![2, 3],
            data: Data::F32(vec![0.0; 6]),
        });
        let hlen = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + hlen) % 64, 0);
        assert_eq!(b.len(), 10 + hlen + 24);
        let h = std::str::from_utf8(&b[10..10 + hlen]).unwrap();
        assert!(
            h.contains("'descr': '<f4'") && h.contains("'shape': (2, 3)"),
            "{h}"
        );
        assert!(h.ends_with('\n'));
    }
}
