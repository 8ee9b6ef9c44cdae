//! Runs of pieces for the dash pattern of PNG output: pieces whose image-space ends coincide
//! are joined, so that the dashes of a hidden line run on across its pieces instead of starting
//! afresh at every one ([`super::draw`]).
//!
//! This is not a chainer for output: SVG and PDF are drawn from the edge-id chains of
//! [`crate::vector::chain`]. It is kept here because PNG output must stay as it is, and its
//! dash phases are measured along these runs.

use super::Piece;
use std::collections::HashMap;

/// Ends closer than about this many pixels (on a grid of this size) are joined.
const SNAP_PX: f32 = 1.0 / 64.0;

/// One piece of a chain: its index in the piece list and whether it is walked from `b` to `a`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct ChainLink {
    /// Index into the piece slice.
    pub(super) piece: usize,
    /// True if the chain walks this piece from its end `b` to its start `a`.
    pub(super) reversed: bool,
}

type Key = (u8, bool, i64, i64);

fn key(p: &Piece, end_b: bool) -> Option<Key> {
    let q = if end_b { p.b } else { p.a };
    if !(q.x.is_finite() && q.y.is_finite()) {
        return None;
    }
    let s = 1.0 / SNAP_PX;
    Some((
        p.kind as u8,
        p.visible,
        (q.x * s).round() as i64,
        (q.y * s).round() as i64,
    ))
}

/// Groups pieces into chains: maximal sequences of pieces of the same kind and visibility in
/// which each piece's end meets the next one's start (image-space x, y equal to within 1/64
/// pixel, on a grid). Every piece with finite x, y is in exactly one chain; pieces with
/// non-finite ends are left out. At junctions of more than two pieces the chain goes on with the
/// first unused one in piece order. The result depends only on the pieces and their order.
pub(super) fn chain_pieces(pieces: &[Piece]) -> Vec<Vec<ChainLink>> {
    let mut ends: HashMap<Key, Vec<(usize, bool)>> = HashMap::new();
    for (i, p) in pieces.iter().enumerate() {
        if let (Some(ka), Some(kb)) = (key(p, false), key(p, true)) {
            ends.entry(ka).or_default().push((i, false));
            ends.entry(kb).or_default().push((i, true));
        }
    }
    let mut used = vec![false; pieces.len()];
    let mut chains = Vec::new();
    // Finds an unused piece with an end at key k; returns it oriented to start there.
    let next = |k: &Key, used: &[bool]| -> Option<ChainLink> {
        ends.get(k)?
            .iter()
            .find(|(i, _)| !used[*i])
            .map(|&(i, at_b)| ChainLink {
                piece: i,
                reversed: at_b,
            })
    };
    for i in 0..pieces.len() {
        if used[i] || key(&pieces[i], false).is_none() || key(&pieces[i], true).is_none() {
            continue;
        }
        used[i] = true;
        let mut fwd = vec![ChainLink {
            piece: i,
            reversed: false,
        }];
        // Forward from b.
        let mut at = key(&pieces[i], true).unwrap_or_default();
        while let Some(l) = next(&at, &used) {
            used[l.piece] = true;
            at = key(&pieces[l.piece], !l.reversed).unwrap_or_default();
            fwd.push(l);
        }
        // Backward from a.
        let mut back = Vec::new();
        let mut at = key(&pieces[i], false).unwrap_or_default();
        while let Some(l) = next(&at, &used) {
            used[l.piece] = true;
            at = key(&pieces[l.piece], !l.reversed).unwrap_or_default();
            // Walking backwards: the chain passes this piece in the opposite direction.
            back.push(ChainLink {
                piece: l.piece,
                reversed: !l.reversed,
            });
        }
        back.reverse();
        back.extend(fwd);
        chains.push(back);
    }
    chains
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lines::LineType;
    use glam::Vec3;

    fn piece(a: (f32, f32), b: (f32, f32), visible: bool) -> Piece {
        Piece {
            kind: LineType::Contour,
            a: Vec3::new(a.0, a.1, 1.0),
            b: Vec3::new(b.0, b.1, 1.0),
            alpha: [1.0; 2],
            visible,
        }
    }

    #[test]
    fn joins_in_any_direction_and_keeps_visibility_apart() {
        let pieces = [
            piece((1.0, 1.0), (2.0, 1.0), true),
            piece((3.0, 1.0), (2.0, 1.0), true),  // reversed
            piece((0.0, 1.0), (1.0, 1.0), true),  // before the first
            piece((3.0, 1.0), (4.0, 1.0), false), // other visibility
            piece((9.0, 9.0), (f32::NAN, 1.0), true),
        ];
        let chains = chain_pieces(&pieces);
        assert_eq!(chains.len(), 2, "{chains:?}");
        let c = &chains[0];
        let order: Vec<(usize, bool)> = c.iter().map(|l| (l.piece, l.reversed)).collect();
        assert_eq!(order, vec![(2, false), (0, false), (1, true)]);
        assert_eq!(
            chains[1],
            vec![ChainLink {
                piece: 3,
                reversed: false
            }]
        );
    }
}
