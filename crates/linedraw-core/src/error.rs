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
