//! Vector drawings worth printing: segments chained into polylines through the mesh edges
//! they share, visibility by ray casting or by the depth buffer, SVG and PDF output and
//! pen-plotter ordering. Every SVG and PDF file goes through this stage.
//!
//! Data flow: [`Segment`](crate::Segment)s → [`chain::chain_segments`] → [`Chain`]s (object
//! space) → [`visibility::strokes`] (exact, rays against a [`Bvh`](crate::spatial::bvh::Bvh))
//! or [`depth_visibility::strokes`] (the depth buffer of [`crate::raster`]) → [`Stroke`]s
//! (image space, each wholly visible or hidden) → [`svg`] / [`pdf`], optionally through
//! [`plotter`] first.

pub mod chain;
pub mod depth_visibility;
pub mod fill;
pub mod pdf;
pub mod plotter;
pub mod svg;
pub mod visibility;

use crate::LineType;
use glam::Vec3;

/// A polyline of one line type in object space: consecutive segments joined where their ends
/// lie on the same mesh edge.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    /// The line type of every segment in it.
    pub kind: LineType,
    /// An id derived from the mesh (not from output order), so that it stays the same across
    /// small camera moves while the chain keeps its topology.
    pub id: u64,
    /// True if the last point joins the first (a loop).
    pub closed: bool,
    /// Vertices of the polyline, object space. For a closed chain the first point is not
    /// repeated at the end.
    pub points: Vec<Vec3>,
    /// Opacity at each point, in [0, 1].
    pub alpha: Vec<f32>,
    /// Face of each segment: `faces[i]` holds the segment from `points[i]` to `points[i + 1]`
    /// (and, for a closed chain, the last one from the last point back to the first).
    pub faces: Vec<u32>,
}

/// A run of a chain in image space that is wholly visible or wholly hidden.
#[derive(Clone, Debug, PartialEq)]
pub struct Stroke {
    /// The line type.
    pub kind: LineType,
    /// The id of the chain it comes from.
    pub chain: u64,
    /// True where nothing of the surface lies between the stroke and the eye.
    pub visible: bool,
    /// Quantitative invisibility: how many surface layers hide it (0 when visible).
    pub qi: u32,
    /// True if the stroke is a whole closed chain (its last point joins its first).
    pub closed: bool,
    /// Points as (x, y) in pixels (origin top-left, y down) and z the depth along the view
    /// axis in object units.
    pub points: Vec<Vec3>,
    /// Opacity at each point, in [0, 1].
    pub alpha: Vec<f32>,
}

impl Stroke {
    /// Length in pixels of the polyline (including the closing side of a closed stroke).
    pub fn length(&self) -> f32 {
        let open: f32 = self
            .points
            .windows(2)
            .map(|w| w[0].truncate().distance(w[1].truncate()))
            .sum();
        match (self.closed, self.points.first(), self.points.last()) {
            (true, Some(a), Some(b)) => open + a.truncate().distance(b.truncate()),
            _ => open,
        }
    }
}
