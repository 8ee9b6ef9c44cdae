//! Stage 4, extraction: the line segments of one view (DESIGN.md, "Extraction").
//!
//! In data-flow order:
//! * `crossing` (crate-internal): the zero crossing of a per-vertex field on a face and its
//!   cut where a test changes sign, shared by every per-face type;
//! * the per-face types, one face at a time in parallel (the paper's geometry shader):
//!   [`Extractor`] with [`ExtractParams`] (contours, suggestive contours, boundaries,
//!   creases, material boundaries; its contour and suggestive-contour candidates go through
//!   `lanes`, crate-internal, eight faces at a time) and [`features`] (ridges, valleys,
//!   apparent ridges, highlights, isolines), which the extractor runs when one of them is
//!   selected;
//! * the whole-mesh types, after the per-face ones ([`global`]): intersection lines
//!   ([`intersect`], view-independent, cached in the [`Surface`](crate::Surface)) and the
//!   exterior silhouette ([`silhouette`]).
//!
//! Modules of this stage import the earlier stages (mesh, preparation, view) and one another
//! in that order only: `crossing` ← `lanes`, `features` ← `face` (the extractor) → `global` →
//! `intersect`, `silhouette`.

mod crossing;
mod face;
pub mod features;
pub mod global;
pub mod intersect;
mod lanes;
pub mod silhouette;

pub use face::{ExtractParams, Extractor, extract_view};
