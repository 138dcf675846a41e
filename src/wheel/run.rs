//! One wheel pass over a settled bed.
//!
//! # Wheel dynamics (semi-implicit Euler, the DEM step's dt)
//! The wheel turns clockwise at the prescribed ω. Its centre moves by Newton's law under the
//! soil's force F (summed over the disc records of the step), the net vertical load W and the pull P:
//!
//! m·dv_x/dt = F_x − P (mode `pull`), or v_x = (1 − s)·ω·R (mode `slip`);
//! m·dv_y/dt = F_y − W;   x ← x + v·dt;   θ ← θ + ω·dt.
//!
//! # Placement and transient
//! The wheel starts at rest at `start_x_m`, with lug 0 at bottom dead centre, its lowest point 0.5 mm
//! above the highest bed surface within ±5 cm. The first `transient_s` (default a third of the run)
//! are discarded; all means are over the rest.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::dem::bed::surface_profile;
use crate::dem::{DemError, Disc, World};

use super::body::{WheelBody, WheelRecord, NO_LUG};
use super::geometry::WheelShape;
use super::measure::{mean_std, LugForceBin, Steady};
use super::spec::{Mode, Scenario, SpecError};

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
    /// the transient and at least half as long again; the means cover what was run.
    EndOfBin,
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
    /// A single lug's thrust, rolling resistance, tractive force and efficiency.
    pub lug: LugShare,
    /// The wheel as a whole.
    pub wheel: WheelSummary,
    /// Start and end of the averaging window (s).
    pub steady_window_s: [f64; 2],
    /// Why the pass ended: the set duration, or the wheel reaching the far end of the bin.
    pub ended_by: EndedBy,
    /// Lug passages in the window.
    pub lug_passages: f64,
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
        "the wheel reached the end of the bin at t = {time_s:.3} s (x = {x_m:.3} m), too early for a \
         steady part: shorten the transient, widen the bin or start the wheel further back"
    )]
    EndOfBin {
        /// Time.
        time_s: f64,
        /// Wheel centre x.
        x_m: f64,
    },
    /// The wheel's state became non-finite.
    #[error("the wheel's motion blew up at t = {time_s:.4} s (non-finite position or velocity): lower the time step or the loads")]
    WheelBlowUp {
        /// Time.
        time_s: f64,
    },
    /// Cancelled by the caller.
    #[error("cancelled")]
    Cancelled,
}

/// Runs `scenario` on a settled bed (prepared for `scenario.bed_spec()`). `progress(f)` is called with
/// the completed fraction and returns false to cancel.
pub fn run(
    scenario: &Scenario,
    settled: &World,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<RunOutput, RunError> {
    let shape = scenario.shape().clone();
    let wp = &scenario.wheel;
    let mut world = settled.clone();
    world.set_contact(scenario.soil.contact)?;
    world
        .set_time_step_with_boundary(scenario.run.time_step_s, scenario.wheel_damping_ratio())
        .map_err(|e| e.at_field("run.time_step_s"))?;
    // the discs the lugs throw about would force a rebuild every few steps with the bed's skin
    world.set_skin_fraction(WHEEL_SKIN_FRACTION)?;
    let dt = scenario.run.time_step_s;
    let steps = (scenario.run.duration_s / dt).round() as u64;
    let omega = wp.angular_velocity_deg_s.to_radians();
    let r_rim = wp.rim_radius_m;
    let width = scenario.soil.width_m;
    let r_max = world.discs().iter().map(|d| d.r).fold(0.0, f64::max);

    // the initial surface, for placement and sinkage
    let column = 4.0 * r_max;
    let profile: Vec<(f64, f64)> = surface_profile(&world, column)
        .into_iter()
        .filter_map(|(x, y)| y.map(|y| (x, y)))
        .collect();
    let surface_at = |x: f64, half: f64| -> f64 {
        let (sum, n) = profile
            .iter()
            .filter(|(cx, _)| (cx - x).abs() <= half)
            .fold((0.0, 0), |(s, n), (_, y)| (s + y, n + 1));
        if n == 0 {
            profile.iter().map(|p| p.1).sum::<f64>() / profile.len().max(1) as f64
        } else {
            sum / n as f64
        }
    };
    let highest_near = profile
        .iter()
        .filter(|(cx, _)| (cx - wp.start_x_m).abs() <= 0.05)
        .map(|p| p.1)
        .fold(f64::NEG_INFINITY, f64::max);
    let highest_near = if highest_near.is_finite() {
        highest_near
    } else {
        surface_at(wp.start_x_m, 0.05)
    };

    let mut theta = 0.0;
    let mut c = [
        wp.start_x_m,
        highest_near + shape.depth_below_centre_m(theta) + 5e-4,
    ];
    let mut v = [0.0, 0.0];
    if wp.mode == Mode::Slip {
        v[0] = (1.0 - wp.slip) * omega * r_rim;
    }

    let transient = scenario.transient_s();
    let sample_every = ((scenario.run.sample_interval_s / dt).round() as u64).max(1);
    let snapshot_every = if scenario.run.snapshot_interval_s > 0.0 {
        ((scenario.run.snapshot_interval_s / dt).round() as u64).max(1)
    } else {
        0
    };
    let initial = Snapshot {
        time_s: 0.0,
        discs: world.discs_by_id(),
        wheel_centre_m: c,
        wheel_theta_rad: theta,
    };
    let mut snapshots = Vec::new();
    let mut steady = Steady::new();
    let mut series = Vec::new();
    let mut records: Vec<(u32, WheelRecord)> = Vec::new();
    let mut lug_force = vec![[0.0f64; 2]; shape.lug_count];
    let progress_every = (steps / 200).max(1);
    let t0 = Instant::now();
    let rebuilds0 = world.rebuilds();
    let reach_end = width - shape.outer_radius_m() * 0.25;
    let mut ended_by = EndedBy::Duration;
    let mut ended_at = steps as f64 * dt;
    let mut steps_run = 0u64;

    for step in 0..steps {
        steps_run = step + 1;
        let body = WheelBody::new(
            &shape,
            scenario.soil.contact,
            wp.friction,
            c,
            v,
            theta,
            omega,
        )
        .with_damping_ratio(scenario.wheel_damping_ratio());
        world.step_with(&body, &mut records)?;
        // sum the records in slot order: deterministic
        let (mut f, mut moment, mut rim_fx) = ([0.0f64; 2], 0.0, 0.0);
        lug_force.iter_mut().for_each(|l| *l = [0.0; 2]);
        for (_, r) in &records {
            f[0] += r.force_n[0];
            f[1] += r.force_n[1];
            moment += r.moment_nm;
            rim_fx += r.rim_force_n[0];
            for (lug, lf) in r.lugs {
                if lug != NO_LUG {
                    lug_force[lug as usize][0] += lf[0];
                    lug_force[lug as usize][1] += lf[1];
                }
            }
        }
        let t = (step + 1) as f64 * dt;
        // drive torque: the soil's moment on the wheel is counter-clockwise positive; the motor
        // supplies its opposite in the (clockwise) direction of rotation
        let drive_torque = moment;
        let (slip_now, sinkage_now) = (
            1.0 - v[0] / (omega * r_rim),
            surface_at(c[0], 0.01) - (c[1] - r_rim),
        );
        if t > transient {
            steady.steps += 1;
            for (k, lf) in lug_force.iter().enumerate() {
                let alpha = shape.lug_direction_rad(k, theta);
                let phi = shape.lug_angle_from_bdc_rad(k, theta);
                let (tk, rk) = steady.add_lug(*lf, alpha, phi);
                steady.thrust += tk;
                steady.rolling += rk;
            }
            steady.net_traction += f[0];
            steady.rim_traction += rim_fx;
            steady.vertical += f[1];
            steady.torque += drive_torque;
            steady.slip[0] += slip_now;
            steady.slip[1] += slip_now * slip_now;
            steady.sinkage[0] += sinkage_now;
            steady.sinkage[1] += sinkage_now * sinkage_now;
            steady.speed += v[0];
        }
        if step % sample_every == 0 || step + 1 == steps {
            series.push(Sample {
                time_s: t,
                x_m: c[0],
                y_m: c[1],
                speed_m_s: v[0],
                slip: slip_now,
                sinkage_m: sinkage_now,
                net_traction_n: f[0],
                vertical_n: f[1],
                drive_torque_nm: drive_torque,
            });
        }
        // wheel dynamics
        let ax = (f[0] - wp.pull_n) / wp.mass_kg;
        let ay = (f[1] - wp.vertical_load_n) / wp.mass_kg;
        if wp.mode == Mode::Pull {
            v[0] += dt * ax;
        }
        v[1] += dt * ay;
        c[0] += dt * v[0];
        c[1] += dt * v[1];
        theta += dt * omega;
        if snapshot_every > 0 && (step + 1) % snapshot_every == 0 {
            snapshots.push(Snapshot {
                time_s: t,
                discs: world.discs_by_id(),
                wheel_centre_m: c,
                wheel_theta_rad: theta,
            });
        }
        if !(c[0].is_finite() && c[1].is_finite() && v[0].is_finite() && v[1].is_finite()) {
            return Err(RunError::WheelBlowUp { time_s: t });
        }
        if c[0] > reach_end || c[0] < 0.0 {
            if t <= transient + scenario.run.duration_s.min(transient) * 0.5 || c[0] < 0.0 {
                return Err(RunError::EndOfBin {
                    time_s: t,
                    x_m: c[0],
                });
            }
            ended_by = EndedBy::EndOfBin;
            ended_at = t;
            break;
        }
        if step % progress_every == 0 && !progress((step + 1) as f64 / steps as f64) {
            return Err(RunError::Cancelled);
        }
    }
    progress(1.0);
    let wall_s = t0.elapsed().as_secs_f64();

    let n = steady.steps.max(1) as f64;
    let (slip, slip_std) = mean_std(steady.slip, steady.steps);
    let (sinkage, sinkage_std) = mean_std(steady.sinkage, steady.steps);
    let thrust = steady.thrust / n;
    let rolling = steady.rolling / n;
    let tractive = thrust - rolling;
    let net = steady.net_traction / n;
    let rim = steady.rim_traction / n;
    let speed = steady.speed / n;
    let torque = steady.torque / n;
    let pull = match wp.mode {
        Mode::Pull => wp.pull_n,
        Mode::Slip => net,
    };
    let steady_s = n * dt;
    let result = RunResult {
        schema: SCHEMA.into(),
        inputs: scenario.clone(),
        slip,
        slip_std,
        sinkage_m: sinkage,
        sinkage_std_m: sinkage_std,
        lug: LugShare {
            thrust_n: thrust,
            rolling_resistance_n: rolling,
            tractive_force_n: tractive,
            tractive_efficiency: if thrust != 0.0 {
                tractive / thrust
            } else {
                f64::NAN
            },
        },
        wheel: WheelSummary {
            net_traction_n: net,
            rim_traction_n: rim,
            lugs_plus_rim_n: tractive + rim,
            pull_n: pull,
            vertical_reaction_n: steady.vertical / n,
            drive_torque_nm: torque,
            speed_m_s: speed,
            power_efficiency: if torque > 0.0 {
                pull * speed / (torque * omega)
            } else {
                f64::NAN
            },
        },
        steady_window_s: [ended_at - steady_s, ended_at],
        ended_by,
        lug_passages: steady_s * omega / shape.pitch_rad(),
        lug_forces: steady.distribution(),
        time_series: series,
        performance: Performance {
            particles: world.discs().len(),
            steps: steps_run,
            wall_s,
            rebuilds: world.rebuilds() - rebuilds0,
        },
    };
    let last = Snapshot {
        time_s: ended_at,
        discs: world.discs_by_id(),
        wheel_centre_m: c,
        wheel_theta_rad: theta,
    };
    Ok(RunOutput {
        result,
        initial,
        last,
        snapshots,
        shape,
    })
}
