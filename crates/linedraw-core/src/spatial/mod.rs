//! Spatial indices over a mesh's triangles: the bounding-volume hierarchy that ray-cast
//! visibility ([`crate::vector::visibility`]), the mesh's own surface queries, intersection
//! lines and the silhouette use.

pub mod bvh;
