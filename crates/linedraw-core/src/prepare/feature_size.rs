//! Feature size: the length scale that makes line thresholds dimensionless, computed exactly as
//! rtsc's `compute_feature_size` does.

/// rtsc's feature size: sample min(nv, 500) vertices with the 32-bit linear congruential
/// generator q ← 1664525 q + 1013904223 (q starting at 0, index q mod nv), collect |curv1| and
/// |curv2| of each, take the value of rank ⌊0.1 · count⌋ (an nth element), and return
/// min(0.01 / that, 0.05 · bsphere_radius). Object units.
pub fn feature_size(curv1: &[f32], curv2: &[f32], bsphere_radius: f32) -> f32 {
    feature_size_of(curv1.len(), |i| (curv1[i], curv2[i]), bsphere_radius)
}

/// [`feature_size`] of `nv` vertices whose principal curvatures (curv1, curv2) of vertex `i`
/// (in the file's numbering, which rtsc's samples pick by) `curv(i)` reads.
pub fn feature_size_of(nv: usize, curv: impl Fn(usize) -> (f32, f32), bsphere_radius: f32) -> f32 {
    let max_feature_size = 0.05 * bsphere_radius;
    if nv == 0 {
        return max_feature_size;
    }
    let nsamp = nv.min(500);
    let mut samples = Vec::with_capacity(2 * nsamp);
    let mut q: u32 = 0;
    for _ in 0..nsamp {
        q = q.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let i = (q as usize) % nv;
        let (k1, k2) = curv(i);
        samples.push(k1.abs());
        samples.push(k2.abs());
    }
    let which = (0.1f32 * samples.len() as f32) as usize;
    let (_, nth, _) = samples.select_nth_unstable_by(which, |a, b| a.total_cmp(b));
    let fs = 0.01 / *nth;
    if fs.is_nan() {
        max_feature_size
    } else {
        fs.min(max_feature_size)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_of_radius_two_gives_min_of_both_bounds() {
        // Curvature 0.5 everywhere: 0.01 / 0.5 = 0.02 < 0.05 * 2.
        let c = vec![0.5f32; 1000];
        assert!((feature_size(&c, &c, 2.0) - 0.02).abs() < 1e-9);
        // Flat: capped at 0.05 r.
        let z = vec![0.0f32; 10];
        assert!((feature_size(&z, &z, 2.0) - 0.1).abs() < 1e-9);
    }

    #[test]
    fn picks_rank_100_of_the_lcg_samples() {
        // curv1[i] = i, curv2 = 0: the 1000 samples are 500 zeros and the sampled indices.
        let nv = 5000;
        let c1: Vec<f32> = (0..nv).map(|i| i as f32).collect();
        let c2 = vec![0.0f32; nv];
        let mut q = 0u32;
        let mut idx: Vec<f32> = (0..500)
            .map(|_| {
                q = q.wrapping_mul(1664525).wrapping_add(1013904223);
                (q as usize % nv) as f32
            })
            .collect();
        idx.extend(std::iter::repeat_n(0.0, 500));
        idx.sort_by(f32::total_cmp);
        // Rank 100 is one of the zeros: 0.01 / 0 = inf, capped.
        assert_eq!(feature_size(&c1, &c2, 1.0), 0.05);
        // With curv2 = curv1 the 1000 samples are the indices twice: rank 100 is the 50th.
        let mut twice: Vec<f32> = idx[500..].iter().flat_map(|&x| [x, x]).collect();
        twice.sort_by(f32::total_cmp);
        let expect = (0.01 / twice[100]).min(0.05 * 1e6);
        assert_eq!(feature_size(&c1, &c1, 1e6), expect);
    }
}
