//! The pattern check: does the winner remove the gap where the breakdown put it?
//!
//! With b_g the baseline's χ² in group g (observable × operating range × lug band, as in the
//! breakdown) and a_g the winner's, the χ² removed is d_g = b_g − a_g. The check reports
//!
//! ```text
//! top_removed = d_top / b_top                  (top: the group with the largest b_g)
//! similarity  = b·d / (|b| |d|)                (cosine over the baseline's groups; 0 if b or d is 0)
//! matches     = top_removed ≥ 1/2
//! ```

use std::collections::BTreeMap;

use nalgebra::DVector;

use super::super::gap::{group_key, Band, Observable, Range, Residual};
use super::super::report_schema::PatternCheck;

/// A group of the breakdown: (observable, operating range, lug band).
type Group = (Observable, Range, Option<Band>);

/// Compares the χ² the winner removes, group by group, with where the baseline's gap lies.
/// `base` must hold at least one residual.
pub fn pattern(base: &[Residual], winner: &[Residual], ranges: &[Range]) -> PatternCheck {
    let before = chi2_by_group(base, ranges);
    let after = chi2_by_group(winner, ranges);
    let (top, top_chi2) = before
        .iter()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(k, v)| (*k, *v))
        .expect("at least one residual");
    let removed =
        |k: &Group| before.get(k).copied().unwrap_or(0.0) - after.get(k).copied().unwrap_or(0.0);
    let top_removed = removed(&top) / top_chi2.max(f64::MIN_POSITIVE);
    let b = DVector::from_iterator(before.len(), before.values().copied());
    let d = DVector::from_iterator(before.len(), before.keys().map(removed));
    PatternCheck {
        top_group: group_name(top),
        top_group_removed: top_removed,
        similarity: cosine(&b, &d),
        matches: top_removed >= 0.5,
    }
}

/// χ² = Σ r² of each group.
fn chi2_by_group(res: &[Residual], ranges: &[Range]) -> BTreeMap<Group, f64> {
    let mut by: BTreeMap<Group, f64> = BTreeMap::new();
    for r in res {
        *by.entry(group_key(r, ranges)).or_default() += r.r * r.r;
    }
    by
}

/// The cosine similarity b·d / (|b| |d|), 0 when either vector is zero.
fn cosine(b: &DVector<f64>, d: &DVector<f64>) -> f64 {
    let (nb, nd) = (b.norm_squared(), d.norm_squared());
    if nb > 0.0 && nd > 0.0 {
        b.dot(d) / (nb.sqrt() * nd.sqrt())
    } else {
        0.0
    }
}

/// A group's name in the report, e.g. `lug_force_horizontal / high / entry`.
fn group_name((o, range, band): Group) -> String {
    let mut name = format!("{} / {}", o.name(), range.name());
    if let Some(b) = band {
        name.push_str(&format!(" / {b:?}").to_lowercase());
    }
    name
}
