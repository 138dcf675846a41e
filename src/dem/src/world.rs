//! The DEM world: discs in a bin, stepped in time.
//!
//! # One step (semi-implicit Euler, dt fixed)
//! 1. If any disc moved more than skin/2 from its reference position, update the neighbour list:
//!    when few discs moved, only their pairs are searched again (and only they get new reference
//!    positions); otherwise the whole list is rebuilt, every `sort_every` full builds after
//!    reordering the discs by grid cell so that neighbours sit close in memory.
//! 2. Pair pass, in parallel over pairs: each listed pair in overlap gets its contact force once,
//!    stored per pair ([`crate::contact`] gives the laws).
//! 3. Disc pass, in parallel over discs: sum the forces of the disc's pairs in a fixed order (its own
//!    row, then the reverse row), add the walls, the boundary (e.g. the wheel) and gravity, then
//!
//!    v ← v + dt·F/m,   ω ← ω + dt·τ/I,   x ← x + dt·v,
//!
//!    and a centre that this took more than half a radius past a side wall or the floor is put
//!    back at that depth ([`crate::walls`]: no wall lets a disc through).
//!
//! Nothing is ever accumulated across threads, so 1 and 2 threads give bitwise identical states.
//!
//! With a sleep rule ([`World::set_sleep`], [`crate::sleep`]) the discs at rest far from the
//! boundary are left out of 2 and 3 ([`sleeping`]); without one (the default) the step is the
//! one above, bit for bit.
//!
//! # Stability
//! The step must not exceed 0.2 of the critical step 2·sqrt(m/k), taken as the smallest
//! 2·sqrt(m_i/kn_i) over the discs, nor 0.1/ζ of it for a damping ratio ζ > 0.5,
//!
//! dt ≤ dt_max = 2·min_i sqrt(m_i/kn_i) · min(0.2, 0.1/ζ),   ζ = max(ζ_disc, ζ_wall, ζ_body),
//!
//! the largest of the damping ratios in force (disc–disc, disc–wall, and a boundary's such as the
//! wheel's, given to [`World::set_time_step_with_boundary`]): the dashpots of a
//! disc's several contacts all act on its one velocity, and their explicit update overshoots once
//! dt·Σc/m nears 2 (a 2,650 kg/m³ disc on 1,800 N/m springs at ζ = 1 and 1e-4 s keeps a bed
//! boiling at ~1 m/s instead of settling). In a uniform soil this is 2·sqrt(m_min/k_max); in the seed's
//! graded soils ρ/kn is the same at every depth (4 s²/m³), so that a light surface disc never meets
//! the stiffness of the floor, and the global m_min/k_max would refuse the seed's own 1e-4 s step.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::boundary::{BodyHistory, Boundary, NoBoundary};
use crate::contact::{damping_coefficient, law_code};
use crate::disc::{Disc, DiscInit};
use crate::error::{positive, DemError};
use crate::neighbour::NeighbourList;
use crate::pair_kernel::{PairConst, PairForce};
use crate::parallel::det_sum;
use crate::params::ContactParams;
use crate::sleep::{DiscSteps, SleepRule};
use crate::walls::{keep_inside, wall_forces};
use crate::world_params::WorldParams;

mod sleeping;

/// Pairs per parallel task in the pair pass.
const PAIR_CHUNK: usize = 2048;
/// A rebuild updates the list partially when fewer than 1/PARTIAL_BELOW of the discs moved beyond
/// skin/2 (see [`NeighbourList::update_moved`]).
const PARTIAL_BELOW: usize = 8;
/// Partial updates before a full build (stale reference positions slowly lengthen the list).
const MAX_PARTIAL: u64 = 50;

/// Discs per parallel task in the disc pass.
const DISC_CHUNK: usize = 512;

/// Runs `f` on a thread of the current rayon pool. A step issues two parallel loops; called from a
/// thread outside the pool, each would first have to wake a pool thread and wait for it, which on
/// this kind of machine costs more than the step's own work on small beds. Step loops should run
/// inside this (it is a plain call when already on a pool thread).
pub fn on_pool<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    if rayon::current_thread_index().is_some() {
        f()
    } else {
        let mut out = None;
        rayon::scope(|_| out = Some(f()));
        out.expect("the scope ran the closure")
    }
}

/// The largest stable step (s) for a critical step 2·sqrt(m/k) of `critical_s` and the largest
/// damping ratio in force `zeta`: critical · min(0.2, 0.1/ζ) (see the module docs).
pub fn stable_time_step_s(critical_s: f64, zeta: f64) -> f64 {
    critical_s * if zeta > 0.5 { 0.1 / zeta } else { 0.2 }
}

/// Refuses `dt_s` above [`stable_time_step_s`], naming the field `time_step_s` and the limit.
pub fn check_time_step(dt_s: f64, critical_s: f64, zeta: f64) -> Result<(), DemError> {
    let allowed_s = stable_time_step_s(critical_s, zeta);
    if dt_s > allowed_s {
        return Err(DemError::TimeStepTooLarge {
            field: "time_step_s".into(),
            dt_s,
            critical_s,
            zeta,
            allowed_s,
        });
    }
    Ok(())
}

/// Wall reactions summed over the discs: what the bin feels.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct WallReactions {
    /// Force of the discs on the floor, x and y (N); y < 0 is the bed pressing down.
    pub floor_n: [f64; 2],
    /// Force of the discs on both side walls together, x and y (N).
    pub sides_n: [f64; 2],
}

/// Contact statistics of the current state.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ContactStats {
    /// Disc–disc pairs in overlap.
    pub contacts: usize,
    /// Mean number of disc–disc contacts per disc.
    pub coordination: f64,
    /// Largest disc–disc overlap as a fraction of the smaller radius.
    pub max_overlap_fraction: f64,
    /// Largest disc–wall overlap as a fraction of the radius.
    pub max_wall_overlap_fraction: f64,
}

/// The world. Build with [`World::new`], advance with [`World::step`], read with the accessors.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct World {
    #[serde(with = "crate::saved_params")]
    params: WorldParams,
    discs: Vec<Disc>,
    /// Stable id of the disc in each slot (its index in the list given to `new`).
    ids: Vec<u32>,
    /// Compression stiffness of the disc in each slot (N/m).
    kn: Vec<f64>,
    wall_hist: Vec<[f64; 3]>,
    body_hist: Vec<BodyHistory>,
    /// Wall forces on the discs (floor x, y, sides x, y) summed per chunk of the disc pass, in
    /// chunk order, so that their total does not depend on the thread count.
    #[serde(skip)]
    wall_force: Vec<[f64; 4]>,
    #[serde(skip)]
    pair_force: Vec<PairForce>,
    #[serde(skip)]
    pair_const: Vec<PairConst>,
    /// Verlet skin (m), from `skin_fraction` and the smallest radius.
    skin_m: f64,
    #[serde(with = "neighbour_serde")]
    nl: NeighbourList,
    time_s: f64,
    steps: u64,
    rebuilds: u64,
    /// Full neighbour-list builds (the others are partial updates).
    full_rebuilds: u64,
    /// Partial updates since the last full build.
    partial_since_full: u64,
    /// Discs stopped at a wall (see [`crate::walls`]) since the world was built or read.
    #[serde(skip)]
    wall_stops: u64,
    /// Whether the pair pass keeps to the scalar kernel ([`World::set_scalar_kernel`]).
    #[serde(skip)]
    scalar_kernel: bool,
    needs_rebuild: bool,
    /// The sleep rule ([`World::set_sleep`]); not saved: a world read from bytes is awake.
    #[serde(skip)]
    sleep: Option<SleepRule>,
    /// The rule's margin around the boundary (m): `body_margin_radii` × the largest radius.
    #[serde(skip)]
    sleep_margin_m: f64,
    /// Whether the disc in each slot sleeps (empty: all awake).
    #[serde(skip)]
    asleep: Vec<bool>,
    /// Quiet steps in a row of the disc in each slot.
    #[serde(skip)]
    quiet: Vec<u32>,
    /// Whether the sleeper in each slot fell asleep in the far field ([`crate::sleep`]).
    #[serde(skip)]
    far: Vec<bool>,
    /// The runs of pairs the next sleeping step evaluates ([`crate::sleep::runs_and_frontier`]).
    #[serde(skip)]
    pair_runs: Vec<(usize, usize)>,
    /// The sleepers with an awake listed neighbour, in slot order: the only ones a neighbour can
    /// wake. Found with `pair_runs` ([`crate::sleep::runs_and_frontier`]).
    #[serde(skip)]
    frontier: Vec<u32>,
    /// For each block of [`sleeping::BLOCK`] slots, a box holding its discs until the next
    /// neighbour update (their reference positions grown by the skin and the largest radius).
    #[serde(skip)]
    block_boxes: Vec<([f64; 2], [f64; 2])>,
    /// Whether `pair_runs` must be found again (a disc slept or woke).
    #[serde(skip)]
    runs_stale: bool,
    /// Disc-steps integrated and run.
    #[serde(skip)]
    disc_steps: DiscSteps,
}

impl World {
    /// A world of the given discs (ids = their indices in `discs`). Refuses bad parameters, discs
    /// outside the bin, and a time step above 0.2 of the critical step.
    pub fn new(params: WorldParams, discs: &[DiscInit]) -> Result<World, DemError> {
        params.validate()?;
        if discs.is_empty() {
            return Err(DemError::param("discs", "at least one disc is needed"));
        }
        if discs.len() >= u32::MAX as usize {
            return Err(DemError::param("discs", "too many discs"));
        }
        let mut out = Vec::with_capacity(discs.len());
        for (i, d) in discs.iter().enumerate() {
            let field = |f: &str| format!("discs[{i}].{f}");
            positive(&field("radius_m"), d.radius_m)?;
            positive(&field("density_kg_m3"), d.density_kg_m3)?;
            positive(&field("kn_n_m"), d.kn_n_m)?;
            for (name, v) in [
                ("x_m", d.x_m),
                ("y_m", d.y_m),
                ("vx_m_s", d.vx_m_s),
                ("vy_m_s", d.vy_m_s),
                ("spin_rad_s", d.spin_rad_s),
            ] {
                if !v.is_finite() {
                    return Err(DemError::param(field(name), "must be finite"));
                }
            }
            if d.x_m < 0.0
                || d.x_m > params.bin.width_m
                || d.y_m < 0.0
                || d.y_m > params.bin.height_m
            {
                return Err(DemError::param(
                    field("x_m"),
                    format!("disc centre ({}, {}) m lies outside the bin", d.x_m, d.y_m),
                ));
            }
            let mass = d.density_kg_m3
                * std::f64::consts::PI
                * d.radius_m
                * d.radius_m
                * params.thickness_m;
            out.push(Disc {
                vx: d.vx_m_s,
                vy: d.vy_m_s,
                w: d.spin_rad_s,
                ..Disc::new(d.x_m, d.y_m, d.radius_m, mass)
            });
        }
        let n = out.len();
        let r_min = out.iter().map(|d| d.r).fold(f64::INFINITY, f64::min);
        let world = World {
            params,
            discs: out,
            ids: (0..n as u32).collect(),
            kn: discs.iter().map(|d| d.kn_n_m).collect(),
            wall_hist: vec![[0.0; 3]; n],
            body_hist: vec![BodyHistory::default(); n],
            wall_force: Vec::new(),
            pair_force: Vec::new(),
            pair_const: Vec::new(),
            skin_m: params.skin_fraction * r_min,
            nl: NeighbourList::default(),
            time_s: 0.0,
            steps: 0,
            rebuilds: 0,
            full_rebuilds: 0,
            partial_since_full: 0,
            wall_stops: 0,
            scalar_kernel: false,
            needs_rebuild: true,
            sleep: None,
            sleep_margin_m: 0.0,
            asleep: Vec::new(),
            quiet: Vec::new(),
            far: Vec::new(),
            pair_runs: Vec::new(),
            frontier: Vec::new(),
            block_boxes: Vec::new(),
            runs_stale: true,
            disc_steps: DiscSteps::default(),
        };
        world.check_time_step(params.time_step_s, 0.0)?;
        Ok(world)
    }

    /// The critical time step 2·min_i sqrt(m_i/kn_i) (s); see the module docs.
    pub fn critical_time_step_s(&self) -> f64 {
        let ratio = self
            .discs
            .iter()
            .zip(&self.kn)
            .map(|(d, &kn)| 1.0 / (d.inv_m * kn))
            .fold(f64::INFINITY, f64::min);
        2.0 * ratio.sqrt()
    }

    /// The largest stable time step (s) with a boundary of damping ratio `boundary_zeta` (0 for
    /// none) besides the soil's; see the module docs.
    pub fn max_time_step_s(&self, boundary_zeta: f64) -> f64 {
        let zeta = self.params.contact.max_damping_ratio().max(boundary_zeta);
        stable_time_step_s(self.critical_time_step_s(), zeta)
    }

    fn check_time_step(&self, dt_s: f64, boundary_zeta: f64) -> Result<(), DemError> {
        check_time_step(
            dt_s,
            self.critical_time_step_s(),
            self.params.contact.max_damping_ratio().max(boundary_zeta),
        )
    }

    /// Changes the time step (checked like in [`World::new`]).
    pub fn set_time_step_s(&mut self, dt_s: f64) -> Result<(), DemError> {
        self.set_time_step_with_boundary(dt_s, 0.0)
    }

    /// Changes the time step for a run with a boundary (e.g. the wheel) whose contacts have
    /// damping ratio `boundary_zeta`: its dashpots act on the discs' velocities like the soil's,
    /// so the largest ratio bounds the step.
    pub fn set_time_step_with_boundary(
        &mut self,
        dt_s: f64,
        boundary_zeta: f64,
    ) -> Result<(), DemError> {
        positive("time_step_s", dt_s)?;
        self.check_time_step(dt_s, boundary_zeta)?;
        self.params.time_step_s = dt_s;
        Ok(())
    }

    /// Changes the Verlet skin (fraction of the smallest radius); takes effect at a rebuild, which
    /// this forces. A wide skin suits runs where some discs move fast (a wheel pass), a narrow one
    /// a bed at rest.
    pub fn set_skin_fraction(&mut self, skin_fraction: f64) -> Result<(), DemError> {
        positive("skin_fraction", skin_fraction)?;
        if skin_fraction > 2.0 {
            return Err(DemError::param("skin_fraction", "must be at most 2"));
        }
        self.params.skin_fraction = skin_fraction;
        let r_min = self.discs.iter().map(|d| d.r).fold(f64::INFINITY, f64::min);
        self.skin_m = skin_fraction * r_min;
        self.needs_rebuild = true;
        Ok(())
    }

    /// Changes the contact parameters (e.g. a settled bed run under another law).
    pub fn set_contact(&mut self, contact: ContactParams) -> Result<(), DemError> {
        contact.validate()?;
        self.params.contact = contact;
        self.compute_pair_const();
        Ok(())
    }

    /// The parameters.
    pub fn params(&self) -> &WorldParams {
        &self.params
    }

    /// The discs, in storage order (which changes when the world reorders them: use [`World::ids`]).
    pub fn discs(&self) -> &[Disc] {
        &self.discs
    }

    /// Mutable access to the discs in storage order, to set positions and velocities. Moves of
    /// more than the skin between steps are not detected: call [`World::invalidate_neighbours`]
    /// after moving discs. Change mass and stiffness with [`World::set_material`].
    pub fn discs_mut(&mut self) -> &mut [Disc] {
        &mut self.discs
    }

    /// Compression stiffness of the disc in each storage slot (N/m).
    pub fn stiffness(&self) -> &[f64] {
        &self.kn
    }

    /// Sets the mass (kg) and compression stiffness (N/m) of the disc in `slot`; takes effect at
    /// the next step. The time step is not re-checked here: call [`World::set_time_step_s`].
    pub fn set_material(&mut self, slot: usize, mass_kg: f64, kn_n_m: f64) -> Result<(), DemError> {
        positive("mass_kg", mass_kg)?;
        positive("kn_n_m", kn_n_m)?;
        self.discs[slot].set_mass(mass_kg);
        self.kn[slot] = kn_n_m;
        self.needs_rebuild = true;
        Ok(())
    }

    /// Keeps the pair pass to its scalar kernel (`true`) or lets it take the AVX2 kernel where
    /// the machine has one (`false`, the default). Both give bitwise the same states
    /// ([`crate::pair_kernel`]); this is for the tests that check it and for side-by-side timing.
    pub fn set_scalar_kernel(&mut self, scalar: bool) {
        self.scalar_kernel = scalar;
    }

    /// Forces a neighbour-list rebuild before the next step (and wakes every sleeping disc: the
    /// caller may have moved them).
    pub fn invalidate_neighbours(&mut self) {
        self.needs_rebuild = true;
        self.asleep.iter_mut().for_each(|a| *a = false);
        self.runs_stale = true;
    }

    /// Stable id of the disc in each storage slot.
    pub fn ids(&self) -> &[u32] {
        &self.ids
    }

    /// The discs ordered by id.
    pub fn discs_by_id(&self) -> Vec<Disc> {
        let mut out = vec![Disc::default(); self.discs.len()];
        for (slot, &id) in self.ids.iter().enumerate() {
            out[id as usize] = self.discs[slot];
        }
        out
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Neighbour-list rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// Discs whose centre a step had carried more than half a radius past a side wall or the floor
    /// and that were put back ([`crate::walls`]), counted since this world was built or read from
    /// bytes: 0 in every run that finished before the stop existed.
    pub fn wall_stops(&self) -> u64 {
        self.wall_stops
    }

    /// Listed neighbour pairs.
    pub fn neighbour_pairs(&self) -> usize {
        self.nl.len()
    }

    /// Total kinetic energy (J), deterministic.
    pub fn kinetic_energy_j(&self) -> f64 {
        det_sum(&self.discs, |d| [d.kinetic_energy_j()])[0]
    }

    /// Total weight m·g of the discs (N).
    pub fn weight_n(&self) -> f64 {
        det_sum(&self.discs, |d| [d.mass_kg()])[0] * self.params.gravity_m_s2
    }

    /// What the discs pushed on the floor and walls during the last step.
    pub fn wall_reactions(&self) -> WallReactions {
        let s = det_sum(&self.wall_force, |f| *f);
        // the record holds the force on the discs; the walls feel the opposite
        WallReactions {
            floor_n: [-s[0], -s[1]],
            sides_n: [-s[2], -s[3]],
        }
    }

    /// Contact statistics of the current positions.
    pub fn contact_stats(&self) -> ContactStats {
        let mut contacts = 0usize;
        let mut max_frac: f64 = 0.0;
        for k in 0..self.nl.len() {
            let (a, b) = (
                &self.discs[self.nl.pi[k] as usize],
                &self.discs[self.nl.pj[k] as usize],
            );
            let d = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt();
            let overlap = a.r + b.r - d;
            if overlap > 0.0 {
                contacts += 1;
                max_frac = max_frac.max(overlap / a.r.min(b.r));
            }
        }
        let w = self.params.bin.width_m;
        let max_wall = self
            .discs
            .iter()
            .map(|d| (d.r - d.x).max(d.r - (w - d.x)).max(d.r - d.y).max(0.0) / d.r)
            .fold(0.0, f64::max);
        ContactStats {
            contacts,
            coordination: 2.0 * contacts as f64 / self.discs.len() as f64,
            max_overlap_fraction: max_frac,
            max_wall_overlap_fraction: max_wall,
        }
    }

    /// One step without a boundary.
    pub fn step(&mut self) -> Result<(), DemError> {
        let mut none: Vec<(u32, ())> = Vec::new();
        self.step_with(&NoBoundary, &mut none)
    }

    /// `n` steps without a boundary.
    pub fn run(&mut self, n: u64) -> Result<(), DemError> {
        on_pool(|| {
            for _ in 0..n {
                self.step()?;
            }
            Ok(())
        })
    }

    /// One step with a rigid boundary. `out` is cleared and receives (storage slot, record) for
    /// every disc that touched the body during the step, in slot order; the slots are those of
    /// [`World::ids`] after the step.
    pub fn step_with<B: Boundary>(
        &mut self,
        body: &B,
        out: &mut Vec<(u32, B::Output)>,
    ) -> Result<(), DemError> {
        if let Some(rule) = self.sleep {
            return self.step_sleeping(&rule, body, out);
        }
        if self.needs_rebuild {
            self.rebuild();
        }
        out.clear();
        self.pair_pass(false);
        let n = self.discs.len() as u64;
        self.disc_steps.integrated += n;
        self.disc_steps.total += n;
        let rolling = !matches!(
            self.params.contact.rolling,
            crate::params::RollingResistance::Off
        );
        let (first_bad, moved_far, stops) = if rolling {
            self.disc_pass::<B, true>(body, out)
        } else {
            self.disc_pass::<B, false>(body, out)
        };
        self.wall_stops += stops;
        self.time_s += self.params.time_step_s;
        self.steps += 1;
        if let Some(slot) = first_bad {
            return Err(self.blow_up_error(slot));
        }
        if moved_far {
            self.needs_rebuild = true;
        }
        Ok(())
    }

    fn blow_up_error(&self, slot: usize) -> DemError {
        let d = &self.discs[slot];
        let id = self.ids[slot];
        let (time_s, step) = (self.time_s, self.steps);
        let what = if !(d.x.is_finite() && d.y.is_finite()) {
            Some("position")
        } else if !(d.vx.is_finite() && d.vy.is_finite()) {
            Some("velocity")
        } else if !d.w.is_finite() {
            Some("spin")
        } else {
            None
        };
        match what {
            Some(what) => DemError::NonFinite {
                id,
                time_s,
                step,
                what,
            },
            None => DemError::LeftBin {
                id,
                time_s,
                step,
                x_m: d.x,
                y_m: d.y,
            },
        }
    }

    fn rebuild(&mut self) {
        let skin = self.skin_m;
        let n = self.discs.len();
        // a partial update when few discs moved (a wheel pass): only their pairs are searched again
        if self.nl.start.len() == n + 1
            && self.nl.x_ref.len() == n
            && self.partial_since_full < MAX_PARTIAL
        {
            // re-reference every disc past a quarter skin, not only those past half of it, or
            // the next one to cross skin/2 triggers another update a step later
            let quarter2 = 0.0625 * skin * skin;
            let moved: Vec<bool> = self
                .discs
                .iter()
                .zip(&self.nl.x_ref)
                .map(|(d, r)| (d.x - r[0]) * (d.x - r[0]) + (d.y - r[1]) * (d.y - r[1]) > quarter2)
                .collect();
            let count = moved.iter().filter(|&&m| m).count();
            if count * PARTIAL_BELOW <= n {
                self.nl = self.nl.update_moved(&self.discs, skin, &moved);
                self.partial_since_full += 1;
                self.pair_force.resize(self.nl.len(), PairForce::default());
                self.compute_pair_const();
                self.rebuilds += 1;
                self.needs_rebuild = false;
                return;
            }
        }
        self.partial_since_full = 0;
        self.full_rebuilds += 1;
        let sort_every = self.params.sort_every as u64;
        if self.full_rebuilds == 1
            || (sort_every > 0 && self.full_rebuilds.is_multiple_of(sort_every))
        {
            self.sort_by_cell(skin);
        }
        self.nl = NeighbourList::build(&self.discs, skin, &self.nl);
        self.pair_force.resize(self.nl.len(), PairForce::default());
        self.compute_pair_const();
        self.rebuilds += 1;
        self.needs_rebuild = false;
    }

    fn compute_pair_const(&mut self) {
        // disc–disc pairs only: the walls' ζ is applied in `wall_forces`
        let zeta = self.params.contact.damping_ratio;
        let (discs, kn) = (&self.discs, &self.kn);
        self.pair_const = self
            .nl
            .pi
            .par_iter()
            .zip(&self.nl.pj)
            .map(|(&i, &j)| {
                let (i, j) = (i as usize, j as usize);
                let k = if kn[i] == kn[j] {
                    kn[i]
                } else {
                    2.0 * kn[i] * kn[j] / (kn[i] + kn[j])
                };
                let m_eff = 1.0 / (discs[i].inv_m + discs[j].inv_m);
                PairConst {
                    kn: k,
                    cn: damping_coefficient(zeta, m_eff, k),
                }
            })
            .collect();
    }

    /// Reorders the discs (and everything indexed by slot) by grid cell.
    fn sort_by_cell(&mut self, skin: f64) {
        let r_max = self.discs.iter().map(|d| d.r).fold(0.0, f64::max);
        let grid = crate::neighbour::CellGrid::new(&self.discs, 2.0 * r_max + skin);
        let old_of_new: Vec<u32> = grid.items.clone();
        if old_of_new.iter().enumerate().all(|(a, &b)| a as u32 == b) {
            return;
        }
        let mut new_of_old = vec![0u32; old_of_new.len()];
        for (new, &old) in old_of_new.iter().enumerate() {
            new_of_old[old as usize] = new as u32;
        }
        fn permute<T: Copy>(v: &[T], old_of_new: &[u32]) -> Vec<T> {
            old_of_new.iter().map(|&o| v[o as usize]).collect()
        }
        self.discs = permute(&self.discs, &old_of_new);
        self.ids = permute(&self.ids, &old_of_new);
        self.kn = permute(&self.kn, &old_of_new);
        self.wall_hist = permute(&self.wall_hist, &old_of_new);
        self.body_hist = permute(&self.body_hist, &old_of_new);
        if self.asleep.len() == old_of_new.len() {
            self.asleep = permute(&self.asleep, &old_of_new);
            self.quiet = permute(&self.quiet, &old_of_new);
            self.far = permute(&self.far, &old_of_new);
        }
        if !self.nl.is_empty() {
            self.nl = self.nl.remapped(&new_of_old);
        }
    }

    /// The pair pass over every listed pair, or (`runs`) over the runs of `pair_runs` only.
    fn pair_pass(&mut self, runs: bool) {
        use crate::contact::law_code::*;
        let rolling = !matches!(
            self.params.contact.rolling,
            crate::params::RollingResistance::Off
        );
        match (law_code::of(self.params.contact.law), rolling) {
            (CONVENTIONAL, false) => self.pair_pass_for::<CONVENTIONAL, false>(runs),
            (CONVENTIONAL, true) => self.pair_pass_for::<CONVENTIONAL, true>(runs),
            (MODIFIED, false) => self.pair_pass_for::<MODIFIED, false>(runs),
            (MODIFIED, true) => self.pair_pass_for::<MODIFIED, true>(runs),
            (_, false) => self.pair_pass_for::<MODIFIED_CONTINUOUS, false>(runs),
            (_, true) => self.pair_pass_for::<MODIFIED_CONTINUOUS, true>(runs),
        }
    }

    /// The pair pass, compiled once per law and rolling model (see [`crate::contact::law_code`]).
    fn pair_pass_for<const LAW: u8, const ROLLING: bool>(&mut self, runs: bool) {
        if runs {
            let runs = std::mem::take(&mut self.pair_runs);
            self.pair_runs_for::<LAW, ROLLING>(&runs);
            self.pair_runs = runs;
        } else {
            // every pair, in chunks of PAIR_CHUNK from the first
            self.pair_runs_for::<LAW, ROLLING>(&[(0, self.nl.len())]);
        }
    }

    /// Gathers, integrates, and returns (first slot that blew up, whether any disc moved more than
    /// skin/2 since the last neighbour build, how many discs were stopped at a wall).
    ///
    /// Without rolling resistance (`ROLLING` false) every pair's rolling torque is +0.0 and is not
    /// read: r·f_t + 0.0 and r·f_t − 0.0 differ from r·f_t only for r·f_t = −0.0, and adding a
    /// zero of either sign to the torque sum, which starts at +0.0 and so is never −0.0, gives
    /// the same bits; the states are bitwise those of the general loop, one load and one add less
    /// a pair and side.
    fn disc_pass<B: Boundary, const ROLLING: bool>(
        &mut self,
        body: &B,
        out: &mut Vec<(u32, B::Output)>,
    ) -> (Option<usize>, bool, u64) {
        let rebuild_disp2 = 0.25 * self.skin_m * self.skin_m;
        let nl = &self.nl;
        let kn = &self.kn;
        let cx = DiscStepCtx::new(&self.params, &self.pair_force, &nl.rev_pair, body);
        let n_chunks = self.discs.len().div_ceil(DISC_CHUNK);
        self.wall_force.resize(n_chunks, [0.0; 4]);
        self.discs
            .par_chunks_mut(DISC_CHUNK)
            .zip(self.wall_hist.par_chunks_mut(DISC_CHUNK))
            .zip(self.wall_force.par_iter_mut())
            .zip(self.body_hist.par_chunks_mut(DISC_CHUNK))
            .enumerate()
            .map(|(c, (((discs, walls), wall_sum), bodies))| {
                let mut acc = ChunkAcc::default();
                let base = c * DISC_CHUNK;
                let mut moved_far = false;
                // everything indexed by slot, walked in step with the discs (no bounds checks)
                let n = discs.len();
                let rows = nl.start[base..=base + n].windows(2);
                let rev_rows = nl.rev_start[base..=base + n].windows(2);
                let per_disc = discs
                    .iter_mut()
                    .zip(walls.iter_mut())
                    .zip(bodies.iter_mut())
                    .zip(&kn[base..base + n])
                    .zip(&nl.x_ref[base..base + n])
                    .zip(rows.zip(rev_rows));
                for (k, (((((d, wall), body_h), &kn_i), &[x0, y0]), (row, rev))) in
                    per_disc.enumerate()
                {
                    step_disc::<B, ROLLING>(
                        &cx,
                        base + k,
                        d,
                        wall,
                        body_h,
                        kn_i,
                        row,
                        rev,
                        &mut acc,
                    );
                    moved_far |= (d.x - x0) * (d.x - x0) + (d.y - y0) * (d.y - y0) > rebuild_disp2;
                }
                *wall_sum = acc.wall;
                (acc.bad, moved_far, acc.stops, acc.records)
            })
            .collect::<Vec<_>>()
            .into_iter()
            .fold((None, false, 0), |(bad, moved, n), (b, m, k, records)| {
                out.extend(records);
                (bad.or(b), moved || m, n + k)
            })
    }

    /// This world as decoded from a saved file ([`crate::snapshot::load`]), its derived state
    /// rebuilt exactly as a build makes it, or an error when its arrays do not fit together.
    pub(crate) fn restored(self) -> Result<World, DemError> {
        let mut w = self;
        let n = w.discs.len();
        w.pair_force = vec![PairForce::default(); w.nl.len()];
        let rows = w.nl.start.len();
        if w.ids.len() != n
            || w.wall_hist.len() != n
            || w.body_hist.len() != n
            || (rows != 0 && (rows != n + 1 || w.nl.x_ref.len() != n))
            || w.kn.len() != n
            || w.ids.iter().any(|&id| id as usize >= n)
        {
            return Err(DemError::BadSnapshot("inconsistent array lengths".into()));
        }
        w.params.validate()?;
        w.compute_pair_const();
        Ok(w)
    }
}

/// What a disc's step reads besides its own slots.
struct DiscStepCtx<'a, B> {
    pf: &'a [PairForce],
    rev_pair: &'a [u32],
    params: &'a WorldParams,
    body: &'a B,
    dt: f64,
    g: f64,
    width: f64,
    height: f64,
}

impl<'a, B> DiscStepCtx<'a, B> {
    fn new(
        params: &'a WorldParams,
        pf: &'a [PairForce],
        rev_pair: &'a [u32],
        body: &'a B,
    ) -> DiscStepCtx<'a, B> {
        DiscStepCtx {
            pf,
            rev_pair,
            params,
            body,
            dt: params.time_step_s,
            g: params.gravity_m_s2,
            width: params.bin.width_m,
            height: params.bin.height_m,
        }
    }
}

/// What a chunk of the disc pass gathers: the body's records, the first slot that blew up, the
/// discs stopped at a wall, and the wall forces (floor x, y, sides x, y).
struct ChunkAcc<O> {
    records: Vec<(u32, O)>,
    bad: Option<usize>,
    stops: u64,
    wall: [f64; 4],
}

impl<O> Default for ChunkAcc<O> {
    fn default() -> Self {
        ChunkAcc {
            records: Vec::new(),
            bad: None,
            stops: 0,
            wall: [0.0; 4],
        }
    }
}

/// The force (x, y) and torque of a disc's pairs: its own row `row` (a window of the row
/// starts), then the reverse row `rev`, in that fixed order.
#[inline(always)]
fn gather<const ROLLING: bool>(
    d: &Disc,
    pf: &[PairForce],
    rev_pair: &[u32],
    row: &[u32],
    rev: &[u32],
) -> (f64, f64, f64) {
    let (mut fx, mut fy, mut tq) = (0.0, 0.0, 0.0);
    for f in &pf[row[0] as usize..row[1] as usize] {
        fx += f.fx;
        fy += f.fy;
        tq += if ROLLING {
            d.r * f.ft + f.mr
        } else {
            d.r * f.ft
        };
    }
    for &kp in &rev_pair[rev[0] as usize..rev[1] as usize] {
        let f = &pf[kp as usize];
        fx -= f.fx;
        fy -= f.fy;
        tq += if ROLLING {
            d.r * f.ft - f.mr
        } else {
            d.r * f.ft
        };
    }
    (fx, fy, tq)
}

/// Whether a disc's centre is within a radius of a side wall or the floor (its wall contacts
/// are evaluated).
#[inline(always)]
fn near_wall(d: &Disc, width: f64) -> bool {
    d.x < d.r || d.x > width - d.r || d.y < d.r
}

/// One disc's step (module docs, 3): the gather, the walls and the boundary, the integration
/// and the wall stop, the blow-up test. Returns the force on the disc (x, y) before gravity.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn step_disc<B: Boundary, const ROLLING: bool>(
    cx: &DiscStepCtx<'_, B>,
    slot: usize,
    d: &mut Disc,
    wall: &mut [f64; 3],
    body_h: &mut BodyHistory,
    kn_i: f64,
    row: &[u32],
    rev: &[u32],
    acc: &mut ChunkAcc<B::Output>,
) -> [f64; 2] {
    let (dt, g, width, height) = (cx.dt, cx.g, cx.width, cx.height);
    let (mut fx, mut fy, mut tq) = gather::<ROLLING>(d, cx.pf, cx.rev_pair, row, rev);
    if near_wall(d, width) {
        let wf = wall_forces(&cx.params.bin, &cx.params.contact, d, kn_i, wall, dt);
        for (a, f) in acc.wall.iter_mut().zip(&wf[..4]) {
            *a += f;
        }
        fx += wf[0] + wf[2];
        fy += wf[1] + wf[3];
        tq += wf[4];
    } else if *wall != [0.0; 3] {
        *wall = [0.0; 3];
    }
    if let Some((bf, rec)) = cx.body.disc_force(d, kn_i, body_h, dt) {
        acc.records.push((slot as u32, rec));
        fx += bf[0];
        fy += bf[1];
        tq += bf[2];
    }

    d.vx += dt * fx * d.inv_m;
    d.vy += dt * (fy * d.inv_m - g);
    d.w += dt * tq * d.inv_i;
    d.x += dt * d.vx;
    d.y += dt * d.vy;
    // a centre strictly inside the bin passes both checks below (which look only past the
    // walls' planes), so most discs take this one test; NaN fails it
    if !(d.x > 0.0 && d.x < width && d.y > 0.0 && d.y < height) {
        // no wall lets a disc through (`crate::walls`): a centre too far past a wall's plane is
        // put back, its approach velocity removed
        acc.stops += u64::from(keep_inside(d, width));

        // NaN fails every comparison, so this also catches a non-finite position (and a
        // non-finite velocity, which makes the position non-finite in the same step)
        let inside = d.x > -d.r && d.x < width + d.r && d.y > -d.r && d.y < height;
        if !inside && acc.bad.is_none() {
            acc.bad = Some(slot);
        }
    }
    [fx, fy]
}

/// The neighbour list is saved as its rows, history and reference positions; the reverse index is
/// rebuilt on load exactly as a build makes it, so a loaded world steps bit for bit like the original.
mod neighbour_serde {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use crate::contact::PairHistory;
    use crate::neighbour::NeighbourList;

    #[derive(Serialize, Deserialize)]
    struct Saved {
        start: Vec<u32>,
        pj: Vec<u32>,
        hist: Vec<PairHistory>,
        x_ref: Vec<[f64; 2]>,
    }

    pub fn serialize<S: Serializer>(nl: &NeighbourList, s: S) -> Result<S::Ok, S::Error> {
        Saved {
            start: nl.start.clone(),
            pj: nl.pj.clone(),
            hist: nl.hist.clone(),
            x_ref: nl.x_ref.clone(),
        }
        .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<NeighbourList, D::Error> {
        let saved = Saved::deserialize(d)?;
        let n = saved.start.len().saturating_sub(1);
        let rows_ok = saved.start.windows(2).all(|w| w[0] <= w[1])
            && saved.start.first().is_none_or(|&s| s == 0)
            && saved
                .start
                .last()
                .is_none_or(|&s| s as usize == saved.pj.len());
        if !rows_ok
            || saved.pj.iter().any(|&j| j as usize >= n)
            || saved.hist.len() != saved.pj.len()
        {
            return Err(serde::de::Error::custom(
                "neighbour rows and pairs disagree",
            ));
        }
        let mut pi = Vec::with_capacity(saved.pj.len());
        for i in 0..n {
            for _ in saved.start[i]..saved.start[i + 1] {
                pi.push(i as u32);
            }
        }
        let mut nl = NeighbourList {
            start: saved.start,
            pi,
            pj: saved.pj,
            hist: saved.hist,
            x_ref: saved.x_ref,
            ..NeighbourList::default()
        };
        nl.index_reverse();
        Ok(nl)
    }
}
