//! Compact letter display: groups of lugs that the data cannot tell apart (Piepho 2004,
//! "An algorithm for a letter-based representation of all-pairwise comparisons", insert and absorb).
//!
//! Each letter is a set of lugs (a column). Start with one column holding every lug. For each
//! significantly different pair (i, j): every column holding both is replaced by two copies, one
//! without i and one without j (insert); then every column contained in another is dropped
//! (absorb). At the end:
//!
//! * two lugs share a letter iff they are not significantly different (no column holds a
//!   significant pair; every other pair is kept together in some column);
//! * every column is maximal (a clique of the "not different" graph that no other column contains);
//! * then a column is dropped while every pair and every lug it covers is covered by another column
//!   (redundant letters removed, from the last column back).
//!
//! The lugs come best first; columns are sorted by their members' positions, so "a" holds the best
//! lug and letters run down the ranking. Letters are a–z, then A–Z, then `[53]`, `[54]`, … .

use std::collections::BTreeSet;

/// The columns (sets of lug positions, sorted) for `k` lugs, where `differ(i, j)` (i < j) says
/// whether lugs i and j are significantly different. Positions are best first.
pub fn columns(k: usize, differ: impl Fn(usize, usize) -> bool) -> Vec<Vec<usize>> {
    if k == 0 {
        return Vec::new();
    }
    let mut cols: Vec<BTreeSet<usize>> = vec![(0..k).collect()];
    for i in 0..k {
        for j in (i + 1)..k {
            if !differ(i, j) {
                continue;
            }
            let mut next = Vec::with_capacity(cols.len() + 1);
            for col in cols {
                if col.contains(&i) && col.contains(&j) {
                    let mut without_i = col.clone();
                    without_i.remove(&i);
                    let mut without_j = col;
                    without_j.remove(&j);
                    next.push(without_i);
                    next.push(without_j);
                } else {
                    next.push(col);
                }
            }
            cols = absorb(next);
        }
    }
    let mut cols = sweep(cols);
    let mut sorted: Vec<Vec<usize>> = cols.drain(..).map(|c| c.into_iter().collect()).collect();
    sorted.sort();
    sorted
}

/// Drops every column contained in another (and duplicates, keeping the first).
fn absorb(cols: Vec<BTreeSet<usize>>) -> Vec<BTreeSet<usize>> {
    let mut kept: Vec<BTreeSet<usize>> = Vec::with_capacity(cols.len());
    for (idx, col) in cols.iter().enumerate() {
        let inside_other = cols.iter().enumerate().any(|(other_idx, other)| {
            other_idx != idx
                && col.is_subset(other)
                && (col.len() < other.len() || other_idx < idx)
        });
        if !inside_other {
            kept.push(col.clone());
        }
    }
    kept
}

/// Drops redundant columns: those whose every pair and every single member is covered elsewhere.
fn sweep(mut cols: Vec<BTreeSet<usize>>) -> Vec<BTreeSet<usize>> {
    let mut idx = cols.len();
    while idx > 0 {
        idx -= 1;
        let covered_elsewhere = {
            let others = || cols.iter().enumerate().filter(|(o, _)| *o != idx).map(|(_, c)| c);
            let col = &cols[idx];
            col.iter().all(|a| {
                others().any(|c| c.contains(a))
                    && col.iter().filter(|b| *b > a).all(|b| others().any(|c| c.contains(a) && c.contains(b)))
            })
        };
        if covered_elsewhere {
            cols.remove(idx);
        }
    }
    cols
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
        assert_eq!(letters(4, |i, j| sig.contains(&(i, j))), ["a", "ab", "bc", "c"]);
    }

    /// A redundant letter: 0 ≠ 1 only among four lugs leaves {0,2,3} and {1,2,3}; both are needed.
    /// With 0 ≠ 1, 2 ≠ 3 the four columns {0,2} {0,3} {1,2} {1,3} are all needed too.
    #[test]
    fn needed_columns_stay() {
        assert_eq!(letters(4, |i, j| (i, j) == (0, 1)), ["a", "b", "ab", "ab"]);
        let sig = [(0, 1), (2, 3)];
        assert_eq!(letters(4, |i, j| sig.contains(&(i, j))), ["ab", "cd", "ac", "bd"]);
    }

    #[test]
    fn symbols_run_past_z() {
        assert_eq!(symbol(0), "a");
        assert_eq!(symbol(25), "z");
        assert_eq!(symbol(26), "A");
        assert_eq!(symbol(52), "[53]");
    }

    proptest! {
        /// A valid compact letter display for any significance matrix: two lugs share a letter iff
        /// they are not significantly different, every lug has a letter, and no column lies inside
        /// another.
        #[test]
        fn cld_two_lugs_share_a_letter_iff_not_significantly_different(
            k in 1usize..9,
            bits in proptest::collection::vec(any::<bool>(), 36),
        ) {
            let pair_index = |i: usize, j: usize| j * (j - 1) / 2 + i; // i < j < 9 → < 36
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
            prop_assert!(cols[0].contains(&0), "the first letter holds the best lug");
        }
    }
}
