//! What a run costs before it runs: discs, grid cells, memory, steps and simulated time, estimated
//! from its description alone ([`Cost::of`]), and the [`Ceilings`] a service holds them to.
//!
//! With N discs of radii r_i (r_min, r_max), a bin W × H, the time step dt:
//!
//! * discs N: `soil.disc_count`, or the count a fill height gives (the bed is built with exactly
//!   this many);
//! * grid cells n_x·n_y, n = ⌊L/c⌋ + 1 along each side L of the bin, with the cell
//!   c = 2·r_max + s·r_min (s the settling skin fraction 0.25; a wheel pass's wider skin gives
//!   fewer, larger cells). The core sizes its grid from the discs' bounding box, which a disc
//!   never leaves without stopping the run (it left the bin), so this is the most cells any grid
//!   of the run has; surface columns ⌈W/(4·r_max)⌉ (the bed's surface profile, measured when the
//!   bed is settled and when the wheel is placed);
//! * steps: settling at most k·e per settling, e = max(1, round(check_interval/dt)) steps between
//!   energy checks and k = ⌊max_time/(e·dt)⌋ + 1 checks before it gives up, twice for a graded
//!   soil (it is settled again once re-graded); then the pass, round(static_s/dt) +
//!   round(duration_s/dt), exactly the steps the pass runs. Simulated time: static_s +
//!   duration_s (the settling, shared by every run on the same bed, counts in the steps);
//! * memory (bytes): N·(b_disc + p·b_pair)·[`WORLD_COPIES`] for the discs (b_disc and b_pair the
//!   bytes of a disc and of a listed pair in one world, p = [`PAIRS_PER_DISC`], and an allowance
//!   measured for the copies alive at the peak); + N·size_of(Disc) per snapshot kept
//!   (before, after, and every `snapshot_interval_s`); + the time series' samples, each as a
//!   value and as text; + 8 bytes per grid cell and 64 per surface column; + [`BASE_BYTES`].
//!
//! The unit tests compare the estimate with what the simulator builds on a quick preset: discs,
//! grid and columns exactly, the pass's steps exactly, settling within its bound, and the peak
//! memory of a run within a factor of [`MEMORY_FACTOR`].

use std::fmt;
use std::mem::size_of;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::dem::contact::PairHistory;
use crate::dem::{BodyHistory, DepthProfile, Disc};

use super::run::Sample;
use super::spec::ScenarioSpec;

/// The discs' state in one world, times this, is what the discs take at the peak of a run: the
/// settled bed and the pass's copy of it, a neighbour-list rebuild beside the old list, a sort by
/// cell (every array permuted into a new one), and what the allocator keeps of freed blocks
/// across the pool's threads. Measured with `memory_probe` (settling and a 0.4 s pass): a peak
/// growth of 2.2–2.4, 2.6–3.3, 3.8 and 3.3 kB per disc on quick beds of 1,500, 3,000, 5,000 and
/// 8,000 discs (the spread between runs of one bed is the allocator's), against 12 × 432 B =
/// 5.2 kB by the estimate.
pub const WORLD_COPIES: u64 = 12;
/// Listed neighbour pairs per disc: 2.33 measured on the settled quick bed with a wheel pass's
/// skin (2.12 with the settling skin), rounded up.
pub const PAIRS_PER_DISC: u64 = 3;
/// Bytes a sample of the time series takes as text (result.json, time_series.csv, the plots).
pub const SAMPLE_TEXT_BYTES: u64 = 512;
/// A run's fixed overhead: the wheel, the lug-force bins, the result, the threads' working sets.
pub const BASE_BYTES: u64 = 2 << 20;
/// The estimate of memory is an upper bound within this factor of a run's measured peak (the
/// quick preset: 2.8–3.1 over five runs, as [`BASE_BYTES`] weighs on so small a bed; 1.5–2.4 on
/// beds of 3,000 to 8,000 discs; 1.06 with 1,000 snapshots of the quick bed).
pub const MEMORY_FACTOR: f64 = 4.0;
/// The time step (s) that a step count is compared at to tell whether the step drives it: the
/// seed's.
pub const REFERENCE_TIME_STEP_S: f64 = 1e-4;

/// Bytes one disc holds in one world: its record, id, stiffness, wall and wheel histories, its
/// neighbour-list row starts and reference position, and its two grid slots.
pub fn disc_bytes() -> u64 {
    (size_of::<Disc>()
        + size_of::<u32>()
        + size_of::<f64>()
        + size_of::<[f64; 3]>()
        + size_of::<BodyHistory>()
        + 2 * size_of::<u32>()
        + size_of::<[f64; 2]>()
        + 2 * size_of::<u32>()) as u64
}

/// Bytes one listed pair holds: its two discs, contact history, reverse index, force (4 values)
/// and constants (2 values).
pub fn pair_bytes() -> u64 {
    (3 * size_of::<u32>() + size_of::<PairHistory>() + 6 * size_of::<f64>()) as u64
}

/// The estimated cost of a run (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Cost {
    /// Discs in the bed.
    pub discs: u64,
    /// Whether the disc count comes from `soil.fill_height_m`.
    pub discs_from_fill_height: bool,
    /// Grid cells along the bin's width and height.
    pub grid: [u64; 2],
    /// Grid cell size (m).
    pub cell_m: f64,
    /// Columns of the surface profile.
    pub surface_columns: u64,
    /// Most steps settling the bed can take.
    pub settle_steps: u64,
    /// Steps of the static phase.
    pub static_steps: u64,
    /// Steps of the drive.
    pub drive_steps: u64,
    /// The time step (s).
    pub time_step_s: f64,
    /// Simulated time of the run, static phase and drive (s).
    pub simulated_s: f64,
    /// The static phase (s).
    pub static_s: f64,
    /// Samples of the time series.
    pub samples: u64,
    /// Disc snapshots kept (before, after, and every `snapshot_interval_s`).
    pub snapshots: u64,
    /// Memory of the worlds (bytes).
    pub world_bytes: u64,
    /// Memory of the grid and the surface columns (bytes).
    pub grid_bytes: u64,
    /// Memory of the snapshots (bytes).
    pub snapshot_bytes: u64,
    /// Memory of the time series (bytes).
    pub sample_bytes: u64,
}

impl Cost {
    /// The cost of running `s`. Plain arithmetic on the description: it prices a checked
    /// [`super::spec::Scenario`] (which reads as its spec) and, in tests, a spec that the bounds
    /// would refuse. Non-finite or negative inputs give saturated or zero counts, never a panic.
    pub fn of(s: &ScenarioSpec) -> Cost {
        let bed = s.bed_spec();
        let dt = s.run.time_step_s;
        let r_max = bed.radii_m.iter().copied().fold(0.0, f64::max);
        let r_min = bed.radii_m.iter().copied().fold(f64::INFINITY, f64::min);
        let cell_m = 2.0 * r_max + bed.world.skin_fraction * r_min;
        let along = |l: f64| (l / cell_m) as u64 + 1;
        let grid = [along(bed.world.bin.width_m), along(bed.world.bin.height_m)];
        let surface_columns = ((bed.world.bin.width_m / (4.0 * r_max)).ceil() as u64).max(1);
        let every = ((bed.settle.check_interval_s / dt).round() as u64).max(1);
        let checks = (bed.settle.max_time_s / (every as f64 * dt)) as u64 + 1;
        let graded = !matches!(bed.density_kg_m3, DepthProfile::Uniform { .. })
            || !matches!(bed.kn_n_m, DepthProfile::Uniform { .. });
        let settle_steps = checks
            .saturating_mul(every)
            .saturating_mul(if graded { 2 } else { 1 });
        let static_s = s.static_s();
        let static_steps = (static_s / dt).round() as u64;
        let drive_steps = (s.run.duration_s / dt).round() as u64;
        let run_steps = static_steps.saturating_add(drive_steps);
        let sample_every = ((s.run.sample_interval_s / dt).round() as u64).max(1);
        let samples = run_steps / sample_every + 2;
        let snapshots = 2 + if s.run.snapshot_interval_s > 0.0 {
            run_steps / ((s.run.snapshot_interval_s / dt).round() as u64).max(1)
        } else {
            0
        };
        let discs = bed.disc_count as u64;
        let per_disc = disc_bytes() + PAIRS_PER_DISC * pair_bytes();
        let cells = grid[0].saturating_mul(grid[1]);
        Cost {
            discs,
            discs_from_fill_height: s.soil.fill_height_m.is_some(),
            grid,
            cell_m,
            surface_columns,
            settle_steps,
            static_steps,
            drive_steps,
            time_step_s: dt,
            simulated_s: static_s + s.run.duration_s,
            static_s,
            samples,
            snapshots,
            world_bytes: discs.saturating_mul(per_disc * WORLD_COPIES),
            grid_bytes: cells
                .saturating_mul(8)
                .saturating_add(surface_columns.saturating_mul(64)),
            snapshot_bytes: snapshots.saturating_mul(discs * size_of::<Disc>() as u64),
            sample_bytes: samples.saturating_mul(size_of::<Sample>() as u64 + SAMPLE_TEXT_BYTES),
        }
    }

    /// Grid cells of the largest grid the run can build.
    pub fn grid_cells(&self) -> u64 {
        self.grid[0].saturating_mul(self.grid[1])
    }

    /// Steps of the pass: static phase and drive.
    pub fn run_steps(&self) -> u64 {
        self.static_steps.saturating_add(self.drive_steps)
    }

    /// Every step: the settling's bound and the pass.
    pub fn steps(&self) -> u64 {
        self.settle_steps.saturating_add(self.run_steps())
    }

    /// Estimated peak memory (bytes).
    pub fn memory_bytes(&self) -> u64 {
        [
            self.world_bytes,
            self.grid_bytes,
            self.snapshot_bytes,
            self.sample_bytes,
            BASE_BYTES,
        ]
        .iter()
        .fold(0u64, |a, &b| a.saturating_add(b))
    }

    /// The field that drives the step count: the time step if the same times would fit
    /// `ceiling` at [`REFERENCE_TIME_STEP_S`], else the longest of settling, static phase and
    /// drive.
    fn steps_field(&self, ceiling: u64) -> &'static str {
        if self.time_step_s < REFERENCE_TIME_STEP_S {
            let scale = self.time_step_s / REFERENCE_TIME_STEP_S;
            if (self.steps() as f64 * scale) <= ceiling as f64 {
                return "run.time_step_s";
            }
        }
        let parts = [
            (self.settle_steps, "soil.settle.max_time_s"),
            (self.static_steps, "run.static_s"),
            (self.drive_steps, "run.duration_s"),
        ];
        parts.iter().max_by_key(|p| p.0).expect("three parts").1
    }

    /// The field that drives the memory: the largest of its parts.
    fn memory_field(&self) -> &'static str {
        let parts = [
            (self.world_bytes, self.discs_field()),
            (self.grid_bytes, self.grid_field()),
            (self.snapshot_bytes, "run.snapshot_interval_s"),
            (self.sample_bytes, "run.sample_interval_s"),
        ];
        parts.iter().max_by_key(|p| p.0).expect("four parts").1
    }

    fn discs_field(&self) -> &'static str {
        if self.discs_from_fill_height {
            "soil.fill_height_m"
        } else {
            "soil.disc_count"
        }
    }

    fn grid_field(&self) -> &'static str {
        if self.grid[0] >= self.grid[1] {
            "soil.width_m"
        } else {
            "soil.bin_height_m"
        }
    }
}

/// What a ceiling bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Discs in the bed.
    Discs,
    /// Cells of the neighbour grid.
    Cells,
    /// Time steps, settling included.
    Steps,
    /// Simulated time of the run (s).
    SimulatedTime,
    /// Peak memory (bytes).
    Memory,
}

/// A run above a ceiling: which field drives the cost, the estimate and the ceiling.
#[derive(Debug, Clone, PartialEq, Error)]
pub struct CostError {
    /// The dotted path of the field that drives the cost.
    pub field: &'static str,
    /// What is over its ceiling.
    pub measure: Measure,
    /// The estimate (in the measure's unit: s for time, bytes for memory).
    pub estimate: f64,
    /// The ceiling (same unit).
    pub ceiling: f64,
    /// How the estimate comes about.
    pub detail: String,
}

impl fmt::Display for CostError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (estimate, ceiling) = match self.measure {
            Measure::SimulatedTime => (
                format!("{} s", self.estimate),
                format!("{} s", self.ceiling),
            ),
            Measure::Memory => (
                format!("{:.1} MiB", self.estimate / MIB),
                format!("{:.0} MiB", self.ceiling / MIB),
            ),
            _ => (
                format!("{:.0}", self.estimate),
                format!("{:.0}", self.ceiling),
            ),
        };
        write!(
            f,
            "`{}`: {}: the estimate is {estimate}, above the ceiling of {ceiling}",
            self.field, self.detail
        )
    }
}

const MIB: f64 = 1024.0 * 1024.0;

/// The most a service lets one run cost; an operator sets them (`lugdem serve --max-…`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ceilings {
    /// Most discs in a bed. Default 20,000: the service's limit before the ceilings (the seed's
    /// bin has 8,379).
    pub max_discs: u64,
    /// Most cells of the neighbour grid. Default 1,000,000 (8 MB): the seed's 1 m × 1 m bin has
    /// 33,124 at its 5.5 mm cells, so bins up to about 30 m² of the presets' discs fit; a 1e6 m
    /// bin (3.3e10 cells) does not.
    pub max_cells: u64,
    /// Most time steps, settling's bound included. Default 1,000,000: a graded preset settles in
    /// at most 200,400 steps at 1e-4 s, so 10 s of run at 1e-4 s (or 5 s at 5e-5 s) fits
    /// beside it.
    pub max_steps: u64,
    /// Most simulated time of a run, static phase and drive (s). Default 20 s: the service's
    /// 10 s limit before the ceilings, with as long again for a static phase.
    pub max_simulated_s: f64,
    /// Most memory a run may take (bytes). Default 256 MiB: a 20,000-disc run of 10 s takes
    /// 105 MiB by the estimate (a seed preset's 45 MiB); 1,000 snapshots of it (1.3 GB) do not
    /// fit.
    pub max_memory_bytes: u64,
}

impl Ceilings {
    /// The defaults, documented on each field.
    pub const DEFAULT: Ceilings = Ceilings {
        max_discs: 20_000,
        max_cells: 1_000_000,
        max_steps: 1_000_000,
        max_simulated_s: 20.0,
        max_memory_bytes: 256 << 20,
    };

    /// Refuses `cost` above any ceiling, naming the field that drives it; discs first, then
    /// cells, steps, simulated time and memory.
    pub fn check(&self, cost: &Cost) -> Result<(), CostError> {
        let over = |field, measure, estimate: f64, ceiling: f64, detail: String| {
            Err(CostError {
                field,
                measure,
                estimate,
                ceiling,
                detail,
            })
        };
        if cost.discs > self.max_discs {
            return over(
                cost.discs_field(),
                Measure::Discs,
                cost.discs as f64,
                self.max_discs as f64,
                "the bed's discs".into(),
            );
        }
        if cost.grid_cells() > self.max_cells {
            return over(
                cost.grid_field(),
                Measure::Cells,
                cost.grid_cells() as f64,
                self.max_cells as f64,
                format!(
                    "the neighbour grid's cells ({} × {} cells of {} m over the bin)",
                    cost.grid[0], cost.grid[1], cost.cell_m
                ),
            );
        }
        if cost.steps() > self.max_steps {
            return over(
                cost.steps_field(self.max_steps),
                Measure::Steps,
                cost.steps() as f64,
                self.max_steps as f64,
                format!(
                    "the time steps (settling at most {}, static phase {}, drive {}, at {} s)",
                    cost.settle_steps, cost.static_steps, cost.drive_steps, cost.time_step_s
                ),
            );
        }
        if cost.simulated_s > self.max_simulated_s || cost.simulated_s.is_nan() {
            let field = if cost.static_s > cost.simulated_s - cost.static_s {
                "run.static_s"
            } else {
                "run.duration_s"
            };
            return over(
                field,
                Measure::SimulatedTime,
                cost.simulated_s,
                self.max_simulated_s,
                "the simulated time (static phase and drive)".into(),
            );
        }
        if cost.memory_bytes() > self.max_memory_bytes {
            return over(
                cost.memory_field(),
                Measure::Memory,
                cost.memory_bytes() as f64,
                self.max_memory_bytes as f64,
                format!(
                    "the run's memory ({} discs: {:.1} MiB, {} \
                     snapshots: {:.1} MiB, {} samples: {:.1} MiB, grid: {:.1} MiB)",
                    cost.discs,
                    cost.world_bytes as f64 / MIB,
                    cost.snapshots,
                    cost.snapshot_bytes as f64 / MIB,
                    cost.samples,
                    cost.sample_bytes as f64 / MIB,
                    cost.grid_bytes as f64 / MIB
                ),
            );
        }
        Ok(())
    }
}

impl Default for Ceilings {
    fn default() -> Self {
        Ceilings::DEFAULT
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::bed::surface_profile;
    use crate::dem::neighbour::CellGrid;
    use crate::wheel::pass::WheelPass;
    use crate::wheel::spec::{parse, preset, Scenario};

    #[test]
    fn every_preset_fits_the_default_ceilings_and_a_1e6_or_1e7_m_bin_does_not() {
        for name in crate::dem::presets::NAMES {
            let s = preset(name).unwrap();
            let c = Cost::of(&s);
            Ceilings::default().check(&c).unwrap();
            eprintln!(
                "{name}: {} discs, {} cells, {} steps ({} settling at most), {:.1} MiB",
                c.discs,
                c.grid_cells(),
                c.steps(),
                c.settle_steps,
                c.memory_bytes() as f64 / MIB
            );
            // the service's longest run before the ceilings: 10 s
            let long = s.modified(|sp| sp.run.duration_s = 10.0).unwrap();
            Ceilings::default().check(&Cost::of(&long)).unwrap();
        }
        // the figures in the ceilings' docs: 20,000 discs for 10 s, and a seed preset
        let big = parse(
            r#"{"soil": {"disc_count": 20000, "bin_height_m": 2}, "run": {"duration_s": 10}}"#,
        )
        .unwrap();
        let mib = Cost::of(&big).memory_bytes() as f64 / MIB;
        assert!((100.0..110.0).contains(&mib), "{mib} MiB");
        let seed = Cost::of(&preset("seed-standard").unwrap()).memory_bytes() as f64 / MIB;
        assert!((40.0..50.0).contains(&seed), "{seed} MiB");
        for width in [1e6, 1e7] {
            let mut spec = preset("quick-preliminary").unwrap().into_spec();
            spec.soil.width_m = width;
            let e = Ceilings::default().check(&Cost::of(&spec)).unwrap_err();
            assert_eq!(
                (e.field, e.measure),
                ("soil.width_m", Measure::Cells),
                "{e}"
            );
            let text = e.to_string();
            assert!(text.contains("above the ceiling of 1000000"), "{text}");
            // width/5.5 mm + 1 cells along the bin, 1 m/5.5 mm + 1 = 182 up it
            let want = width / 0.0055 * 182.0;
            assert!((e.estimate / want - 1.0).abs() < 1e-6, "{text}");
            assert!(text.contains(" × 182 cells of 0.0055"), "{text}");
        }
    }

    /// Each row: a spec, the ceilings' field named, and what is over.
    #[test]
    fn each_ceiling_names_the_field_that_drives_the_cost() {
        let rows: &[(&str, &str, Measure)] = &[
            (
                r#"{"soil": {"disc_count": 30000}}"#,
                "soil.disc_count",
                Measure::Discs,
            ),
            (
                r#"{"soil": {"fill_height_m": 0.7}}"#,
                "soil.fill_height_m",
                Measure::Discs,
            ),
            (
                r#"{"soil": {"bin_height_m": 200}}"#,
                "soil.bin_height_m",
                Measure::Cells,
            ),
            (
                r#"{"run": {"time_step_s": 1e-6}}"#,
                "run.time_step_s",
                Measure::Steps,
            ),
            (
                r#"{"soil": {"settle": {"max_time_s": 1000}}}"#,
                "soil.settle.max_time_s",
                Measure::Steps,
            ),
            (
                r#"{"run": {"duration_s": 30}}"#,
                "run.duration_s",
                Measure::SimulatedTime,
            ),
            (
                r#"{"run": {"duration_s": 5, "static_s": 16}}"#,
                "run.static_s",
                Measure::SimulatedTime,
            ),
            (
                r#"{"soil": {"disc_count": 20000, "bin_height_m": 2}, "run": {"snapshot_interval_s": 0.0015}}"#,
                "run.snapshot_interval_s",
                Measure::Memory,
            ),
        ];
        for (spec, field, measure) in rows {
            let s = parse(spec).unwrap_or_else(|e| panic!("{spec}: {e}"));
            let e = Ceilings::default().check(&Cost::of(&s)).unwrap_err();
            assert_eq!((e.field, e.measure), (*field, *measure), "{spec}: {e}");
            assert!(e.to_string().contains("the estimate is"), "{e}");
        }
    }

    /// A checked scenario and its settled bed, shared by the comparisons with the simulator.
    fn quick_bed() -> (Scenario, crate::dem::World) {
        let s =
            parse(r#"{"preset": "quick-standard", "run": {"duration_s": 0.35, "static_s": 0.05}}"#)
                .unwrap();
        let (world, _) = s.bed_spec().prepare().unwrap();
        (s, world)
    }

    #[test]
    fn a_quick_presets_discs_grid_columns_and_steps_are_what_the_simulator_builds() {
        let (s, world) = quick_bed();
        let cost = Cost::of(&s);
        assert_eq!(cost.discs, world.discs().len() as u64);
        // the grid the core builds over discs spanning the bin, at the settling skin
        let spanning = CellGrid::of_points(&[[0.0, 0.0], [0.6, 1.0]], cost.cell_m);
        assert_eq!(cost.grid, [spanning.nx as u64, spanning.ny as u64]);
        assert_eq!(cost.grid, [110, 182]);
        // and it bounds the grid of the settled bed
        let bed = CellGrid::new(world.discs(), cost.cell_m);
        assert!(((bed.nx * bed.ny) as u64) < cost.grid_cells());
        assert_eq!(
            cost.surface_columns,
            surface_profile(&world, 4.0 * 0.0025).len() as u64
        );
        // settling: the world's steps so far are the settling's, within its bound
        assert!(world.steps() > 0 && world.steps() <= cost.settle_steps);
        let pass = WheelPass::new(&s, &world).unwrap();
        assert_eq!(cost.run_steps(), pass.total_steps());
        assert_eq!((cost.static_steps, cost.drive_steps), (500, 3500));
    }

    #[test]
    fn neighbour_pairs_per_disc_stay_below_the_estimates_allowance() {
        use crate::dem::neighbour::NeighbourList;
        let (_, world) = quick_bed();
        let n = world.discs().len() as f64;
        let settled = world.neighbour_pairs() as f64 / n;
        // the list a wheel pass builds on this bed: skin 0.5·r_min
        let skin = crate::wheel::run::WHEEL_SKIN_FRACTION * 0.002;
        let pass =
            NeighbourList::build(world.discs(), skin, &NeighbourList::default()).len() as f64 / n;
        assert!(settled < pass, "{settled} vs {pass}");
        assert!(pass <= PAIRS_PER_DISC as f64, "{pass} pairs per disc");
        eprintln!("pairs per disc: settled {settled:.3}, pass {pass:.3}");
    }

    /// The environment variable that hands [`memory_probe`] its spec.
    const PROBE_SPEC: &str = "LUGDEM_COST_PROBE_SPEC";

    /// A figure of this process's /proc/self/status (bytes).
    fn status_bytes(key: &str) -> u64 {
        let text = std::fs::read_to_string("/proc/self/status").unwrap();
        let line = text.lines().find(|l| l.starts_with(key)).unwrap();
        let kib: u64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
        kib * 1024
    }

    /// Settles the bed of the spec in `LUGDEM_COST_PROBE_SPEC` and runs it as a worker does (the
    /// pass, then result.json), then prints the growth of the process's peak resident memory
    /// and the estimate. Run alone in its own process by
    /// `a_runs_peak_memory_is_within_the_estimates_factor` (the peak is the whole process's).
    #[test]
    #[ignore = "a child process of a_runs_peak_memory_is_within_the_estimates_factor"]
    fn memory_probe() {
        let spec = std::env::var(PROBE_SPEC).unwrap_or_else(|_| "{}".into());
        let s = parse(&spec).unwrap();
        let before = status_bytes("VmRSS:");
        let (world, _) = s.bed_spec().prepare().unwrap();
        let out = crate::wheel::run::run(&s, &world, &mut |_| true).unwrap();
        let json = serde_json::to_string(&out.result).unwrap();
        assert!(json.len() > 1000);
        let grown = status_bytes("VmHWM:") - before;
        println!("PROBE {grown} {}", Cost::of(&s).memory_bytes());
    }

    #[test]
    fn a_runs_peak_memory_is_within_the_estimates_factor() {
        for spec in [
            r#"{"preset": "quick-standard", "run": {"duration_s": 0.4}}"#,
            r#"{"preset": "quick-standard", "run": {"duration_s": 0.4, "snapshot_interval_s": 0.0004}}"#,
        ] {
            let out = std::process::Command::new(std::env::current_exe().unwrap())
                .args([
                    "--exact",
                    "wheel::cost::tests::memory_probe",
                    "--ignored",
                    "--nocapture",
                ])
                .env(PROBE_SPEC, spec)
                .output()
                .unwrap();
            let text = String::from_utf8_lossy(&out.stdout);
            assert!(
                out.status.success(),
                "{text}{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let line = text.lines().find(|l| l.starts_with("PROBE ")).unwrap();
            let v: Vec<f64> = line
                .split(' ')
                .skip(1)
                .map(|x| x.parse().unwrap())
                .collect();
            let (measured, estimate) = (v[0], v[1]);
            eprintln!(
                "{spec}: measured {:.1} MiB, estimated {:.1} MiB",
                measured / MIB,
                estimate / MIB
            );
            assert!(
                measured <= estimate && estimate <= MEMORY_FACTOR * measured,
                "{spec}: measured {measured} B, estimated {estimate} B"
            );
        }
    }
}
