//! One wheel pass over a settled bed: the result types and [`run`], the loop around a
//! [`WheelPass`] (`super::pass`, which holds the wheel's dynamics and the placement it starts
//! from) that reports progress, takes snapshots and honours cancellation.
//!
//! # What a result promises
//! Every figure of a [`RunResult`] is finite: a pass whose steady means are not is an error
//! ([`RunError::NotFinite`], naming the figure and why), never a result with nulls. A wheel that
//! could not hold its pull is a result, not an error: `pull_held: false`, `ended_by:
//! "dragged_back"`, `stopped_reason` and `dragged_back_m` say what happened (criterion in
//! [`super::hold`]), and the slip over what was measured is above 1. When the figures' window
//! holds less than one lug passage, the lug's passage figures (`lug.*`, `lug_forces`) are means
//! over part of a passage, not a lug's passage average, and a wheel that takes no drive power has
//! no power efficiency (reported as 0): `meaningful_figures` then lists the figures that are
//! meaningful (see [`super::measure`]). `uncertainty` gives the standard error of each steady
//! mean by batch means over lug passages and a steadiness check ([`super::batches`]); with fewer
//! than 2 passages in the window it holds no standard errors (absent, not null).

use serde::{Deserialize, Serialize};

use crate::dem::{DemError, Disc, World};

use super::batches::Uncertainty;
use super::geometry::WheelShape;
use super::measure::LugForceBin;
use super::pass::{Stepped, WheelPass};
use super::soundness::Unsound;
use super::spec::{Scenario, SpecError};

/// Verlet skin during a wheel pass, as a fraction of the smallest radius (the bed settles with the
/// core's default 0.25): measured on the seed-preliminary pass, 0.5 halves the rebuilds and saves 5%
/// of the wall time.
pub const WHEEL_SKIN_FRACTION: f64 = 0.5;

/// Result schema version.
pub const SCHEMA: &str = "lugdem.run/1";

/// A single lug's share of the wheel's mean force (N).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LugShare {
    /// Thrust T.
    pub thrust_n: f64,
    /// Rolling resistance R.
    pub rolling_resistance_n: f64,
    /// Tractive force F = T − R.
    pub tractive_force_n: f64,
    /// F / T.
    pub tractive_efficiency: f64,
}

/// The wheel as a whole, steady-state means.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WheelSummary {
    /// Mean horizontal force of the soil on the wheel, from all its contacts (N).
    pub net_traction_n: f64,
    /// Mean horizontal force on the rim alone (N).
    pub rim_traction_n: f64,
    /// Lugs' tractive force plus the rim's: equals `net_traction_n`, summed independently (N).
    pub lugs_plus_rim_n: f64,
    /// The pull applied (mode `pull`), or the drawbar pull measured (mode `slip`) (N).
    pub pull_n: f64,
    /// Mean vertical force of the soil on the wheel (N).
    pub vertical_reaction_n: f64,
    /// Mean torque that keeps the wheel turning (N·m, in the direction of rotation).
    pub drive_torque_nm: f64,
    /// Mean forward speed (m/s).
    pub speed_m_s: f64,
    /// Drawbar power over input power, P·v/(T_drive·ω).
    pub power_efficiency: f64,
}

/// Why a pass ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EndedBy {
    /// The set duration.
    Duration,
    /// The wheel reached the far end of the bin (within a quarter of its radius of the wall) after
    /// the transient and at least half as long again; the means cover what was run. In slip mode
    /// the wall line at the rear ([`super::hold`]) is an end of the bin too.
    EndOfBin,
    /// Pull mode: the wheel could not hold the pull and was stopped being dragged backwards
    /// ([`super::hold`]); `pull_held` is false.
    DraggedBack,
}

/// One sample of the time series.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time (s).
    pub time_s: f64,
    /// Wheel centre x (m).
    pub x_m: f64,
    /// Wheel centre y (m).
    pub y_m: f64,
    /// Forward speed (m/s).
    pub speed_m_s: f64,
    /// Instantaneous slip.
    pub slip: f64,
    /// Instantaneous sinkage (m).
    pub sinkage_m: f64,
    /// Soil force on the wheel, horizontal (N).
    pub net_traction_n: f64,
    /// Soil force on the wheel, vertical (N).
    pub vertical_n: f64,
    /// Drive torque (N·m).
    pub drive_torque_nm: f64,
}

/// The numbers of a run: what `result.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Schema version.
    pub schema: String,
    /// The full scenario run.
    pub inputs: Scenario,
    /// Steady-state slip.
    pub slip: f64,
    /// Its standard deviation over the steady part.
    pub slip_std: f64,
    /// Steady-state sinkage (m).
    pub sinkage_m: f64,
    /// Its standard deviation (m).
    pub sinkage_std_m: f64,
    /// Steady-state sinkage below the bed-mean initial surface (m), walls' margins excluded (see
    /// [`super::measure`]); absent in results recorded before it was measured.
    #[serde(default)]
    pub sinkage_bed_mean_m: Option<f64>,
    /// Sinkage at the end of the static phase (m), local definition as `sinkage_m`; only with
    /// `run.static_s` > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub static_sinkage_m: Option<f64>,
    /// Mean vertical reaction of the soil over the last quarter of the static phase (N): it
    /// balances the vertical load once the wheel has come to rest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub static_vertical_reaction_n: Option<f64>,
    /// A single lug's thrust, rolling resistance, tractive force and efficiency.
    pub lug: LugShare,
    /// The wheel as a whole.
    pub wheel: WheelSummary,
    /// Start and end of the averaging window (s).
    pub steady_window_s: [f64; 2],
    /// Why the pass ended: the set duration, the wheel reaching the far end of the bin, or the
    /// wheel dragged back.
    pub ended_by: EndedBy,
    /// Whether the wheel held its pull (mode `pull`; always true in mode `slip`). Results recorded
    /// before it was judged read as held.
    #[serde(default = "held")]
    pub pull_held: bool,
    /// Why the pass stopped before its end, in words; only when it did (dragged back).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_reason: Option<String>,
    /// How far the wheel's centre was dragged back from where it was set down (m, positive); only
    /// when `pull_held` is false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dragged_back_m: Option<f64>,
    /// The figures that are meaningful, by their result.json paths, when some are not: with less
    /// than one lug passage in the window the lug's passage figures are left out (their values are
    /// means over part of a passage), and with a drive torque ≤ 0 the power efficiency (0). Absent
    /// when every figure is meaningful.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub meaningful_figures: Option<Vec<String>>,
    /// Why the pass is not a measurement of a wheel on soil, when it is not (its wheel near the
    /// floor, discs stopped at a wall: [`super::soundness`]): such a result is kept out of
    /// comparisons and objectives. Absent for a sound pass and in results recorded before it was
    /// judged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unsound: Option<Vec<Unsound>>,
    /// Lug passages in the window.
    pub lug_passages: f64,
    /// The standard errors of the steady means by batch means over lug passages, and the
    /// steadiness check ([`super::batches`]); in every new result, absent in results recorded
    /// before it was measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<Uncertainty>,
    /// Mean reaction on a lug against its angle from bottom dead centre.
    pub lug_forces: Vec<LugForceBin>,
    /// Time series.
    pub time_series: Vec<Sample>,
    /// Discs, steps and wall time.
    pub performance: Performance,
}

/// How long the run took.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Performance {
    /// Discs.
    pub particles: usize,
    /// Steps.
    pub steps: u64,
    /// Wall time of the pass, bed preparation excluded (s).
    pub wall_s: f64,
    /// Neighbour-list rebuilds during the pass.
    pub rebuilds: u64,
    /// Discs stopped at a wall during the pass, more than half a radius past its plane
    /// (`lugdem_dem::walls`): something pressed them harder than the wall's spring holds. 0 in
    /// results recorded before it was counted.
    #[serde(default)]
    pub wall_stops: u64,
}

impl RunResult {
    /// Whether the pass measured a wheel on soil ([`super::soundness`]).
    pub fn is_sound(&self) -> bool {
        self.unsound.is_none()
    }
}

/// `pull_held` of a result recorded before it was judged.
fn held() -> bool {
    true
}

/// Disc states at one time, by disc id.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Time (s).
    pub time_s: f64,
    /// Discs ordered by id.
    pub discs: Vec<Disc>,
    /// Wheel centre and turn angle at that time.
    pub wheel_centre_m: [f64; 2],
    /// Turn angle (rad, clockwise).
    pub wheel_theta_rad: f64,
}

/// Everything a run produces.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The numbers.
    pub result: RunResult,
    /// The bed before the pass.
    pub initial: Snapshot,
    /// The bed after the pass.
    pub last: Snapshot,
    /// Snapshots every `snapshot_interval_s`.
    pub snapshots: Vec<Snapshot>,
    /// The wheel's shape, for drawing.
    pub shape: WheelShape,
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The spec is unusable.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The DEM refused or blew up.
    #[error(transparent)]
    Dem(#[from] DemError),
    /// The wheel reached the end of the bin before a usable steady part.
    #[error(
        "the wheel reached {} end of the bin at t = {time_s:.3} s (x = {x_m:.3} m), too early for a \
         steady part: shorten the transient, widen the bin or start the wheel {}",
        if *rear { "the rear" } else { "the far" },
        if *rear { "further forward" } else { "further back" }
    )]
    EndOfBin {
        /// Time.
        time_s: f64,
        /// Wheel centre x.
        x_m: f64,
        /// The rear end (the wall line at the left wall, slip mode driving backwards).
        rear: bool,
    },
    /// The wheel's state became non-finite.
    #[error("the wheel's motion blew up at t = {time_s:.4} s (non-finite position or velocity): lower the time step or the loads")]
    WheelBlowUp {
        /// Time.
        time_s: f64,
    },
    /// A figure of the result came out non-finite: the pass is no result.
    #[error("`{figure}` is not finite: {reason}")]
    NotFinite {
        /// The figure's path in result.json, e.g. `lug.tractive_efficiency`.
        figure: &'static str,
        /// Why, e.g. "the measuring window held no step".
        reason: String,
    },
    /// Cancelled by the caller.
    #[error("cancelled")]
    Cancelled,
}

/// Runs `scenario` on a settled bed (prepared for `scenario.bed_spec()`): the loop around a
/// [`WheelPass`]. `progress(f)` is called with the completed fraction about 200 times and at the
/// end, and returns false to cancel; disc snapshots are taken every `run.snapshot_interval_s`.
pub fn run(
    scenario: &Scenario,
    settled: &World,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<RunOutput, RunError> {
    let mut pass = WheelPass::new(scenario, settled)?;
    let dt = scenario.run.time_step_s;
    let steps = pass.total_steps();
    let snapshot_every = if scenario.run.snapshot_interval_s > 0.0 {
        ((scenario.run.snapshot_interval_s / dt).round() as u64).max(1)
    } else {
        0
    };
    let progress_every = (steps / 200).max(1);
    let mut snapshots = Vec::new();
    loop {
        let stepped = pass.step()?;
        let done = pass.state().step;
        if snapshot_every > 0 && done.is_multiple_of(snapshot_every) {
            snapshots.push(pass.snapshot());
        }
        if let Stepped::Over(_) = stepped {
            break;
        }
        if (done - 1).is_multiple_of(progress_every) && !progress(done as f64 / steps as f64) {
            return Err(RunError::Cancelled);
        }
    }
    progress(1.0);
    let mut out = pass.finish()?;
    out.snapshots = snapshots;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn recorded(preset: &str) -> String {
        std::fs::read_to_string(format!(
            "{}/tests/fixtures/golden/{preset}.result.json",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../..")
        ))
        .unwrap()
    }

    #[test]
    fn a_result_recorded_before_the_hold_was_judged_reads_as_held_with_no_stop() {
        let json = recorded("quick-preliminary");
        assert!(
            !json.contains("pull_held"),
            "the fixture predates the field"
        );
        let r: RunResult = serde_json::from_str(&json).unwrap();
        assert!(r.pull_held);
        assert_eq!(r.stopped_reason, None);
        assert_eq!(r.dragged_back_m, None);
        assert_eq!(r.meaningful_figures, None);
        assert_eq!(r.performance.wall_stops, 0);
        assert_eq!(r.uncertainty, None, "recorded before it was measured");
        let v = serde_json::to_value(&r).unwrap();
        assert!(v.get("uncertainty").is_none(), "absent, not null");
    }

    #[test]
    fn pull_held_is_always_written_and_the_stop_fields_only_for_a_pass_stopped_early() {
        let mut r: RunResult = serde_json::from_str(&recorded("quick-linear")).unwrap();
        let v = serde_json::to_value(&r).unwrap();
        assert_eq!(v["pull_held"], true);
        for absent in ["stopped_reason", "dragged_back_m", "meaningful_figures"] {
            assert!(v.get(absent).is_none(), "{absent}");
        }
        r.pull_held = false;
        r.ended_by = EndedBy::DraggedBack;
        r.stopped_reason = Some("dragged back".into());
        r.dragged_back_m = Some(0.039);
        let v = serde_json::to_value(&r).unwrap();
        assert_eq!(v["pull_held"], false);
        assert_eq!(v["ended_by"], "dragged_back");
        assert_eq!(v["dragged_back_m"], 0.039);
        let back: RunResult = serde_json::from_value(v).unwrap();
        assert_eq!(back, r);
    }
}
