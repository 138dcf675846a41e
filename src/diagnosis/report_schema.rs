//! The types of a diagnosis's report.json (schema `lugdem.diagnosis/1`): what a diagnosis
//! reports. Rendering it as files is [`crate::artefacts::diagnosis`].

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::effects::{Effect, ProfileForm};
use super::gap::{BreakdownRow, Scatter};

/// The schema tag of a report.
pub const REPORT_SCHEMA: &str = "lugdem.diagnosis/1";

/// Reads a number that JSON holds as null where it was not finite (serde_json writes NaN and ±∞
/// as null): a failed candidate's gaps, say. Null reads back as NaN.
pub(crate) fn nan_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A diagnosis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct DiagnosisReport {
    /// `lugdem.diagnosis/1`.
    pub schema: String,
    /// The data set's description.
    pub description: String,
    /// Gap of the baseline over all points.
    #[serde(deserialize_with = "nan_null")]
    pub baseline_gap: f64,
    /// Gap of the baseline on the calibration points.
    #[serde(deserialize_with = "nan_null")]
    pub baseline_gap_calibration: f64,
    /// Gap of the baseline on the withheld points.
    #[serde(deserialize_with = "nan_null")]
    pub baseline_gap_withheld: f64,
    /// The gap a model within the noise stays below, for this number of residuals.
    #[serde(deserialize_with = "nan_null")]
    pub noise_gap: f64,
    /// Residuals behind `baseline_gap`.
    pub residual_count: usize,
    /// The simulation's seed-to-seed scatter, part of the noise.
    pub scatter: Scatter,
    /// Where the gap lies: χ² by observable, range and band, largest first.
    pub breakdown: Vec<BreakdownRow>,
    /// The candidate effects, best score first.
    pub candidates: Vec<CandidateResult>,
    /// The conclusion.
    pub verdict: Verdict,
    /// Point by point: measured, baseline, and the winning effect's model.
    pub points: Vec<PointReport>,
    /// How it was run.
    pub settings: Settings,
    /// Simulations run.
    pub simulations: usize,
    /// Wall time (s).
    #[serde(deserialize_with = "nan_null")]
    pub wall_s: f64,
}

/// One candidate effect, fitted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct CandidateResult {
    /// The effect.
    pub effect: Effect,
    /// Its profile form (`depth_profile` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub form: Option<ProfileForm>,
    /// Fitted parameters by name.
    pub params: BTreeMap<String, f64>,
    /// Gap left on the calibration points.
    #[serde(deserialize_with = "nan_null")]
    pub gap_calibration: f64,
    /// Gap on the withheld points with the fitted parameters.
    #[serde(deserialize_with = "nan_null")]
    pub gap_withheld: f64,
    /// BIC-style score on the calibration points, χ² + k·ln N (lower is better).
    #[serde(deserialize_with = "nan_null")]
    pub score: f64,
    /// Baseline's score minus this one (positive: better than the baseline).
    #[serde(deserialize_with = "nan_null")]
    pub score_gain: f64,
    /// Simulated parameter sets.
    pub evaluations: usize,
    /// `fitted`, `overfitting` (helps the calibration points only) or `failed`.
    pub status: String,
    /// Why it failed, or other remarks.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
    /// Every parameter set tried, with its calibration gap.
    pub trace: Vec<TraceRow>,
}

/// One evaluation of the fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct TraceRow {
    /// Parameters by name.
    pub params: BTreeMap<String, f64>,
    /// Gap on the calibration points (infinite: the simulation failed).
    #[serde(deserialize_with = "nan_null")]
    pub gap_calibration: f64,
}

/// The conclusion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Verdict {
    /// The unmodelled effect found, or null: "no unmodelled effect found".
    pub effect: Option<Effect>,
    /// Its fitted parameters.
    pub params: BTreeMap<String, f64>,
    /// Gap on the withheld points, baseline.
    #[serde(deserialize_with = "nan_null")]
    pub gap_withheld_before: f64,
    /// Gap on the withheld points with the effect (= before when none is found).
    #[serde(deserialize_with = "nan_null")]
    pub gap_withheld_after: f64,
    /// 1 − after/before.
    #[serde(deserialize_with = "nan_null")]
    pub shrink: f64,
    /// Gap on the calibration points, baseline.
    #[serde(deserialize_with = "nan_null")]
    pub gap_calibration_before: f64,
    /// Gap on the calibration points with the effect.
    #[serde(deserialize_with = "nan_null")]
    pub gap_calibration_after: f64,
    /// In words.
    pub reason: String,
    /// Whether the winner removes the residual pattern that the breakdown found.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pattern: Option<PatternCheck>,
}

/// Does the winner remove the gap where the breakdown put it?
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct PatternCheck {
    /// The breakdown's largest group, e.g. `sinkage / high`.
    pub top_group: String,
    /// Fraction of that group's χ² that the winner removes.
    #[serde(deserialize_with = "nan_null")]
    pub top_group_removed: f64,
    /// Cosine similarity between the baseline's χ² by group and the χ² removed by group.
    #[serde(deserialize_with = "nan_null")]
    pub similarity: f64,
    /// True when the winner removes at least half of the top group's χ².
    pub matches: bool,
}

/// One observation in the point-by-point table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ObservationRow {
    /// Observable name.
    pub observable: String,
    /// Lug angle (°) or position (m), where it applies.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub at: Option<f64>,
    /// Measured value.
    #[serde(deserialize_with = "nan_null")]
    pub measured: f64,
    /// Its uncertainty.
    #[serde(deserialize_with = "nan_null")]
    pub sigma: f64,
    /// Baseline simulation (mean over seeds).
    #[serde(deserialize_with = "nan_null")]
    pub baseline: f64,
    /// Normalised residual of the baseline.
    #[serde(deserialize_with = "nan_null")]
    pub residual_baseline: f64,
    /// The winner's simulation, if an effect was found.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub winner: Option<f64>,
    /// The winner's normalised residual.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual_winner: Option<f64>,
}

/// One operating point in the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct PointReport {
    /// Its id.
    pub id: String,
    /// `calibration` or `withheld`.
    pub split: String,
    /// Operating range: `low` or `high` pull (pull mode), `low_slip` or `high_slip` (slip mode).
    pub range: String,
    /// Lug section name; `none` for a wheel without lugs.
    pub lug: String,
    /// Vertical load (N).
    #[serde(deserialize_with = "nan_null")]
    pub vertical_load_n: f64,
    /// `pull` (the pull prescribed, the slip measured) or `slip` (the slip prescribed, the
    /// drawbar pull measured). Reports written before slip mode read as `pull`.
    #[serde(default = "pull_mode")]
    pub mode: String,
    /// The prescribed pull (N), pull mode.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pull_n: Option<f64>,
    /// The prescribed slip, slip mode.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip: Option<f64>,
    /// The observations.
    pub observations: Vec<ObservationRow>,
}

fn pull_mode() -> String {
    "pull".into()
}

/// A candidate to try: an effect name, or an object with the effect and its profile form.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum CandidateSpec {
    /// Just the effect.
    Name(Effect),
    /// The effect with options.
    Full {
        /// The effect.
        effect: Effect,
        /// Profile form (depth_profile only).
        #[serde(default)]
        form: ProfileForm,
    },
}

impl CandidateSpec {
    /// The effect.
    pub fn effect(&self) -> Effect {
        match *self {
            CandidateSpec::Name(e) | CandidateSpec::Full { effect: e, .. } => e,
        }
    }

    /// The profile form.
    pub fn form(&self) -> ProfileForm {
        match *self {
            CandidateSpec::Name(_) => ProfileForm::Linear,
            CandidateSpec::Full { form, .. } => form,
        }
    }
}

/// How a diagnosis runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// Candidates to fit. Default: all five.
    pub candidates: Vec<CandidateSpec>,
    /// Parameter sets simulated per candidate (the optimiser's budget). Default 10.
    pub evaluations: usize,
    /// Bed seeds averaged per operating point. Default 2 (at least 2 to estimate the scatter).
    pub seeds: usize,
    /// First bed seed; seeds are first_seed, first_seed + 1, …; default the baseline's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_seed: Option<u64>,
    /// Least score gain (BIC units) for a candidate to count as better than the baseline.
    /// Default 6 ("strong" evidence).
    #[serde(deserialize_with = "nan_null")]
    pub min_score_gain: f64,
    /// Least withheld-gap shrink for the winner not to count as overfitting. Default 0.1.
    #[serde(deserialize_with = "nan_null")]
    pub min_withheld_shrink: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            candidates: super::effects::ALL
                .iter()
                .map(|&e| CandidateSpec::Name(e))
                .collect(),
            evaluations: 10,
            seeds: 2,
            first_seed: None,
            min_score_gain: 6.0,
            min_withheld_shrink: 0.1,
        }
    }
}

/// Most evaluations per candidate.
pub const MAX_EVALUATIONS: usize = 100;
/// Most seeds per point.
pub const MAX_SEEDS: usize = 16;

impl Settings {
    /// Checks ranges, naming the first bad field.
    pub fn validate(&self) -> Result<(), super::DiagnosisError> {
        let bad = |f: &str, m: &str| super::DiagnosisError::Settings {
            field: f.into(),
            message: m.into(),
        };
        if self.candidates.is_empty() {
            return Err(bad("candidates", "give at least one candidate effect"));
        }
        if !(1..=MAX_EVALUATIONS).contains(&self.evaluations) {
            return Err(bad("evaluations", "must be between 1 and 100"));
        }
        if !(1..=MAX_SEEDS).contains(&self.seeds) {
            return Err(bad("seeds", "must be between 1 and 16"));
        }
        if !(self.min_score_gain.is_finite() && self.min_score_gain >= 0.0) {
            return Err(bad("min_score_gain", "must be a finite number ≥ 0"));
        }
        if !(self.min_withheld_shrink.is_finite() && (0.0..1.0).contains(&self.min_withheld_shrink))
        {
            return Err(bad("min_withheld_shrink", "must be in [0, 1)"));
        }
        Ok(())
    }
}
