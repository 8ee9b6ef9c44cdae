//! Typed errors of the library.

use std::path::PathBuf;

/// A mesh file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be opened or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file's extension or contents match no supported format.
    #[error("{path}: unknown mesh format (expected .ply, .obj, .off, .stl, .gltf or .glb)")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// The file is malformed; `location` names the element, line or byte offset.
    #[error("{path}: {location}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// Where: for example `line 12`, `vertex 7`, `face 3`, `header`.
        location: String,
        /// What is wrong.
        message: String,
    },
    /// `builtin:NAME` names no built-in shape.
    #[error("unknown built-in shape '{name}' (expected one of: {expected})")]
    UnknownBuiltin {
        /// The name given.
        name: String,
        /// The names there are, comma separated.
        expected: String,
    },
    /// Loading and preparing the mesh would need more memory than is available
    /// ([`crate::memory`]); refused before the work starts.
    #[error(
        "{path}: preparing {faces} faces needs about {}, more than the {} available (set LINEDRAW_MEMORY_LIMIT to change the limit)",
        human_bytes(*needed),
        human_bytes(*available)
    )]
    TooBig {
        /// The file.
        path: PathBuf,
        /// Faces in the mesh (from the file's header before loading, or as loaded).
        faces: usize,
        /// Estimated peak need, bytes ([`crate::memory::prepare_bytes`]).
        needed: u64,
        /// Memory available, bytes ([`crate::memory::available_bytes`]).
        available: u64,
    },
    /// Exact visibility (vector output) would need more memory for its ray-casting hierarchy
    /// ([`crate::memory::visibility_bytes`]) than is available; refused before it is built.
    #[error(
        "{path}: exact visibility on {faces} faces needs about {} with its ray-casting hierarchy, more than the {} available (use --visibility depth or PNG output, or set LINEDRAW_MEMORY_LIMIT to change the limit)",
        human_bytes(*needed),
        human_bytes(*available)
    )]
    VisibilityTooBig {
        /// The file.
        path: PathBuf,
        /// Faces in the mesh.
        faces: usize,
        /// Estimated need, bytes ([`crate::memory::check_visibility`]).
        needed: u64,
        /// Memory available, bytes ([`crate::memory::available_bytes`]).
        available: u64,
    },
    /// `LINEDRAW_MEMORY_LIMIT` is set to something that is not a size.
    #[error("LINEDRAW_MEMORY_LIMIT={value}: expected a size in bytes, such as 4096, 512M or 8G")]
    BadMemoryLimit {
        /// The variable's value.
        value: String,
    },
    /// The file parsed but holds no triangles.
    #[error("{path}: the mesh has no faces")]
    NoFaces {
        /// The file.
        path: PathBuf,
    },
}

/// An output file could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct WriteError {
    /// The file.
    pub path: PathBuf,
    /// What the operating system (or encoder) said.
    pub source: std::io::Error,
}

/// Bytes as a short figure: `1.5 GiB`, `320 MiB`.
pub fn human_bytes(bytes: u64) -> String {
    const GIB: f64 = (1u64 << 30) as f64;
    const MIB: f64 = (1u64 << 20) as f64;
    let b = bytes as f64;
    if b >= GIB {
        format!("{:.1} GiB", b / GIB)
    } else {
        format!("{:.0} MiB", (b / MIB).ceil())
    }
}
