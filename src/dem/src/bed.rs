//! Soil beds: preparation (loose random fill, settling under gravity, depth-graded material) and the
//! measurements of a bed at rest (surface, packing fraction, overlaps, wall reactions).
//!
//! # Preparation
//! 1. Loose fill: the discs on a jittered square grid of pitch 2·r_max + gap, row after row from the
//!    floor up, radii drawn from `radii_m` in equal numbers and shuffled, all from one seeded
//!    ChaCha8 generator (the same seed gives the same bed on any machine and thread count).
//! 2. Material by relative depth z/H in the loose fill (compaction is close to uniform, so z/H is
//!    kept when the fill settles), with density and stiffness from their [`DepthProfile`]s.
//! 3. Settle under gravity until the mean kinetic energy per disc falls below
//!    `settle_ke_ratio`·m̄·g·r̄ (the energy of lifting a mean disc by its radius), checked every
//!    `check_interval_s` after `min_time_s`, failing past `max_time_s`.
//!    With a `deposit_friction` μ₀, the fill is first deposited with friction μ₀, no rolling
//!    resistance and no tension spring until its energy is below [`DEPOSIT_KE_FACTOR`] times that
//!    criterion, then settled again with its own contact, both within `max_time_s`: μ₀ = 0 packs
//!    it to the densest random packing (a bin compacted before a test), μ₀ = μ pours it.
//! 4. Graded soils only: assign the material again from the settled depth, and settle again.
//!
//! A bed whose law is the seed's literal `modified` law is settled under the conventional law and
//! handed over with the literal law switched on: that law cannot bring a bed to rest. A caller may
//! name another law to settle under ([`BedSpec::prepare_settled_under`], `lugdem bed --settle-law`).

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::disc::DiscInit;
use crate::error::{non_negative, positive, DemError};
use crate::params::{ContactLaw, RollingResistance};
use crate::profile::DepthProfile;
use crate::world::World;
use crate::world_params::WorldParams;

/// A deposit ([`SettleParams::deposit_friction`]) ends at this many times the kinetic-energy
/// criterion: it only has to reach its packing, the second settling brings it to rest.
pub const DEPOSIT_KE_FACTOR: f64 = 10.0;

/// How to settle a fill.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SettleParams {
    /// Settled when mean kinetic energy per disc < this · m̄·g·r̄. Default 1e-5.
    pub settle_ke_ratio: f64,
    /// Never settled before this simulated time (s): the fill starts at rest. Default 0.2 s.
    pub min_time_s: f64,
    /// Give up past this simulated time (s). Default 10 s.
    pub max_time_s: f64,
    /// Check the energy every this much simulated time (s). Default 0.02 s.
    pub check_interval_s: f64,
    /// Interparticle friction while the fill is deposited (rolling resistance off, no tension
    /// spring), the discs' own contact restored for a second settling once it is at rest. A
    /// low value packs the bed denser, as a soil bin is compacted to a stated relative density:
    /// 0 gives the densest random packing, the state of a `dense` biaxial specimen, so that a
    /// wheel meets the packing its soil was calibrated on. Both settlings together stay within
    /// `max_time_s`. Default: none, the fill poured with its own contact.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deposit_friction: Option<f64>,
}

impl Default for SettleParams {
    fn default() -> Self {
        SettleParams {
            settle_ke_ratio: 1e-5,
            min_time_s: 0.2,
            max_time_s: 10.0,
            check_interval_s: 0.02,
            deposit_friction: None,
        }
    }
}

/// Everything that defines a soil bed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BedSpec {
    /// Bin, thickness, gravity, time step, contact law.
    pub world: WorldParams,
    /// Number of discs.
    pub disc_count: usize,
    /// Disc radii (m), used in equal numbers; seed: [0.002, 0.0025].
    pub radii_m: Vec<f64>,
    /// Disc density by depth (kg/m³).
    pub density_kg_m3: DepthProfile,
    /// Disc compression stiffness kn by depth (N/m); tension and tangential follow as ratios.
    pub kn_n_m: DepthProfile,
    /// Seed of the random fill.
    pub seed: u64,
    /// Settling.
    #[serde(default)]
    pub settle: SettleParams,
}

impl BedSpec {
    /// Checks the spec, naming the first bad field.
    pub fn validate(&self) -> Result<(), DemError> {
        self.world.validate()?;
        if self.disc_count == 0 || self.disc_count > 200_000 {
            return Err(DemError::param(
                "disc_count",
                "must be between 1 and 200000",
            ));
        }
        if self.radii_m.is_empty() || self.radii_m.len() > 16 {
            return Err(DemError::param("radii_m", "give between 1 and 16 radii"));
        }
        for (i, &r) in self.radii_m.iter().enumerate() {
            positive(&format!("radii_m[{i}]"), r)?;
            if r > 0.05 * self.world.bin.width_m {
                return Err(DemError::param(
                    format!("radii_m[{i}]"),
                    "larger than 5% of the bin width",
                ));
            }
        }
        self.density_kg_m3.validate("density_kg_m3")?;
        self.kn_n_m.validate("kn_n_m")?;
        positive("settle.settle_ke_ratio", self.settle.settle_ke_ratio)?;
        non_negative("settle.min_time_s", self.settle.min_time_s)?;
        positive("settle.max_time_s", self.settle.max_time_s)?;
        if let Some(mu) = self.settle.deposit_friction {
            non_negative("settle.deposit_friction", mu)?;
        }
        positive("settle.check_interval_s", self.settle.check_interval_s)
    }

    fn r_max(&self) -> f64 {
        self.radii_m.iter().cloned().fold(0.0, f64::max)
    }

    /// The loose fill (step 1 and 2 of the module docs).
    pub fn loose_fill(&self) -> Result<Vec<DiscInit>, DemError> {
        self.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let r_max = self.r_max();
        let gap = 0.2 * r_max;
        let pitch = 2.0 * r_max + gap;
        let jitter = 0.4 * gap;
        let width = self.world.bin.width_m;
        let cols = ((width - 2.0 * r_max - 2.0 * jitter) / pitch).floor() as usize + 1;
        let x0 = 0.5 * (width - (cols - 1) as f64 * pitch);
        let rows = self.disc_count.div_ceil(cols);
        let top = r_max + jitter + (rows - 1) as f64 * pitch + jitter;
        if top + r_max > self.world.bin.height_m {
            return Err(DemError::param(
                "world.bin.height_m",
                format!(
                    "the loose fill of {} discs reaches {:.3} m; the bin must be taller",
                    self.disc_count,
                    top + r_max
                ),
            ));
        }
        let mut radii: Vec<f64> = (0..self.disc_count)
            .map(|i| self.radii_m[i % self.radii_m.len()])
            .collect();
        radii.shuffle(&mut rng);
        let mut out = Vec::with_capacity(self.disc_count);
        for (i, &r) in radii.iter().enumerate() {
            let (row, col) = (i / cols, i % cols);
            let x = x0 + col as f64 * pitch + rng.random_range(-jitter..=jitter);
            let y = r_max + jitter + row as f64 * pitch + rng.random_range(-jitter..=jitter);
            let z_rel = (top - y) / top;
            out.push(DiscInit::at_rest(
                x,
                y,
                r,
                self.density_kg_m3.at(z_rel),
                self.kn_n_m.at(z_rel),
            ));
        }
        Ok(out)
    }

    /// Refuses a time step above the stability bound of the loose fill (the bound that the first
    /// settling world applies, [`crate::world::check_time_step`]), with a boundary of damping ratio
    /// `boundary_zeta` (0 for none) in force besides the soil's. A re-graded bed is checked again
    /// by the world itself. The refusal names `time_step_s` and the largest step accepted.
    pub fn check_time_step(&self, boundary_zeta: f64) -> Result<(), DemError> {
        let thickness = self.world.thickness_m;
        let ratio = self
            .loose_fill()?
            .iter()
            .map(|d| {
                d.density_kg_m3 * std::f64::consts::PI * d.radius_m * d.radius_m * thickness
                    / d.kn_n_m
            })
            .fold(f64::INFINITY, f64::min);
        crate::world::check_time_step(
            self.world.time_step_s,
            2.0 * ratio.sqrt(),
            self.world.contact.max_damping_ratio().max(boundary_zeta),
        )
    }

    /// Fills, settles and (for graded soils) re-grades the bed; see the module docs.
    pub fn prepare(&self) -> Result<(World, SettleReport), DemError> {
        self.prepare_with_progress(&mut |_| {})
    }

    /// As [`BedSpec::prepare`], calling `progress(t_s)` at every energy check.
    pub fn prepare_with_progress(
        &self,
        progress: &mut dyn FnMut(f64),
    ) -> Result<(World, SettleReport), DemError> {
        self.prepare_settled_under(None, progress)
    }

    /// As [`BedSpec::prepare_with_progress`], settling under `settle_law` instead of the default
    /// (the bed's own law, or the conventional one for the literal `modified` law, which cannot
    /// bring a bed to rest); the bed is handed over with its own law on either way. Settling under
    /// `modified` is allowed but will usually run to `settle.max_time_s` and fail.
    pub fn prepare_settled_under(
        &self,
        settle_law: Option<ContactLaw>,
        progress: &mut dyn FnMut(f64),
    ) -> Result<(World, SettleReport), DemError> {
        // The seed's literal law cannot bring a bed to rest (see contact::oida_ohkubo_adhesive):
        // such a bed is settled under the conventional law and handed over with the literal law on.
        let mut settle_params = self.world;
        settle_params.contact.law = settle_law.unwrap_or(match self.world.contact.law {
            ContactLaw::Modified => ContactLaw::Conventional,
            own => own,
        });
        let (mut world, mut settle_time) = match self.settle.deposit_friction {
            None => {
                let mut world = World::new(settle_params, &self.loose_fill()?)?;
                let settle_time = settle(&mut world, &self.settle, progress)?;
                (world, settle_time)
            }
            Some(mu) => self.deposit_then_settle(settle_params, mu, progress)?,
        };
        let graded = !matches!(self.density_kg_m3, DepthProfile::Uniform { .. })
            || !matches!(self.kn_n_m, DepthProfile::Uniform { .. });
        if graded {
            let surface = surface_height_m(&world);
            for slot in 0..world.discs().len() {
                let d = world.discs()[slot];
                let z_rel = (surface - d.y) / surface;
                let mass = self.density_kg_m3.at(z_rel)
                    * std::f64::consts::PI
                    * d.r
                    * d.r
                    * self.world.thickness_m;
                world.set_material(slot, mass, self.kn_n_m.at(z_rel))?;
            }
            world.set_time_step_s(self.world.time_step_s)?;
            let again = SettleParams {
                min_time_s: self.settle.min_time_s.min(0.1),
                ..self.settle
            };
            settle_time += settle(&mut world, &again, progress)?;
        }
        let report = SettleReport::measure(&world, settle_time);
        world.set_contact(self.world.contact)?;
        Ok((world, report))
    }

    /// Deposits the fill with friction `mu` (conventional law, rolling resistance off) until it
    /// has packed, then settles it again on its own contact under `settle_params`' law, within
    /// what is left of `settle.max_time_s`; returns the world and the simulated time spent.
    fn deposit_then_settle(
        &self,
        settle_params: WorldParams,
        mu: f64,
        progress: &mut dyn FnMut(f64),
    ) -> Result<(World, f64), DemError> {
        let own_settle_law = settle_params.contact.law;
        let mut deposit_params = settle_params;
        deposit_params.contact.friction_disc = mu;
        deposit_params.contact.rolling = RollingResistance::Off;
        deposit_params.contact.law = ContactLaw::Conventional;
        let mut world = World::new(deposit_params, &self.loose_fill()?)?;
        // The deposit only has to reach its packing: frictionless discs rattle long after they
        // have packed, and the second settling brings the bed to rest.
        let deposit = SettleParams {
            settle_ke_ratio: self.settle.settle_ke_ratio * DEPOSIT_KE_FACTOR,
            ..self.settle
        };
        let deposited = settle(&mut world, &deposit, progress)?;
        // At rest on the deposit's contact: the discs' own friction, rolling resistance and
        // tension on, settled again within what is left of the time allowed.
        let mut own = self.world.contact;
        own.law = own_settle_law;
        world.set_contact(own)?;
        let again = SettleParams {
            min_time_s: self.settle.min_time_s.min(0.1),
            max_time_s: self.settle.max_time_s - deposited,
            ..self.settle
        };
        let settled =
            settle(&mut world, &again, &mut |t| progress(deposited + t)).map_err(|_| {
                DemError::param(
                    "settle.max_time_s",
                    format!(
                    "the fill deposited with friction {mu} in {deposited:.2} s did not come to \
                     rest with its own contact within the {} s allowed in all (kinetic energy \
                     {:.3e} J)",
                    self.settle.max_time_s,
                    world.kinetic_energy_j()
                ),
                )
            })?;
        Ok((world, deposited + settled))
    }
}

/// Runs `world` until its kinetic energy meets the criterion; returns the simulated time spent.
pub fn settle(
    world: &mut World,
    p: &SettleParams,
    progress: &mut dyn FnMut(f64),
) -> Result<f64, DemError> {
    let dt = world.params().time_step_s;
    let n = world.discs().len() as f64;
    let g = world.params().gravity_m_s2;
    let mean_m = world.discs().iter().map(|d| d.mass_kg()).sum::<f64>() / n;
    let mean_r = world.discs().iter().map(|d| d.r).sum::<f64>() / n;
    let threshold = p.settle_ke_ratio * mean_m * g.max(1e-9) * mean_r * n;
    let every = ((p.check_interval_s / dt).round() as u64).max(1);
    let t0 = world.time_s();
    loop {
        world.run(every)?;
        let t = world.time_s() - t0;
        progress(t);
        if t >= p.min_time_s && world.kinetic_energy_j() < threshold {
            return Ok(t);
        }
        if t > p.max_time_s {
            return Err(DemError::param(
                "settle.max_time_s",
                format!(
                    "the bed did not settle within {} s (kinetic energy {:.3e} J, threshold {:.3e} J)",
                    p.max_time_s,
                    world.kinetic_energy_j(),
                    threshold
                ),
            ));
        }
    }
}

/// Height of the bed surface (m): the mean over columns 4·r_max wide of the highest disc top.
pub fn surface_height_m(world: &World) -> f64 {
    let profile = surface_profile(
        world,
        4.0 * world.discs().iter().map(|d| d.r).fold(0.0, f64::max),
    );
    let tops: Vec<f64> = profile.iter().filter_map(|&(_, y)| y).collect();
    tops.iter().sum::<f64>() / tops.len().max(1) as f64
}

/// The surface profile: for each column of width `column_m`, its centre x and the highest disc top
/// in it (None for an empty column).
pub fn surface_profile(world: &World, column_m: f64) -> Vec<(f64, Option<f64>)> {
    let width = world.params().bin.width_m;
    let cols = ((width / column_m).ceil() as usize).max(1);
    let mut top: Vec<Option<f64>> = vec![None; cols];
    for d in world.discs() {
        let c = ((d.x / column_m).floor().max(0.0) as usize).min(cols - 1);
        let y = d.y + d.r;
        top[c] = Some(top[c].map_or(y, |t: f64| t.max(y)));
    }
    top.into_iter()
        .enumerate()
        .map(|(c, t)| ((c as f64 + 0.5) * column_m, t))
        .collect()
}

/// Packing fraction: disc area whose centres lie in a window of the bed's interior (5·r_max away from
/// the walls, the floor and the surface), over the window's area.
pub fn packing_fraction(world: &World) -> f64 {
    let r_max = world.discs().iter().map(|d| d.r).fold(0.0, f64::max);
    let margin = 5.0 * r_max;
    let (x0, x1) = (margin, world.params().bin.width_m - margin);
    let (y0, y1) = (margin, surface_height_m(world) - margin);
    if x1 <= x0 || y1 <= y0 {
        return f64::NAN;
    }
    let area: f64 = world
        .discs()
        .iter()
        .filter(|d| d.x >= x0 && d.x < x1 && d.y >= y0 && d.y < y1)
        .map(|d| std::f64::consts::PI * d.r * d.r)
        .sum();
    area / ((x1 - x0) * (y1 - y0))
}

/// What a settled bed looks like.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SettleReport {
    /// Simulated settling time (s).
    pub settle_time_s: f64,
    /// Discs.
    pub discs: usize,
    /// Surface height (m).
    pub surface_height_m: f64,
    /// Packing fraction of the interior.
    pub packing_fraction: f64,
    /// Mean disc–disc contacts per disc.
    pub coordination: f64,
    /// Largest disc–disc overlap under the bed's own weight, as a fraction of the smaller radius.
    pub max_overlap_fraction: f64,
    /// Largest disc–floor/wall overlap as a fraction of the radius.
    pub max_wall_overlap_fraction: f64,
    /// Vertical floor + wall reaction over the bed's weight.
    pub reaction_over_weight: f64,
    /// Kinetic energy at the end (J).
    pub kinetic_energy_j: f64,
}

impl SettleReport {
    /// Measures `world` now.
    pub fn measure(world: &World, settle_time_s: f64) -> SettleReport {
        let stats = world.contact_stats();
        let r = world.wall_reactions();
        SettleReport {
            settle_time_s,
            discs: world.discs().len(),
            surface_height_m: surface_height_m(world),
            packing_fraction: packing_fraction(world),
            coordination: stats.coordination,
            max_overlap_fraction: stats.max_overlap_fraction,
            max_wall_overlap_fraction: stats.max_wall_overlap_fraction,
            reaction_over_weight: -(r.floor_n[1] + r.sides_n[1]) / world.weight_n(),
            kinetic_energy_j: world.kinetic_energy_j(),
        }
    }
}
