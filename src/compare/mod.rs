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
//! * **Left out**: a replicate whose wheel did not hold the pull (`pull_held: false`, counted in
//!   `not_held`) or with a non-finite figure (counted in `not_finite`) is left out of all the lug's
//!   figures, so every figure of a row has the same n (`replicates`).
//! * **Mean and interval** ([`interval`]): x̄, s with divisor n − 1, and the 95 % half-width
//!   h = t_{0.975, n−1}·s/√n; None for n < 2. A row with no replicate left has NaN means (null in
//!   JSON, an empty CSV cell).
//! * **Differences** ([`paired`]): for every pair of lugs of a condition and every figure, the
//!   paired t test over their common beds when they share ≥ 2 (replicate k of every lug runs on bed
//!   `run.seed + k`, so the bed's packing cancels), else Welch's test when both n ≥ 2, else no test.
//! * **Multiplicity** ([`holm`]): Holm's step-down over the m = k(k − 1)/2 pairs of the k lugs
//!   (with n ≥ 1) of one condition and figure; significant iff p̃ ≤ α = 0.05. The family-wise error
//!   is then ≤ 5 % per condition and figure. The `ci95` of a difference is the per-comparison 95 %
//!   interval (not widened for multiplicity), so a Holm-insignificant difference can have an
//!   interval that excludes 0.
//! * **Groups** ([`letters`]): a compact letter display of the Holm-significant pairs, letters from
//!   the best mean down; `group` is by `rank_by`, `groups` by every figure. Lugs with no replicate
//!   left have no letter.
//! * **Rank**: 1 + the number of lugs significantly better by `rank_by` (so lugs that cannot be told
//!   from the best share rank 1); None for n < 2. Rows are ordered best first by the `rank_by`
//!   mean (higher is better for T, F and F/T; lower for R, slip and sinkage), then by name.
//! * **Difference from best**: this lug − the best lug by `rank_by` mean, the same test and Holm
//!   decision as the groups, so `significant` and the letters agree.
//! * **Replicates to resolve** ([`power`]): for a pair that is not significant with d ≠ 0, the
//!   smallest n with n ≥ ((t_{1−α'/2, n−1} + t_{0.80, n−1})·s/|d|)², α' = α/m, s = s_d (paired) or
//!   sqrt(s_a² + s_b²) (unpaired); None above 1000.
//! * **Pairing gain**: over pairs and figures with ≥ 3 common beds and s_unpaired > 0, the ratio
//!   s_d / sqrt(s_a² + s_b²) on the same beds (1 for independent beds, → 0 when the bed dominates:
//!   the paired interval is that much narrower); the median.
//! * **Flags**: `rolling_resistance_negative` when the mean R < 0 (the exit side of the lug pushes
//!   the wheel forward, so T − R exceeds T), `efficiency_above_one` when the mean of the replicates'
//!   F/T exceeds 1 (which follows from R < 0).
//!
//! [`comparison_csv`] writes the table a design script reads.

pub mod csv;
pub mod holm;
pub mod interval;
pub mod letters;
pub mod paired;
pub mod power;
mod table;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

pub use self::csv::{comparison_csv, CSV_HEADER};
pub use table::compare;

/// The family-wise significance level of the pairs of one condition and figure.
pub const ALPHA: f64 = 0.05;

/// One figure of a lug's replicate, the six the comparison reports.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    utoipa::ToSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Figure {
    /// Thrust T (N), the lug's forward force.
    ThrustN,
    /// Rolling resistance R (N).
    RollingResistanceN,
    /// Tractive force F = T − R (N).
    TractiveForceN,
    /// Tractive efficiency F/T; the default ranking.
    #[default]
    TractiveEfficiency,
    /// Slip.
    Slip,
    /// Sinkage (m).
    SinkageM,
}

impl Figure {
    /// The six, in the CSV's column order.
    pub const ALL: [Figure; 6] = [
        Figure::ThrustN,
        Figure::RollingResistanceN,
        Figure::TractiveForceN,
        Figure::TractiveEfficiency,
        Figure::Slip,
        Figure::SinkageM,
    ];

    /// The serde name (`thrust_n`, …), also the prefix of its CSV columns.
    pub fn key(self) -> &'static str {
        match self {
            Figure::ThrustN => "thrust_n",
            Figure::RollingResistanceN => "rolling_resistance_n",
            Figure::TractiveForceN => "tractive_force_n",
            Figure::TractiveEfficiency => "tractive_efficiency",
            Figure::Slip => "slip",
            Figure::SinkageM => "sinkage_m",
        }
    }

    /// Whether a larger value is the better lug: thrust, tractive force and efficiency; for
    /// rolling resistance, slip and sinkage smaller is better.
    pub fn higher_is_better(self) -> bool {
        matches!(
            self,
            Figure::ThrustN | Figure::TractiveForceN | Figure::TractiveEfficiency
        )
    }

    /// The figure named `s` (its [`key`](Self::key)).
    pub fn parse(s: &str) -> Option<Figure> {
        Figure::ALL.into_iter().find(|f| f.key() == s)
    }

    /// This figure of `r`.
    pub fn of(self, r: &Replicate) -> f64 {
        match self {
            Figure::ThrustN => r.thrust_n,
            Figure::RollingResistanceN => r.rolling_resistance_n,
            Figure::TractiveForceN => r.tractive_force_n,
            Figure::TractiveEfficiency => r.tractive_efficiency,
            Figure::Slip => r.slip,
            Figure::SinkageM => r.sinkage_m,
        }
    }
}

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
    /// Thrust T (N).
    pub thrust_n: f64,
    /// Rolling resistance R (N).
    pub rolling_resistance_n: f64,
    /// Tractive force F (N).
    pub tractive_force_n: f64,
    /// Tractive efficiency F/T.
    pub tractive_efficiency: f64,
    /// Slip.
    pub slip: f64,
    /// Sinkage (m).
    pub sinkage_m: f64,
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
}

/// One lug under one condition. The fields up to `group` are the columns of `comparison.csv`.
#[derive(Serialize, utoipa::ToSchema, Clone, Debug)]
pub struct ComparisonRow {
    /// The lug's name.
    pub lug: String,
    /// Vertical load (N).
    pub vertical_load_n: f64,
    /// Pull (N).
    pub pull_n: f64,
    /// Replicates held and finite: the n of every figure below.
    pub replicates: usize,
    /// Mean thrust (N).
    pub thrust_n_mean: f64,
    /// Half-width of its 95 % t interval (N); None when n < 2.
    pub thrust_n_ci95: Option<f64>,
    /// Mean rolling resistance (N).
    pub rolling_resistance_n_mean: f64,
    /// Half-width of its 95 % interval (N).
    pub rolling_resistance_n_ci95: Option<f64>,
    /// Mean tractive force (N).
    pub tractive_force_n_mean: f64,
    /// Half-width of its 95 % interval (N).
    pub tractive_force_n_ci95: Option<f64>,
    /// Mean of the replicates' F/T.
    pub tractive_efficiency_mean: f64,
    /// Half-width of its 95 % interval.
    pub tractive_efficiency_ci95: Option<f64>,
    /// Mean slip.
    pub slip_mean: f64,
    /// Half-width of its 95 % interval.
    pub slip_ci95: Option<f64>,
    /// Mean sinkage (m).
    pub sinkage_m_mean: f64,
    /// Half-width of its 95 % interval (m).
    pub sinkage_m_ci95: Option<f64>,
    /// Letters by `rank_by`: "a" holds the best; lugs sharing a letter cannot be told apart. Empty
    /// when no replicate is left.
    pub group: String,
    /// Letters for every figure.
    pub groups: BTreeMap<Figure, String>,
    /// 1 + the number of lugs significantly better by `rank_by`; None when n < 2.
    pub rank: Option<usize>,
    /// Replicates whose wheel did not hold the pull (left out).
    pub not_held: usize,
    /// Replicates held but with a non-finite figure (left out).
    pub not_finite: usize,
    /// This lug − the best lug by `rank_by`; None for the best lug itself and for a lug with no
    /// replicate left.
    pub difference_from_best: Option<Difference>,
    /// `rolling_resistance_negative`, `efficiency_above_one`.
    pub flags: Vec<String>,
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
