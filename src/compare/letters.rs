//! Compact letter display: groups of lugs that the data cannot tell apart (after Piepho 2004,
//! "An algorithm for a letter-based representation of all-pairwise comparisons").
//!
//! Each letter is a set of lugs (a column), a clique of the "not significantly different" graph.
//! The display must be valid: two lugs share a letter iff they are not significantly different,
//! and every lug has a letter. It is built as a clique cover of that graph, best lug first:
//!
//! 1. for each lug i not yet in a column and each pair (i, j) not yet sharing one, taken best
//!    first (i, then j ascending, the lug alone before its pairs), a new column {i} or {i, j};
//! 2. the column grows to a maximal clique: every lug, best first, joins when it is not different
//!    from any member (a lug refused once stays refused, so the column is maximal);
//! 3. a column is dropped, from the last back, while every pair and every lug it holds is held by
//!    another column (redundant letters removed).
//!
//! Piepho's insert-and-absorb gives the same display on the usual staircase patterns, but it
//! enumerates every maximal clique, whose number grows exponentially with the lugs when the
//! significant pairs are scattered (a first version here took over a minute for 30 lugs); this
//! cover costs O(k²) per column and has at most one column per pair.
//!
//! The lugs come best first; columns are sorted by their members' positions, so "a" holds the best
//! lug and letters run down the ranking. Letters are a–z, then A–Z, then `[53]`, `[54]`, … .

/// The columns (sets of lug positions, ascending) for `k` lugs, where `differ(i, j)` (i < j) says
/// whether lugs i and j are significantly different. Positions are best first.
pub fn columns(k: usize, differ: impl Fn(usize, usize) -> bool) -> Vec<Vec<usize>> {
    // same[i][j]: lugs i and j are not significantly different (a lug is the same as itself).
    let same: Vec<Vec<bool>> = (0..k)
        .map(|i| {
            (0..k)
                .map(|j| i == j || !differ(i.min(j), i.max(j)))
                .collect()
        })
        .collect();
    // cover[i][j]: columns holding both i and j (cover[i][i]: columns holding i).
    let mut cover = vec![vec![0usize; k]; k];
    let mut cols: Vec<Vec<usize>> = Vec::new();
    let seeds = (0..k).flat_map(|i| (i..k).map(move |j| (i, j)));
    for (i, j) in seeds {
        if !same[i][j] || cover[i][j] > 0 {
            continue;
        }
        let mut col = if i == j { vec![i] } else { vec![i, j] };
        for (candidate, row) in same.iter().enumerate() {
            if !col.contains(&candidate) && col.iter().all(|&m| row[m]) {
                col.push(candidate);
            }
        }
        col.sort_unstable();
        count(&mut cover, &col, 1);
        cols.push(col);
    }
    let mut idx = cols.len();
    while idx > 0 {
        idx -= 1;
        let col = &cols[idx];
        if col.iter().all(|&a| col.iter().all(|&b| cover[a][b] >= 2)) {
            let col = cols.remove(idx);
            count(&mut cover, &col, -1);
        }
    }
    cols.sort();
    cols
}

/// Adds `delta` to the cover counts of every pair (and member) of `col`.
fn count(cover: &mut [Vec<usize>], col: &[usize], delta: isize) {
    for &a in col {
        for &b in col {
            cover[a][b] = cover[a][b].wrapping_add_signed(delta);
        }
    }
}

/// The symbol of column `idx`: a–z, A–Z, then `[n]` with n counted from 1.
pub fn symbol(idx: usize) -> String {
    match idx {
        0..=25 => char::from(b'a' + idx as u8).to_string(),
        26..=51 => char::from(b'A' + (idx - 26) as u8).to_string(),
        _ => format!("[{}]", idx + 1),
    }
}

/// Each lug's letters (in column order) for `k` lugs best first.
pub fn letters(k: usize, differ: impl Fn(usize, usize) -> bool) -> Vec<String> {
    let cols = columns(k, differ);
    let mut out = vec![String::new(); k];
    for (c, col) in cols.iter().enumerate() {
        for &lug in col {
            out[lug].push_str(&symbol(c));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn no_differences_give_one_letter() {
        assert_eq!(letters(3, |_, _| false), ["a", "a", "a"]);
    }

    #[test]
    fn all_different_give_one_letter_each_down_the_ranking() {
        assert_eq!(letters(3, |_, _| true), ["a", "b", "c"]);
    }

    /// The classic staircase: 0 ≠ 2, 0 ≠ 3, 1 ≠ 3 → a, ab, bc, c.
    #[test]
    fn overlapping_groups_of_a_staircase() {
        let sig = [(0, 2), (0, 3), (1, 3)];
        assert_eq!(
            letters(4, |i, j| sig.contains(&(i, j))),
            ["a", "ab", "bc", "c"]
        );
    }

    /// A redundant letter: 0 ≠ 1 only among four lugs leaves {0,2,3} and {1,2,3}; both are needed.
    /// With 0 ≠ 1, 2 ≠ 3 the four columns {0,2} {0,3} {1,2} {1,3} are all needed too.
    #[test]
    fn needed_columns_stay() {
        assert_eq!(letters(4, |i, j| (i, j) == (0, 1)), ["a", "b", "ab", "ab"]);
        let sig = [(0, 1), (2, 3)];
        assert_eq!(
            letters(4, |i, j| sig.contains(&(i, j))),
            ["ab", "cd", "ac", "bd"]
        );
    }

    #[test]
    fn symbols_run_past_z() {
        assert_eq!(symbol(0), "a");
        assert_eq!(symbol(25), "z");
        assert_eq!(symbol(26), "A");
        assert_eq!(symbol(52), "[53]");
    }

    /// 60 lugs with a scattered pattern (three pairs in seven significant): valid, and quick.
    #[test]
    fn cld_of_sixty_lugs_with_scattered_differences_is_valid() {
        let k = 60;
        let differ = |i: usize, j: usize| (i * 31 + j * 17 + i * j) % 7 < 3;
        let cols = columns(k, differ);
        for i in 0..k {
            for j in (i + 1)..k {
                let share = cols.iter().any(|c| c.contains(&i) && c.contains(&j));
                assert_eq!(share, !differ(i, j), "pair ({i}, {j})");
            }
        }
        assert!(cols.len() <= k * (k - 1) / 2);
        assert!(letters(k, differ).iter().all(|l| !l.is_empty()));
    }

    proptest! {
        /// A valid compact letter display for any significance matrix: two lugs share a letter iff
        /// they are not significantly different, every lug has a letter, and no column lies inside
        /// another.
        #[test]
        fn cld_two_lugs_share_a_letter_iff_not_significantly_different(
            k in 1usize..10,
            bits in proptest::collection::vec(any::<bool>(), 45),
        ) {
            let pair_index = |i: usize, j: usize| j * (j - 1) / 2 + i; // i < j < 10 → < 45
            let differ = |i: usize, j: usize| bits[pair_index(i, j)];
            let cols = columns(k, differ);
            for lug in 0..k {
                prop_assert!(cols.iter().any(|c| c.contains(&lug)), "lug {} has no letter", lug);
            }
            for i in 0..k {
                for j in (i + 1)..k {
                    let share = cols.iter().any(|c| c.contains(&i) && c.contains(&j));
                    prop_assert_eq!(share, !differ(i, j), "pair ({}, {})", i, j);
                }
            }
            for (x, a) in cols.iter().enumerate() {
                for (y, b) in cols.iter().enumerate() {
                    if x != y {
                        prop_assert!(!a.iter().all(|m| b.contains(m)), "column {:?} inside {:?}", a, b);
                    }
                }
            }
            for col in &cols {
                for lug in (0..k).filter(|l| !col.contains(l)) {
                    let joins = col.iter().all(|&m| !differ(m.min(lug), m.max(lug)));
                    prop_assert!(!joins, "column {:?} is not maximal: {} fits", col, lug);
                }
            }
            prop_assert!(cols[0].contains(&0), "the first letter holds the best lug");
        }
    }
}
