//! Lug comparisons a designer can act on: per lug and condition the mean and 95 % interval of each
//! figure over replicate soil beds, each lug's difference from the best, groups of lugs the data
//! cannot tell apart, a rank only where a difference is significant, and how many replicates would
//! resolve a difference that is not.
//!
//! A pure layer beside the diagnosis: it reads [`Replicate`]s (one simulated pass of a lug on one
//! bed under one condition) and knows nothing of the store, the queue or HTTP.
//!
//! # Rules
//!
//! * **Condition**: replicates are grouped by (vertical_load_n, pull_n) as given; conditions come in
//!   ascending load, then pull. Within a condition one replicate per (lug, bed seed) counts, the
//!   last one given: the simulation is deterministic, so a repeated bed is the same data again and
//!   counting it twice would fake replication.
//! * **Figures**: those of the table ([`crate::figures::FIGURES`]), each row holding an
//!   [`Estimate`] of every one (mean, interval, n, group letters).
//! * **Left out**: a replicate whose wheel did not hold the pull (`pull_held: false`, counted in
//!   `not_held`) or with a non-finite figure (counted in `not_finite`) is left out of all the lug's
//!   figures. A figure the replicate does not have (`None`: a power efficiency without drive
//!   torque, a net traction in pull mode, see [`crate::figures`]) leaves it out of that figure
//!   only: that figure's n is below `replicates`, the others keep it. For the figures every
//!   replicate has, every n is `replicates`.
//! * **Mean and interval** ([`interval`]): x̄, s with divisor n − 1, and the 95 % half-width
//!   h = t_{0.975, n−1}·s/√n; None for n < 2. A figure with no replicate left has a NaN mean (null
//!   in JSON, an empty CSV cell).
//! * **Differences** ([`paired`]): for every pair of ranked lugs of a condition and every figure, the
//!   paired t test over their common beds when they share ≥ 2 (replicate k of every lug runs on bed
//!   `run.seed + k`, so the bed's packing cancels), else Welch's test when both n ≥ 2, else no test;
//!   a pair of which one lug has no replicate of the figure has no difference of it.
//! * **Multiplicity** ([`holm`]): Holm's step-down over the m = k(k − 1)/2 pairs of the k ranked
//!   lugs (with n ≥ 1 of the figure) of one condition and figure; significant iff p̃ ≤ α = 0.05. The
//!   family-wise error is then ≤ 5 % per condition and figure. The `ci95` of a difference is the per-comparison 95 %
//!   interval (not widened for multiplicity), so a Holm-insignificant difference can have an
//!   interval that excludes 0.
//! * **Groups** ([`letters`]): a compact letter display of the Holm-significant pairs, letters from
//!   the best mean down; `group` is by `rank_by`, each estimate's by its figure. Lugs with no
//!   replicate of a figure have no letter of it.
//! * **Ranked lugs**: where some lug has ≥ 2 beds of `rank_by`, only those lugs are ranked and
//!   tested; a lug with fewer (one run outside the sweep, n = 1, no interval) is `apart`: no group,
//!   rank or difference, never the best, and no ranked lug is measured against it. Where no lug has
//!   2 beds, every lug with a replicate is in (and none has a rank). A lug with no replicate left
//!   is apart too.
//! * **Rank**: 1 + the number of lugs significantly better by `rank_by` (so lugs that cannot be told
//!   from the best share rank 1); None for n < 2 of `rank_by`. Rows are ordered ranked lugs first,
//!   then the lugs apart, then those without a replicate, each best first by the `rank_by` mean
//!   (the table says which way is better), then by name.
//! * **Difference from best**: this lug − the best lug by `rank_by` mean, the same test and Holm
//!   decision as the groups, so `significant` and the letters agree.
//! * **Replicates to resolve** ([`power`]): for a pair that is not significant with d ≠ 0, the
//!   smallest n with n ≥ ((t_{1−α'/2, n−1} + t_{0.80, n−1})·s/|d|)², α' = α/m, s = s_d (paired) or
//!   sqrt(s_a² + s_b²) (unpaired); None above 1000.
//! * **Pairing gain**: over pairs and figures (every figure of the table) with ≥ 3 common beds and
//!   s_unpaired > 0, the ratio s_d / sqrt(s_a² + s_b²) on the same beds (1 for independent beds, → 0 when the bed dominates:
//!   the paired interval is that much narrower); the median.
//! * **Flags**: `rolling_resistance_negative` when the mean R < 0 (the exit side of the lug pushes
//!   the wheel forward, so T − R exceeds T), `efficiency_above_one` when the mean of the replicates'
//!   F/T exceeds 1 (which follows from R < 0).
//!
//! [`comparison_csv`] writes the table a design script reads; [`verdict`] says what each
//! condition's rows mean in a sentence; [`over_range`] ranks the lugs over a working range (a
//! figure's weighted mean or worst case over a list of pulls, on the same paired beds) by these
//! rules; [`sequential`] runs a comparison one bed at a time and stops each lug when its pairs
//! are decided, at the same family-wise level.

pub mod csv;
pub mod holm;
pub mod interval;
pub mod letters;
pub mod over_range;
pub mod paired;
pub mod power;
pub mod sequential;
mod table;
pub mod verdict;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::figures::{Figure, FigureValues, Measured};

pub use self::csv::{comparison_csv, csv_header};
pub use table::compare;

/// The family-wise significance level of the pairs of one condition and figure.
pub const ALPHA: f64 = 0.05;

/// One simulated replicate: a lug on one bed under one condition.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Replicate {
    /// The lug's name.
    pub lug: String,
    /// The condition's vertical load (N).
    pub vertical_load_n: f64,
    /// The condition's pull (N). In slip mode the measured drawbar pull is not a condition: the
    /// caller passes what identifies the condition, grouped as given.
    pub pull_n: f64,
    /// `run.seed` of the bed: replicate k of every lug of one comparison shares it (pairing).
    pub bed_seed: u64,
    /// False when the wheel did not hold the pull: left out of the means, counted in `not_held`.
    pub pull_held: bool,
    /// Its figures ([`crate::figures::Measured`]); a figure it does not have is `None`.
    pub figures: FigureValues,
}

impl Replicate {
    /// The replicate of one simulation of `lug` on bed `bed_seed` under (load, pull).
    pub fn of(lug: &str, condition: (f64, f64), bed_seed: u64, m: &Measured) -> Replicate {
        Replicate {
            lug: lug.to_string(),
            vertical_load_n: condition.0,
            pull_n: condition.1,
            bed_seed,
            pull_held: m.pull_held,
            figures: m.values,
        }
    }
}

/// The comparison of every condition's lugs.
#[derive(Serialize, utoipa::ToSchema, Clone, Debug)]
pub struct Comparison {
    /// The figure that sets `group`, `rank` and `difference_from_best`.
    pub rank_by: Figure,
    /// Family-wise level per condition and figure (Holm): 0.05.
    pub alpha: f64,
    /// Per condition (load, pull ascending), best first by the `rank_by` mean.
    pub rows: Vec<ComparisonRow>,
    /// Every pair of lugs (with a replicate) of a condition, for every figure; `a` ranks above `b`
    /// by `rank_by`.
    pub pairs: Vec<PairDifference>,
    /// How much pairing on common beds shrank the scatter of differences; None when no pair has
    /// ≥ 3 common beds.
    pub pairing: Option<PairingGain>,
    /// Per condition, in the order of `rows`, what the rows say in words ([`verdict`]).
    pub verdicts: Vec<verdict::ConditionVerdict>,
}

/// One lug under one condition: its `comparison.csv` line ([`csv`]) and what the tests say.
#[derive(Serialize, utoipa::ToSchema, Clone, Debug)]
pub struct ComparisonRow {
    /// The lug's name.
    pub lug: String,
    /// Vertical load (N).
    pub vertical_load_n: f64,
    /// Pull (N).
    pub pull_n: f64,
    /// Replicates held and finite; a figure's own n is this less the replicates that lack it.
    pub replicates: usize,
    /// Every figure of the table, by its key: mean, 95 % interval, n and group letters.
    pub figures: BTreeMap<Figure, Estimate>,
    /// Letters by `rank_by`: "a" holds the best; lugs sharing a letter cannot be told apart. Empty
    /// when no replicate is left.
    pub group: String,
    /// 1 + the number of lugs significantly better by `rank_by`; None when its n < 2.
    pub rank: Option<usize>,
    /// Replicates whose wheel did not hold the pull (left out).
    pub not_held: usize,
    /// Replicates held but with a non-finite figure (left out).
    pub not_finite: usize,
    /// This lug − the best lug by `rank_by`; None for the best lug itself and for a lug with no
    /// replicate of `rank_by` left.
    pub difference_from_best: Option<Difference>,
    /// Not in the ranking: a lug with fewer than 2 beds of `rank_by` under a condition where
    /// another lug has 2 or more (a run outside the comparison), or with no replicate left. It has
    /// no group, rank or difference, is never the best and no lug is measured against it; shown
    /// apart as another run under this condition.
    pub apart: bool,
    /// `rolling_resistance_negative`, `efficiency_above_one`.
    pub flags: Vec<String>,
}

impl ComparisonRow {
    /// The estimate of `f` (every row has one for every figure).
    pub fn estimate(&self, f: Figure) -> Estimate {
        self.figures.get(&f).cloned().unwrap_or_default()
    }
}

/// One figure of one lug under one condition.
#[derive(Serialize, utoipa::ToSchema, Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Mean over the replicates that have the figure; null when none has.
    #[schema(value_type = Option<f64>)]
    pub mean: f64,
    /// Half-width of its 95 % t interval; None when n < 2.
    pub ci95: Option<f64>,
    /// Replicates with this figure.
    pub n: usize,
    /// Its group letters by this figure ("a" holds the best); empty when n = 0.
    pub group: String,
}

impl Default for Estimate {
    fn default() -> Estimate {
        Estimate {
            mean: f64::NAN,
            ci95: None,
            n: 0,
            group: String::new(),
        }
    }
}

/// A difference of one figure between two lugs of one condition, and what the data say of it.
#[derive(Serialize, utoipa::ToSchema, Clone, Debug, PartialEq)]
pub struct Difference {
    /// The figure.
    pub figure: Figure,
    /// The reference lug: the best one in `difference_from_best`, `b` in a [`PairDifference`].
    pub best_lug: String,
    /// This lug − the reference: d̄ over the common beds when paired, else the difference of means.
    pub mean: f64,
    /// Half-width of the per-comparison 95 % interval of `mean` (not adjusted for multiplicity).
    pub ci95: Option<f64>,
    /// Beds the two lugs share.
    pub pairs: usize,
    /// Whether the paired test was used (≥ 2 common beds).
    pub paired: bool,
    /// Two-sided p value of the test (None when there is no test).
    pub p_value: Option<f64>,
    /// Holm-adjusted p over the pairs of the condition and figure.
    pub p_holm: Option<f64>,
    /// p_holm ≤ alpha.
    pub significant: bool,
    /// When not significant and the difference is nonzero: replicates per lug that would resolve
    /// it (80 % power at α/m); None when significant, zero, unknown, or more than 1000.
    pub replicates_to_resolve: Option<usize>,
}

/// The difference a − b of one figure between two lugs of one condition.
#[derive(Serialize, utoipa::ToSchema, Clone, Debug)]
pub struct PairDifference {
    /// Vertical load (N).
    pub vertical_load_n: f64,
    /// Pull (N).
    pub pull_n: f64,
    /// The lug ranked higher by `rank_by`.
    pub a: String,
    /// The lug ranked lower.
    pub b: String,
    /// The figure.
    pub figure: Figure,
    /// a − b.
    pub difference: Difference,
    /// s_d of the paired differences (paired only).
    pub sd_paired: Option<f64>,
    /// sqrt(s_a² + s_b²): over the common beds when paired, else over each lug's beds.
    pub sd_unpaired: Option<f64>,
}

/// How much pairing shrinks the scatter of lug-to-lug differences.
#[derive(Serialize, utoipa::ToSchema, Clone, Debug, PartialEq)]
pub struct PairingGain {
    /// The (pair, figure) ratios behind the median.
    pub pairs: usize,
    /// Median of s_d / sqrt(s_a² + s_b²) on the same common beds (< 1: pairing helps).
    pub median_sd_ratio: f64,
}
