//! One biaxial compression test: a specimen confined at σ₃ and shortened between its platens.
//!
//! # Why a biaxial test
//! A 2D disc bed can run a direct shear box or a biaxial cell. The box imposes its shear plane
//! between its halves and has a stress field that is neither uniform nor known along it (the
//! normal and shear stresses on the plane are read as the box's forces over its length, which its
//! ends and the rotation of the principal axes distort); the biaxial cell's frictionless walls keep
//! the principal axes on the walls and the stresses σ₁ = σ_yy, σ₃ = σ_xx are read from the walls
//! exactly, so the stress path (σ₃ held, σ₁ rising to a peak and falling to the critical state) is
//! clean, and it is the test in which the published friction angles of 2D disc packings were
//! measured. Both give the same Mohr–Coulomb parameters of a material; the biaxial test gives them
//! with fewer assumptions.
//!
//! # Set-up
//! From a [`Specimen`] at rest under its preparation stress, (1) the four walls are held at σ₃
//! until the specimen is at rest under it ([`super::specimen::Equilibrium`]); (2) the platens close
//! at a constant speed v_p = ε̇·H₀/2 each while the side walls are held at σ₃
//! ([`super::cell`]), until the axial strain reaches `axial_strain_max`. The platens start from
//! rest and reach v_p uniformly over the first [`RAMP_STRAIN`] of axial strain (a platen started
//! at full speed sends a compression wave through the specimen whose stress, ~√(m·kn)·v_p/(d̄·t),
//! is several times σ₃ at these rates, and would stand as a false peak). The strain rate is set
//! by the inertial number, ε̇ = I·√(σ₃/ρ)/d̄ (ρ the disc density, d̄ the mean diameter), the same
//! I at every confinement. Gravity is off.
//!
//! # Rate
//! Two rates bound a quasi-static shear. The inertial number: I ≤ 10⁻² keeps the grains' inertia's
//! own contribution to the friction coefficient below about 0.01 (μ(I) ≈ μ_min + b·I with b ≈ 1
//! for dense disc flows, da Cruz et al. 2005, PRE 72 021309). The contacts' dashpots: a dashpot
//! c = 2ζ·√(m̄·kn) sheared at the mean rate carries a stress c·ε̇/t, which over the confinement is
//!
//! R = c·ε̇/(σ₃·t) = √π·ζ·I·√κ,   κ = kn/(σ₃·t),
//!
//! a viscous stress that raises σ₁ and the friction angle with it (the grains' fluctuating
//! velocities exceed ε̇·d̄, so the share is larger still); R ≤ [`MAX_VISCOUS_RATIO`] is required.
//! Stiff, damped discs need slow shears.
//!
//! # Readings
//! Every `sample_strain` of axial strain, the means of σ₁ = σ_yy and σ₃ = σ_xx over the steps since
//! the last sample, the axial strain ε₁ and the volumetric strain ε_v (compression positive) at the
//! sample, and the mobilised friction angle sinφ_m = (σ₁ − σ₃)/(σ₁ + σ₃). The **peak** is the
//! sample of largest φ_m; the **critical state** is the mean of σ₁ and σ₃ over the samples with
//! ε₁ ≥ `critical_from_strain`.
//!
//! # Validity
//! A test checks that the specimen is at least [`MIN_DISCS_ACROSS`] mean diameters wide (a shear
//! band is about ten discs wide), that σ₃ was held within [`CONFINEMENT_TOLERANCE`] on average,
//! that the shear stayed quasi-static (I ≤ [`MAX_INERTIAL_NUMBER`] with the measured σ₃ and the
//! dashpots' share R ≤ [`MAX_VISCOUS_RATIO`]), that the
//! critical-state window is steady (φ_m changes across it by at most [`MAX_CRITICAL_DRIFT_DEG`]
//! beyond what its fluctuations explain, [`super::stationarity`],
//! and the specimen neither dilates nor contracts faster than |dε_v/dε₁| ≤
//! [`MAX_CRITICAL_DILATANCY`]) and that no contact overlaps by more than [`MAX_OVERLAP`] of a
//! radius (grains that soft are not the grains of the literature's rigid-disc angles).

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::cell::{Cell, Control, LEFT, RIGHT};
use super::error::SoilTestError;
use super::least_squares::line;
use super::mohr_coulomb::FailureState;
use super::progress::{run_to_end, Progress, Stepped};
use super::spec::ShearSettings;
use super::specimen::{compaction_speed_m_s, disc_area_m2, Equilibrium, Specimen};
use super::stationarity;
use super::validity::{Check, Validity};
use crate::dem::World;

/// Fewest mean diameters across a valid specimen.
pub const MIN_DISCS_ACROSS: f64 = 10.0;
/// Largest mean error of the held confinement, relative.
pub const CONFINEMENT_TOLERANCE: f64 = 0.05;
/// Largest inertial number of a quasi-static shear.
pub const MAX_INERTIAL_NUMBER: f64 = 1e-2;
/// Largest change of φ_m across the critical-state window beyond its fluctuations, |D| − 2·s_D
/// ([`super::stationarity`]) (°).
pub const MAX_CRITICAL_DRIFT_DEG: f64 = 2.0;
/// Largest |dε_v/dε₁| in the critical-state window.
pub const MAX_CRITICAL_DILATANCY: f64 = 0.1;
/// The checks that concern only the critical state (its window's drift and dilatancy): a peak
/// envelope stands without them.
pub const CRITICAL_STATE_CHECKS: [&str; 2] = ["critical_drift_deg", "critical_dilatancy"];
/// Largest contact overlap, as a fraction of the smaller radius.
pub const MAX_OVERLAP: f64 = 0.2;
/// Largest dashpot stress over the confinement, √π·ζ·I·√κ (module docs).
pub const MAX_VISCOUS_RATIO: f64 = 0.05;
/// Axial strain over which the platens accelerate to their speed.
pub const RAMP_STRAIN: f64 = 0.005;

/// One reading of a biaxial test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BiaxialSample {
    /// Axial strain ε₁ = 1 − H/H₀.
    pub axial_strain: f64,
    /// Volumetric (area) strain ε_v = 1 − W·H/(W₀·H₀), compression positive.
    pub volumetric_strain: f64,
    /// Major principal stress σ₁ = σ_yy (Pa).
    pub sigma1_pa: f64,
    /// Minor principal stress σ₃ = σ_xx (Pa).
    pub sigma3_pa: f64,
    /// Mobilised friction angle asin((σ₁ − σ₃)/(σ₁ + σ₃)) (°).
    pub mobilised_friction_angle_deg: f64,
}

/// A failure state of a test: where and at what stresses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    /// Axial strain at the state (the window's mean for the critical state).
    pub axial_strain: f64,
    /// Major principal stress σ₁ (Pa).
    pub sigma1_pa: f64,
    /// Minor principal stress σ₃ (Pa).
    pub sigma3_pa: f64,
    /// Mobilised friction angle (°), the secant angle of the state's Mohr circle.
    pub mobilised_friction_angle_deg: f64,
}

impl Failure {
    /// The state's principal stresses.
    pub fn state(&self) -> FailureState {
        FailureState {
            sigma3_pa: self.sigma3_pa,
            sigma1_pa: self.sigma1_pa,
        }
    }
}

/// The result of one biaxial test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BiaxialResult {
    /// Seed of the specimen's fill.
    pub seed: u64,
    /// Target confinement σ₃ (Pa).
    pub confining_pa: f64,
    /// Discs in the specimen.
    pub discs: usize,
    /// Width W₀ and height H₀ at the start of shearing (m).
    pub specimen_m: [f64; 2],
    /// Solid fraction (disc area over W₀·H₀) at the start of shearing.
    pub solid_fraction: f64,
    /// Mean contacts per disc at the start of shearing.
    pub coordination: f64,
    /// Axial strain rate ε̇ (1/s).
    pub strain_rate_per_s: f64,
    /// Inertial number I = ε̇·d̄·√(ρ/σ₃) with the measured mean σ₃.
    pub inertial_number: f64,
    /// Stiffness number κ = kn/(σ₃·t): about 1/κ is the contacts' overlap over a diameter
    /// (rigid grains: κ ≥ 1000).
    pub stiffness_number: f64,
    /// The dashpots' stress over the confinement, √π·ζ·I·√κ (module docs).
    pub viscous_ratio: f64,
    /// The readings.
    pub curve: Vec<BiaxialSample>,
    /// The peak.
    pub peak: Failure,
    /// The critical state.
    pub critical: Failure,
    /// The test's checks.
    pub validity: Validity,
    /// Steps run: bringing the specimen to rest under σ₃, then shearing.
    pub steps: [u64; 2],
    /// Wall-clock time of the test (s), preparation of the specimen not included.
    pub wall_s: f64,
}

/// The test now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BiaxialState {
    /// Whether the platens are closing (false: bringing the specimen to rest under σ₃).
    pub shearing: bool,
    /// Axial strain so far.
    pub axial_strain: f64,
    /// Steps run.
    pub steps: u64,
}

enum Phase {
    Confining(Equilibrium),
    Shearing,
    Over,
}

/// A biaxial test in progress.
pub struct BiaxialTest<'a> {
    settings: &'a ShearSettings,
    world: World,
    cell: Cell,
    seed: u64,
    sigma3: f64,
    density: f64,
    kn: f64,
    thickness: f64,
    d_mean: f64,
    zeta: f64,
    phase: Phase,
    confine_cap: [f64; 4],
    strain_rate: f64,
    start: Option<StartOfShear>,
    sums: [f64; 2],
    summed: u64,
    next_sample: f64,
    curve: Vec<BiaxialSample>,
    steps: [u64; 2],
    t0: Instant,
}

struct StartOfShear {
    w0: f64,
    h0: f64,
    solid_fraction: f64,
    coordination: f64,
}

impl<'a> BiaxialTest<'a> {
    /// A test at confinement `sigma3_pa` on a copy of `specimen`.
    pub fn new(specimen: &Specimen, sigma3_pa: f64, settings: &'a ShearSettings) -> Self {
        let density = specimen.material.density_kg_m3;
        let d_mean = specimen.d_mean_m;
        let confine_cap = compaction_speed_m_s(&specimen.cell, sigma3_pa, density, d_mean);
        BiaxialTest {
            settings,
            world: specimen.world.clone(),
            cell: specimen.cell.clone(),
            seed: specimen.seed,
            sigma3: sigma3_pa,
            density,
            kn: specimen.material.kn_n_m,
            thickness: specimen.world.params().thickness_m,
            d_mean,
            zeta: specimen.world.params().contact.max_damping_ratio(),
            confine_cap,
            phase: Phase::Confining(Equilibrium::new(sigma3_pa, confine_cap)),
            strain_rate: settings.inertial_number * (sigma3_pa / density).sqrt() / d_mean,
            start: None,
            sums: [0.0; 2],
            summed: 0,
            next_sample: settings.sample_strain,
            curve: Vec::new(),
            steps: [0, 0],
            t0: Instant::now(),
        }
    }

    /// Steps the shear will take (the confinement's are not known beforehand).
    pub fn shear_steps(&self) -> u64 {
        let dt = self.world.params().time_step_s;
        (self.settings.axial_strain_max / (self.strain_rate * dt)).ceil() as u64
    }

    /// The test now.
    pub fn state(&self) -> BiaxialState {
        BiaxialState {
            shearing: matches!(self.phase, Phase::Shearing),
            axial_strain: self.axial_strain(),
            steps: self.steps[0] + self.steps[1],
        }
    }

    fn axial_strain(&self) -> f64 {
        self.start
            .as_ref()
            .map_or(0.0, |s| 1.0 - self.cell.height_m() / s.h0)
    }

    /// One step: bringing the specimen to rest under σ₃, then shearing it (module docs).
    pub fn step(&mut self) -> Result<Stepped, SoilTestError> {
        match &mut self.phase {
            Phase::Over => Ok(Stepped::Over),
            Phase::Confining(rest) => {
                let cap = self.confine_cap;
                let stresses =
                    self.cell
                        .step(&mut self.world, [Control::Pressure(self.sigma3); 4], cap)?;
                self.steps[0] += 1;
                let (seed, sigma3) = (self.seed, self.sigma3);
                let what = move || format!("the specimen of seed {seed} under {sigma3} Pa");
                let dt = self.world.params().time_step_s;
                if rest.add(stresses, self.cell.speeds_m_s(), &what, dt)? == Some(true) {
                    self.cell.stop();
                    let stats = self.world.contact_stats();
                    let area = disc_area_m2(&self.world);
                    let (w0, h0) = (self.cell.width_m(), self.cell.height_m());
                    self.start = Some(StartOfShear {
                        w0,
                        h0,
                        solid_fraction: area / (w0 * h0),
                        coordination: stats.coordination,
                    });
                    self.phase = Phase::Shearing;
                }
                Ok(Stepped::Running)
            }
            Phase::Shearing => {
                let start = self.start.as_ref().expect("shearing starts from a start");
                // uniform acceleration to v_p over RAMP_STRAIN: v_p reached after 2·RAMP_STRAIN/ε̇
                let dt = self.world.params().time_step_s;
                let ramp_s = 2.0 * RAMP_STRAIN / self.strain_rate;
                let ramp = ((self.steps[1] as f64 + 1.0) * dt / ramp_s).min(1.0);
                let platen = ramp * self.strain_rate * start.h0 / 2.0;
                // the side walls may follow the specimen's bulging at up to ten times the
                // platens' rate of closing, and no faster
                let side_cap = 10.0 * self.strain_rate * start.w0;
                let mut controls = [Control::Speed(-platen); 4];
                controls[LEFT] = Control::Pressure(self.sigma3);
                controls[RIGHT] = Control::Pressure(self.sigma3);
                let mut caps = [platen; 4];
                caps[LEFT] = side_cap;
                caps[RIGHT] = side_cap;
                let (sxx, syy) = self.cell.step(&mut self.world, controls, caps)?;
                self.steps[1] += 1;
                self.sums[0] += sxx;
                self.sums[1] += syy;
                self.summed += 1;
                let strain = self.axial_strain();
                if strain >= self.next_sample {
                    let n = self.summed as f64;
                    let (s3, s1) = (self.sums[0] / n, self.sums[1] / n);
                    let volume = self.cell.width_m() * self.cell.height_m();
                    self.curve.push(BiaxialSample {
                        axial_strain: strain,
                        volumetric_strain: 1.0 - volume / (start.w0 * start.h0),
                        sigma1_pa: s1,
                        sigma3_pa: s3,
                        mobilised_friction_angle_deg: mobilised_deg(s1, s3),
                    });
                    self.sums = [0.0; 2];
                    self.summed = 0;
                    self.next_sample += self.settings.sample_strain;
                }
                if strain >= self.settings.axial_strain_max {
                    self.phase = Phase::Over;
                    return Ok(Stepped::Over);
                }
                Ok(Stepped::Running)
            }
        }
    }

    /// Runs the test to its end, reporting to `progress`.
    pub fn run(mut self, progress: &Progress) -> Result<BiaxialResult, SoilTestError> {
        run_to_end(progress, || self.step())?;
        self.finish()
    }

    /// The result of a test that is over (module docs).
    pub fn finish(self) -> Result<BiaxialResult, SoilTestError> {
        let Some(start) = self.start.as_ref() else {
            return Err(SoilTestError::NotSettled {
                what: format!(
                    "the specimen of seed {} under {} Pa",
                    self.seed, self.sigma3
                ),
                time_s: self.world.time_s(),
                detail: "the test was finished before it sheared".into(),
            });
        };
        let s = self.settings;
        let peak = self
            .curve
            .iter()
            .max_by(|a, b| {
                a.mobilised_friction_angle_deg
                    .total_cmp(&b.mobilised_friction_angle_deg)
            })
            .map(failure)
            .unwrap_or(Failure {
                axial_strain: f64::NAN,
                sigma1_pa: f64::NAN,
                sigma3_pa: f64::NAN,
                mobilised_friction_angle_deg: f64::NAN,
            });
        let window: Vec<&BiaxialSample> = self
            .curve
            .iter()
            .filter(|c| c.axial_strain >= s.critical_from_strain)
            .collect();
        let mean = |f: fn(&BiaxialSample) -> f64| {
            window.iter().map(|c| f(c)).sum::<f64>() / window.len() as f64
        };
        let (s1, s3) = (mean(|c| c.sigma1_pa), mean(|c| c.sigma3_pa));
        let critical = Failure {
            axial_strain: mean(|c| c.axial_strain),
            sigma1_pa: s1,
            sigma3_pa: s3,
            mobilised_friction_angle_deg: mobilised_deg(s1, s3),
        };
        let shear_s3 =
            self.curve.iter().map(|c| c.sigma3_pa).sum::<f64>() / self.curve.len() as f64;
        let inertial = self.strain_rate * self.d_mean * (self.density / shear_s3).sqrt();
        let kappa = self.kn / (self.sigma3 * self.thickness);
        let viscous = std::f64::consts::PI.sqrt() * self.zeta * inertial * kappa.sqrt();
        let slope = |f: fn(&BiaxialSample) -> f64| {
            let pts: Vec<(f64, f64)> = window.iter().map(|c| (c.axial_strain, f(c))).collect();
            line(&pts, "axial strain").map_or(f64::NAN, |l| l.b)
        };
        let phi_window: Vec<(f64, f64)> = window
            .iter()
            .map(|c| (c.axial_strain, c.mobilised_friction_angle_deg))
            .collect();
        let drift = stationarity::drift(&phi_window, "axial strain").ok();
        let (d, d_se) = drift.map_or((f64::NAN, f64::NAN), |d| (d.drift, d.drift_se));
        let dilatancy = slope(|c| c.volumetric_strain).abs();
        let across = start.w0 / self.d_mean;
        let overlap = self.world.contact_stats().max_overlap_fraction;
        let checks = vec![
            Check::at_least(
                "discs_across_specimen",
                across,
                MIN_DISCS_ACROSS,
                format!(
                    "the specimen is {across:.1} mean diameters wide; a shear band is about ten \
                     discs wide, so at least {MIN_DISCS_ACROSS} are needed"
                ),
            ),
            Check::at_most(
                "confinement_error",
                (shear_s3 / self.sigma3 - 1.0).abs(),
                CONFINEMENT_TOLERANCE,
                format!(
                    "σ₃ was held at {shear_s3:.0} Pa on average for {:.0} Pa",
                    self.sigma3
                ),
            ),
            Check::at_most(
                "inertial_number",
                inertial,
                MAX_INERTIAL_NUMBER,
                format!("the shear's inertial number is {inertial:.2e}: above 1e-2 it is no longer quasi-static"),
            ),
            Check::at_most(
                "viscous_ratio",
                viscous,
                MAX_VISCOUS_RATIO,
                format!("the contacts' dashpots carry about {:.1} % of the confinement at this rate (√π·ζ·I·√κ): shear slower or with lighter damping", 100.0 * viscous),
            ),
            Check::at_most(
                CRITICAL_STATE_CHECKS[0],
                drift.map_or(f64::NAN, |d| d.beyond_noise()),
                MAX_CRITICAL_DRIFT_DEG,
                format!(
                    "the mobilised friction angle changes by {d:.2} ± {d_se:.2}° across the \
                     critical-state window (from axial strain {}), more than its fluctuations \
                     explain: the critical state is not reached",
                    s.critical_from_strain
                ),
            ),
            Check::at_most(
                CRITICAL_STATE_CHECKS[1],
                dilatancy,
                MAX_CRITICAL_DILATANCY,
                format!(
                    "the specimen's volume still changes at |dε_v/dε₁| = {dilatancy:.3} in the \
                     critical-state window: the critical state is not reached"
                ),
            ),
            Check::at_most(
                "max_overlap_fraction",
                overlap,
                MAX_OVERLAP,
                format!(
                    "a contact overlaps by {:.0} % of a radius: the discs are too soft for the \
                     confinement",
                    100.0 * overlap
                ),
            ),
        ];
        Ok(BiaxialResult {
            seed: self.seed,
            confining_pa: self.sigma3,
            discs: self.world.discs().len(),
            specimen_m: [start.w0, start.h0],
            solid_fraction: start.solid_fraction,
            coordination: start.coordination,
            strain_rate_per_s: self.strain_rate,
            inertial_number: inertial,
            stiffness_number: kappa,
            viscous_ratio: viscous,
            curve: self.curve.clone(),
            peak,
            critical,
            validity: Validity::of(checks),
            steps: self.steps,
            wall_s: self.t0.elapsed().as_secs_f64(),
        })
    }
}

fn mobilised_deg(sigma1: f64, sigma3: f64) -> f64 {
    ((sigma1 - sigma3) / (sigma1 + sigma3)).asin().to_degrees()
}

fn failure(c: &BiaxialSample) -> Failure {
    Failure {
        axial_strain: c.axial_strain,
        sigma1_pa: c.sigma1_pa,
        sigma3_pa: c.sigma3_pa,
        mobilised_friction_angle_deg: c.mobilised_friction_angle_deg,
    }
}
