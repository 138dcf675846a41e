//! Holm–Bonferroni step-down adjustment of the p values of one family (Holm 1979).
//!
//! With the m p values sorted, p_(1) ≤ … ≤ p_(m), the adjusted values are
//!
//! ```text
//! p̃_(i) = max_{j ≤ i} min(1, (m − j + 1) · p_(j))
//! ```
//!
//! and H_(i) is rejected at family-wise level α iff p̃_(i) ≤ α. A member without a test (None)
//! still counts in m, as if its p were 1: the family is every pair of lugs of a condition, so a
//! pair that could not be tested does not make the others look more certain.

/// The adjusted p̃ of each member of `p` (None stays None), in the same order.
pub fn holm(p: &[Option<f64>]) -> Vec<Option<f64>> {
    let m = p.len();
    let mut tested: Vec<(usize, f64)> = p
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.map(|p| (i, p)))
        .collect();
    tested.sort_by(|x, y| x.1.total_cmp(&y.1));
    let mut adjusted = vec![None; m];
    let mut running: f64 = 0.0;
    for (j, &(i, p)) in tested.iter().enumerate() {
        running = running.max(((m - j) as f64 * p).min(1.0));
        adjusted[i] = Some(running);
    }
    adjusted
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[Option<f64>], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(a, b)| (a.unwrap() - b).abs() < 1e-12)
    }

    /// The textbook case (as R's `p.adjust(c(0.01, 0.04, 0.03, 0.005), "holm")`):
    /// sorted 0.005, 0.01, 0.03, 0.04 → 4·0.005, 3·0.01, 2·0.03, max(1·0.04, 0.06).
    #[test]
    fn holm_step_down_of_the_textbook_example() {
        let adjusted = holm(&[Some(0.01), Some(0.04), Some(0.03), Some(0.005)]);
        assert!(close(&adjusted, &[0.03, 0.06, 0.06, 0.02]));
        // At α = 0.05 Holm rejects the two smallest, Bonferroni (0.0125) the same two here.
        let rejected: Vec<bool> = adjusted.iter().map(|p| p.unwrap() <= 0.05).collect();
        assert_eq!(rejected, [true, false, false, true]);
    }

    #[test]
    fn holm_caps_at_one_and_keeps_untested_members_in_m() {
        let adjusted = holm(&[Some(0.5), None, Some(0.02)]);
        assert_eq!(adjusted[1], None);
        assert!((adjusted[2].unwrap() - 0.06).abs() < 1e-12); // m = 3, not 2
        assert_eq!(adjusted[0], Some(1.0));
    }

    #[test]
    fn holm_of_one_test_is_the_test() {
        assert_eq!(holm(&[Some(0.03)]), vec![Some(0.03)]);
        assert!(holm(&[]).is_empty());
    }
}
