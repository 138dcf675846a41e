//! Step 3b, the shrink and the verdict: the best-ranked candidate confirmed or refuted on the
//! withheld points, which played no part in its fit or its rank.
//!
//! ```text
//! shrink = 1 − gap_withheld,after / gap_withheld,before
//! ```
//!
//! An effect is named only when all of these hold, checked in this order:
//! 1. the baseline misses the data by more than the noise: gap > noise gap(N);
//! 2. the best candidate beats the baseline's score by at least `min_score_gain`;
//! 3. its withheld gap shrinks by at least `min_withheld_shrink`; otherwise its status becomes
//!    `overfitting`.

use std::collections::BTreeMap;

use super::super::report_schema::{Settings, Verdict};
use super::baseline::Gap;
use super::rank::Ranked;
use super::runner::PointSims;

/// The verdict on the ranked candidates (best first), and the winner's simulations at every point
/// when an effect is named. Marks the best candidate `overfitting` when it fails the shrink test.
pub fn verdict(
    ranked: &mut [Ranked],
    base: &Gap,
    settings: &Settings,
) -> (Verdict, Option<PointSims>) {
    let mut verdict = Verdict {
        effect: None,
        params: BTreeMap::new(),
        gap_withheld_before: base.withheld,
        gap_withheld_after: base.withheld,
        shrink: 0.0,
        gap_calibration_before: base.calibration,
        gap_calibration_after: base.calibration,
        reason: String::new(),
        pattern: None,
    };
    let best = ranked.iter_mut().find(|f| f.result.status == "fitted");
    if base.all <= base.noise {
        verdict.reason = format!(
            "no unmodelled effect found: the baseline's gap {:.2} is within the measurement noise \
             (a model within it stays below {:.2} for {} residuals)",
            base.all,
            base.noise,
            base.res_all.len()
        );
        return (verdict, None);
    }
    let Some(best) = best else {
        verdict.reason = "no unmodelled effect found: every candidate failed to simulate".into();
        return (verdict, None);
    };
    let r = &mut best.result;
    if r.score_gain < settings.min_score_gain {
        verdict.reason = format!(
            "no unmodelled effect found: the best candidate, {}, improves the calibration score \
             by {:.1}, less than the {:.1} required",
            r.effect.name(),
            r.score_gain,
            settings.min_score_gain
        );
        return (verdict, None);
    }
    let shrink = 1.0 - r.gap_withheld / base.withheld;
    let confirmed = shrink.is_finite() && shrink >= settings.min_withheld_shrink;
    if !confirmed {
        r.status = "overfitting".into();
        verdict.reason = format!(
            "no unmodelled effect found: {} fits the calibration points (gap {:.2} → {:.2}) but \
             not the withheld ones ({:.2} → {:.2}): overfitting",
            r.effect.name(),
            base.calibration,
            r.gap_calibration,
            base.withheld,
            r.gap_withheld
        );
        return (verdict, None);
    }
    verdict.effect = Some(r.effect);
    verdict.params = r.params.clone();
    verdict.gap_withheld_after = r.gap_withheld;
    verdict.shrink = shrink;
    verdict.gap_calibration_after = r.gap_calibration;
    verdict.reason = format!(
        "{} explains the gap: calibration gap {:.2} → {:.2}, withheld {:.2} → {:.2} ({:.0}% \
         smaller) on points the fit never saw",
        r.effect.name(),
        base.calibration,
        r.gap_calibration,
        base.withheld,
        r.gap_withheld,
        100.0 * shrink
    );
    (verdict, best.sims.clone())
}
