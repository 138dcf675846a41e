//! What one simulation of a candidate gives, the objectives read from it, and the seam between
//! the search and the simulator: an [`Evaluator`] turns (section, bed seed) jobs into
//! [`Figures`]. [`super::dem`] runs the DEM wheel pass; [`super::analytic`] is a stand-in with a
//! known optimum for the tests, as the diagnosis has one for its simulator.

use serde::{Deserialize, Serialize};

use crate::wheel::lug::LugShape;
use crate::wheel::run::RunResult;

use super::family::Section;

/// The figures of one pass of a lug on one bed (a single lug's share, as [`crate::wheel::measure`]
/// defines them, and the wheel's).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Figures {
    /// A lug's thrust T (N).
    pub thrust_n: f64,
    /// A lug's rolling resistance R (N).
    pub rolling_resistance_n: f64,
    /// A lug's tractive force F = T − R (N).
    pub tractive_force_n: f64,
    /// Tractive efficiency F/T.
    pub tractive_efficiency: f64,
    /// The wheel's net traction (N): in slip mode the pull it develops.
    pub net_traction_n: f64,
    /// Steady slip.
    pub slip: f64,
    /// Steady sinkage (m).
    pub sinkage_m: f64,
    /// Whether the wheel held its pull (always true in slip mode).
    pub pull_held: bool,
}

impl Figures {
    /// The figures of a finished wheel pass.
    pub fn of_run(r: &RunResult) -> Figures {
        Figures {
            thrust_n: r.lug.thrust_n,
            rolling_resistance_n: r.lug.rolling_resistance_n,
            tractive_force_n: r.lug.tractive_force_n,
            tractive_efficiency: r.lug.tractive_efficiency,
            net_traction_n: r.wheel.net_traction_n,
            slip: r.slip,
            sinkage_m: r.sinkage_m,
            pull_held: r.pull_held,
        }
    }
}

/// What the search maximises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// Tractive efficiency F/T (the seed's measure).
    #[default]
    Efficiency,
    /// A lug's tractive force F (N).
    TractiveForce,
    /// The wheel's net traction (N); a slip-mode objective (in pull mode it balances the pull).
    NetTraction,
}

impl Objective {
    /// Every objective.
    pub const ALL: [Objective; 3] = [
        Objective::Efficiency,
        Objective::TractiveForce,
        Objective::NetTraction,
    ];

    /// Its name in specs and files.
    pub fn key(self) -> &'static str {
        match self {
            Objective::Efficiency => "efficiency",
            Objective::TractiveForce => "tractive_force",
            Objective::NetTraction => "net_traction",
        }
    }

    /// The objective named `s`.
    pub fn parse(s: &str) -> Option<Objective> {
        Objective::ALL.into_iter().find(|o| o.key() == s)
    }

    /// Its label with unit, for plots and tables.
    pub fn label(self) -> &'static str {
        match self {
            Objective::Efficiency => "tractive efficiency F/T",
            Objective::TractiveForce => "tractive force F (N)",
            Objective::NetTraction => "net traction (N)",
        }
    }

    /// Its value in `f` (higher is better for all three).
    pub fn of(self, f: &Figures) -> f64 {
        match self {
            Objective::Efficiency => f.tractive_efficiency,
            Objective::TractiveForce => f.tractive_force_n,
            Objective::NetTraction => f.net_traction_n,
        }
    }
}

/// The two figures of the Pareto front.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ParetoPair {
    /// Tractive force F against efficiency F/T, both maximised.
    #[default]
    ForceEfficiency,
    /// Net traction (maximised) against rolling resistance (minimised).
    TractionResistance,
}

impl ParetoPair {
    /// (x, y) of `f`, each signed so that larger is better, and their labels.
    pub fn of(self, f: &Figures) -> (f64, f64) {
        match self {
            ParetoPair::ForceEfficiency => (f.tractive_force_n, f.tractive_efficiency),
            ParetoPair::TractionResistance => (f.net_traction_n, -f.rolling_resistance_n),
        }
    }

    /// Axis labels (x, y) as [`ParetoPair::of`] signs them.
    pub fn labels(self) -> (&'static str, &'static str) {
        match self {
            ParetoPair::ForceEfficiency => ("tractive force F (N)", "tractive efficiency F/T"),
            ParetoPair::TractionResistance => ("net traction (N)", "− rolling resistance R (N)"),
        }
    }
}

/// One simulation to run: a section (its parameters, for the analytic stand-in, and its lug) on
/// the bed of `seed`.
#[derive(Debug, Clone)]
pub struct Job {
    /// The parameters.
    pub section: Section,
    /// The lug (a built-in's exact polygon for the built-ins).
    pub shape: LugShape,
    /// The bed's fill seed.
    pub seed: u64,
}

/// Runs jobs. Each job's figures depend only on its section and bed (deterministic), so a
/// candidate evaluated twice on one bed is the same data and is never run twice.
pub trait Evaluator: Sync {
    /// The figures of every job, in order; a job that fails gives its reason.
    fn evaluate(&self, jobs: &[Job]) -> Vec<Result<Figures, String>>;
}
