//! The first pair of given spheres (a `list` or a CSV bed) that overlap by more than the
//! run's blow-up limit, found by sweeping along x (sort and prune).

/// The first pair (i, j), i < j in input order of the sweep, whose overlap exceeds `limit`
/// times the smaller radius, with that overlap \[m\].
pub(crate) fn deep_overlap(
    position: &[[f64; 3]],
    radius: &[f64],
    limit: f64,
) -> Option<(usize, usize, f64)> {
    let mut order: Vec<usize> = (0..position.len()).collect();
    order.sort_by(|&a, &b| position[a][0].total_cmp(&position[b][0]).then(a.cmp(&b)));
    let r_max = radius.iter().copied().fold(0.0, f64::max);
    let mut found: Option<(usize, usize, f64)> = None;
    for (k, &a) in order.iter().enumerate() {
        for &b in &order[k + 1..] {
            if position[b][0] - position[a][0] > radius[a] + r_max {
                break;
            }
            let d2: f64 = (0..3)
                .map(|c| (position[a][c] - position[b][c]).powi(2))
                .sum();
            let overlap = radius[a] + radius[b] - d2.sqrt();
            if overlap > limit * radius[a].min(radius[b]) {
                let pair = (a.min(b), a.max(b), overlap);
                if found.is_none_or(|f| (pair.1, pair.0) < (f.1, f.0)) {
                    found = Some(pair);
                }
            }
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_deep_overlap_is_found_and_a_touch_is_not() {
        // Radii 2 mm: centres 1 mm apart overlap by 3 mm (> 0.5 × 2 mm); 3.5 mm apart by
        // 0.5 mm (below the limit).
        let p = [
            [0.0, 0.0, 0.0],
            [0.0035, 0.0, 0.0],
            [0.1, 0.0, 0.0],
            [0.101, 0.0, 0.0],
        ];
        let r = [0.002; 4];
        let (i, j, overlap) = deep_overlap(&p, &r, 0.5).unwrap();
        assert_eq!((i, j), (2, 3));
        assert!((overlap - 0.003).abs() < 1e-15);
        assert_eq!(deep_overlap(&p[..2], &r[..2], 0.5), None);
    }
}
