//! Mesh file input and output.
