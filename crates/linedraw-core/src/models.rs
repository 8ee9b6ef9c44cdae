//! Finding the shared test and benchmark meshes.
