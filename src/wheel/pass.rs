//! One wheel pass as a steppable model: [`WheelPass::new`] sets the wheel on the bed,
//! [`WheelPass::step`] advances the DEM and the wheel by one time step, [`WheelPass::state`] reads
//! the wheel now, and [`WheelPass::finish`] gives the summary. Progress, cancellation and
//! snapshots are the caller's ([`super::run::run`] is the usual loop).
//!
//! # Wheel dynamics (semi-implicit Euler, the DEM step's dt)
//! The wheel turns clockwise at the prescribed ω. Its centre moves by Newton's law under the
//! soil's force F (summed over the disc records of the step, in slot order), the net vertical load
//! W and the pull P:
//!
//! m·dv_x/dt = F_x − P (mode `pull`), or v_x = (1 − s)·ω·R (mode `slip`);
//! m·dv_y/dt = F_y − W;   x ← x + v·dt;   θ ← θ + ω·dt
//!
//! (v first, then x with the new v). The soil's moment M on the wheel (counter-clockwise positive)
//! is the drive torque the motor must supply in the clockwise direction of rotation.
//!
//! # Static phase
//! With `run.static_s` > 0 the pass begins as a testbed's set-down: for `static_s` the wheel
//! neither turns nor travels (ω = 0 in the contacts, θ and x held, v_x = 0) and only
//! m·dv_y/dt = F_y − W moves it, so it sinks under its load; then it is driven as above (in mode
//! `slip` at v_x = (1 − s)·ω·R from the first driven step) for `duration_s`. The static sinkage is
//! the sinkage (local definition, [`super::measure`]) of the wheel at the end of the static phase,
//! the static vertical reaction the mean F_y over the last quarter of it. The samples of the
//! static phase show slip 0 (no turning, no travel).
//!
//! # Transient and end
//! The averaging starts after `transient_s` of driving (default a third of `duration_s`), or,
//! with `transient_m`, at the first driven step at which the centre has travelled that far from
//! where it was set down; all means are over the rest. The pass is over after
//! `static_s + duration_s`, or when the wheel centre comes within a quarter of the outer radius of
//! the far wall once it has been averaging for at least half the transient (or half the drive,
//! if shorter); earlier is refused: no usable steady part.
//!
//! # Dragged back
//! In mode `pull`, a wheel that slides back past its contact patch, or to the wall line near the
//! left wall ([`super::hold`]), cannot hold the pull: the pass stops at that step, before the wheel
//! reaches the wall, and is a result with `pull_held: false`. Its figures are the means over the
//! window if it holds at least one lug passage, else over the whole drive (from the end of the
//! static phase); its slip, over what was measured, is above 1. To have them, the drive's sums are
//! kept beside the window's until the window holds a lug passage.

use std::time::Instant;

use crate::dem::{Disc, DiscSteps, World};

use super::body::{WheelBody, WheelRecord, NO_LUG};
use super::hold::{DragBack, HoldLimits};
use super::measure::{LugForceBin, Steady, StepReadings};
use super::placement::{place, Surface, SINKAGE_HALF_WIDTH_M};
use super::polygon::P2;
use super::run::{
    EndedBy, LugShare, Performance, RunError, RunOutput, RunResult, Sample, Snapshot, WheelSummary,
    SCHEMA, WHEEL_SKIN_FRACTION,
};
use super::soundness;
use super::spec::{Mode, Scenario};

/// What a step left: the pass goes on, or it is over and why.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stepped {
    /// More steps to run.
    Running,
    /// The pass is over: [`WheelPass::finish`] gives the summary.
    Over(EndedBy),
}

/// The wheel now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassState {
    /// Time since the start of the pass (s).
    pub time_s: f64,
    /// Steps run.
    pub step: u64,
    /// Steps run over the steps of the set duration, in [0, 1].
    pub fraction_done: f64,
    /// Wheel centre (m).
    pub centre_m: P2,
    /// Wheel centre velocity (m/s).
    pub velocity_m_s: P2,
    /// Turn angle (rad, clockwise).
    pub theta_rad: f64,
    /// Slip 1 − v_x/(ω·R) of the last step.
    pub slip: f64,
    /// Sinkage of the last step (m), local definition (see [`super::measure`]).
    pub sinkage_m: f64,
    /// Whether the wheel is still in its static phase (set down, not turning).
    pub static_phase: bool,
    /// Whether the steps are being averaged (the transient is over).
    pub averaging: bool,
}

/// The end of the static phase: what the set-down wheel did under its load.
#[derive(Debug, Clone, Copy, PartialEq)]
struct StaticEnd {
    sinkage_m: f64,
    vertical_reaction_n: f64,
}

/// A wheel pass in progress: the bed, the wheel's state and the running sums.
pub struct WheelPass<'a> {
    scenario: &'a Scenario,
    world: World,
    body: WheelBody<'a>,
    surface: Surface,
    records: Vec<(u32, WheelRecord)>,
    lug_force: Vec<[f64; 2]>,
    steady: Steady,
    /// The sums of the whole drive, kept until the window holds a lug passage (a wheel dragged
    /// back before then is measured over them).
    drive: Option<Steady>,
    /// Mode `pull`: the limits of a held pull.
    hold: Option<HoldLimits>,
    dragged: Option<DragBack>,
    series: Vec<Sample>,
    initial: Snapshot,
    dt: f64,
    omega: f64,
    steps: u64,
    static_steps: u64,
    static_end_s: f64,
    /// Σ F_y over the last quarter of the static phase and the steps summed.
    static_vertical: (f64, u64),
    static_end: Option<StaticEnd>,
    drive_velocity_m_s: P2,
    start_x_m: f64,
    bed_mean_surface_m: f64,
    /// Driven time at which the averaging started (s).
    averaging_from_s: Option<f64>,
    sample_every: u64,
    transient: f64,
    reach_end: f64,
    step: u64,
    centre_m: P2,
    velocity_m_s: P2,
    theta_rad: f64,
    slip: f64,
    sinkage_m: f64,
    ended: Option<(EndedBy, f64)>,
    t0: Instant,
    rebuilds0: u64,
    wall_stops0: u64,
    /// The bed's disc-steps when the pass began.
    disc_steps0: DiscSteps,
    /// Least height of the wheel's lowest point (its outer radius) above the floor while driven (m).
    lowest_m: f64,
}

/// The soil's action on the wheel in one step, summed from the disc records.
struct SoilOnWheel {
    /// Force on the wheel (N), x and y.
    force_n: [f64; 2],
    /// The torque the drive supplies in the direction of rotation (N·m): the soil's moment.
    drive_torque_nm: f64,
    /// Horizontal force on the rim alone (N).
    rim_fx_n: f64,
}

/// The wheel's pose and speeds at the start of a step: what the soil acted on.
struct Pose {
    /// Centre (m).
    c: P2,
    /// Velocity (m/s).
    v: P2,
    /// Turn (rad, clockwise).
    theta: f64,
    /// Angular velocity this step (rad/s; 0 in the static phase).
    omega: f64,
}

/// Runs `scenario` on `settled` to its end, as [`super::run::run`] does without progress or
/// snapshots, and says how many of its disc-steps were integrated: the runner of the benchmarks
/// that set a bed's sleep rule ([`crate::dem::World::set_sleep`]; the bed's rule is the pass's).
pub fn run_counted(
    scenario: &Scenario,
    settled: &World,
) -> Result<(RunOutput, DiscSteps), RunError> {
    let mut pass = WheelPass::new(scenario, settled)?;
    while let Stepped::Running = pass.step()? {}
    let steps = pass.disc_steps();
    Ok((pass.finish()?, steps))
}

impl<'a> WheelPass<'a> {
    /// The wheel of `scenario` set on a copy of `settled` (a bed prepared for
    /// `scenario.bed_spec()`), with the pass's contact law, time step and Verlet skin.
    pub fn new(scenario: &'a Scenario, settled: &World) -> Result<WheelPass<'a>, RunError> {
        let shape = scenario.shape();
        let wp = &scenario.wheel;
        let mut world = settled.clone();
        world.set_contact(scenario.soil.contact)?;
        world
            .set_time_step_with_boundary(scenario.run.time_step_s, scenario.wheel_damping_ratio())
            .map_err(|e| e.at_field("run.time_step_s"))?;
        // the discs the lugs throw about would force a rebuild every few steps with the bed's skin
        world.set_skin_fraction(WHEEL_SKIN_FRACTION)?;
        let dt = scenario.run.time_step_s;
        let omega = wp.angular_velocity_deg_s.to_radians();
        let surface = Surface::of(&world);
        let mut start = place(scenario, &surface);
        let static_steps = (scenario.static_s() / dt).round() as u64;
        let drive_velocity_m_s = start.velocity_m_s;
        if static_steps > 0 {
            start.velocity_m_s = [0.0, 0.0];
        }
        let body = WheelBody::new(
            shape,
            scenario.soil.contact,
            wp.friction,
            start.centre_m,
            start.velocity_m_s,
            start.theta_rad,
            omega,
        )
        .with_damping_ratio(scenario.wheel_damping_ratio())
        .with_disc_radius_bound(world.discs().iter().map(|d| d.r).fold(0.0, f64::max));
        let initial = Snapshot {
            time_s: 0.0,
            discs: world.discs_by_id(),
            wheel_centre_m: start.centre_m,
            wheel_theta_rad: start.theta_rad,
        };
        let rebuilds0 = world.rebuilds();
        let r_max = world.discs().iter().map(|d| d.r).fold(0.0, f64::max);
        let hold = (wp.mode == Mode::Pull).then(|| HoldLimits::new(shape, r_max));
        Ok(WheelPass {
            scenario,
            body,
            records: Vec::new(),
            lug_force: vec![[0.0; 2]; shape.lug_count],
            steady: Steady::batched(dt, omega, shape.pitch_rad()),
            drive: Some(Steady::batched(dt, omega, shape.pitch_rad())),
            hold,
            dragged: None,
            series: Vec::new(),
            initial,
            dt,
            omega,
            steps: static_steps + (scenario.run.duration_s / dt).round() as u64,
            static_steps,
            static_end_s: static_steps as f64 * dt,
            static_vertical: (0.0, 0),
            static_end: None,
            drive_velocity_m_s,
            start_x_m: start.centre_m[0],
            bed_mean_surface_m: surface.bed_mean_m(),
            averaging_from_s: None,
            sample_every: ((scenario.run.sample_interval_s / dt).round() as u64).max(1),
            transient: scenario.transient_s(),
            reach_end: scenario.soil.width_m - shape.outer_radius_m() * 0.25,
            step: 0,
            centre_m: start.centre_m,
            velocity_m_s: start.velocity_m_s,
            theta_rad: start.theta_rad,
            slip: if static_steps > 0 {
                0.0
            } else {
                1.0 - start.velocity_m_s[0] / (omega * wp.rim_radius_m)
            },
            sinkage_m: surface.local_m(start.centre_m[0], SINKAGE_HALF_WIDTH_M)
                - (start.centre_m[1] - wp.rim_radius_m),
            surface,
            ended: None,
            t0: Instant::now(),
            rebuilds0,
            wall_stops0: world.wall_stops(),
            disc_steps0: world.disc_steps(),
            lowest_m: f64::INFINITY,
            world,
        })
    }

    /// Steps of the set duration.
    pub fn total_steps(&self) -> u64 {
        self.steps
    }

    /// One DEM step with the wheel as its boundary, the step's forces summed and accumulated, then
    /// the wheel moved by its dynamics (module docs). A pass that is over is not stepped again:
    /// it returns [`Stepped::Over`] at once.
    pub fn step(&mut self) -> Result<Stepped, RunError> {
        if let Some((by, _)) = self.ended {
            return Ok(Stepped::Over(by));
        }
        let step = self.step;
        let held = step < self.static_steps;
        // set down: the wheel does not turn in its static phase
        let omega = if held { 0.0 } else { self.omega };
        let (c, v, theta) = (self.centre_m, self.velocity_m_s, self.theta_rad);
        self.body.set_pose(c, v, theta, omega);
        self.world.step_with(&self.body, &mut self.records)?;
        self.step = step + 1;
        let soil = self.sum_records();
        let t = (step + 1) as f64 * self.dt;
        // driven time: t itself without a static phase (t − 0.0 is exact)
        let t_drive = t - self.static_end_s;
        let at = Pose { c, v, theta, omega };
        self.measure(step, held, &soil, &at, t, t_drive);
        let (c, v) = self.move_wheel(step, held, &soil, &at);
        if !(c[0].is_finite() && c[1].is_finite() && v[0].is_finite() && v[1].is_finite()) {
            return Err(RunError::WheelBlowUp { time_s: t });
        }
        self.check_end(held, c[0], t, t_drive)
    }

    /// The soil's force and moment on the wheel this step, its rim's horizontal share, and each
    /// lug's force into `lug_force`: the records summed in slot order (deterministic).
    fn sum_records(&mut self) -> SoilOnWheel {
        let (mut f, mut moment, mut rim_fx) = ([0.0f64; 2], 0.0, 0.0);
        self.lug_force.iter_mut().for_each(|l| *l = [0.0; 2]);
        for (_, r) in &self.records {
            f[0] += r.force_n[0];
            f[1] += r.force_n[1];
            moment += r.moment_nm;
            rim_fx += r.rim_force_n[0];
            for (lug, lf) in r.lugs {
                if lug != NO_LUG {
                    self.lug_force[lug as usize][0] += lf[0];
                    self.lug_force[lug as usize][1] += lf[1];
                }
            }
        }
        SoilOnWheel {
            force_n: f,
            // drive torque: the soil's moment on the wheel is counter-clockwise positive; the
            // motor supplies its opposite in the (clockwise) direction of rotation
            drive_torque_nm: moment,
            rim_fx_n: rim_fx,
        }
    }

    /// The step's readings at the pose `at` the soil acted on: slip and sinkage, the static
    /// phase's vertical reaction, the start of the averaging window, the window's and the drive's
    /// sums, and the time series.
    fn measure(
        &mut self,
        step: u64,
        held: bool,
        soil: &SoilOnWheel,
        at: &Pose,
        t: f64,
        t_drive: f64,
    ) {
        let sc = self.scenario;
        let shape = sc.shape();
        let (dt, r_rim) = (self.dt, sc.wheel.rim_radius_m);
        let (c, v, f) = (at.c, at.v, soil.force_n);
        let slip_now = if held {
            0.0
        } else {
            1.0 - v[0] / (at.omega * r_rim)
        };
        let sinkage_now = self.surface.local_m(c[0], SINKAGE_HALF_WIDTH_M) - (c[1] - r_rim);
        self.slip = slip_now;
        self.sinkage_m = sinkage_now;
        if held && 4 * (step + 1) > 3 * self.static_steps {
            self.static_vertical.0 += f[1];
            self.static_vertical.1 += 1;
        }
        if !held && self.averaging_from_s.is_none() {
            let over = match sc.run.transient_m {
                Some(d) => c[0] - self.start_x_m >= d,
                None => t_drive > self.transient,
            };
            if over {
                self.averaging_from_s = Some(t_drive - dt);
            }
        }
        if !held {
            self.lowest_m = self.lowest_m.min(c[1] - shape.outer_radius_m());
            let readings = StepReadings {
                net_traction_n: f[0],
                rim_traction_n: soil.rim_fx_n,
                vertical_n: f[1],
                drive_torque_nm: soil.drive_torque_nm,
                slip: slip_now,
                sinkage_m: sinkage_now,
                sinkage_bed_mean_m: self.bed_mean_surface_m - (c[1] - r_rim),
                speed_m_s: v[0],
            };
            if self.averaging_from_s.is_some() {
                self.steady
                    .add_step(shape, at.theta, &self.lug_force, &readings);
            }
            if let Some(drive) = &mut self.drive {
                drive.add_step(shape, at.theta, &self.lug_force, &readings);
                // the window alone will do once it holds a lug passage
                if self.steady.lug_passages(dt, self.omega, shape.pitch_rad()) >= 1.0 {
                    self.drive = None;
                }
            }
        }
        if step.is_multiple_of(self.sample_every) || step + 1 == self.steps {
            self.series.push(Sample {
                time_s: t,
                x_m: c[0],
                y_m: c[1],
                speed_m_s: v[0],
                slip: slip_now,
                sinkage_m: sinkage_now,
                net_traction_n: f[0],
                vertical_n: f[1],
                drive_torque_nm: soil.drive_torque_nm,
            });
        }
    }

    /// Newton's law for the wheel under the soil's force, its load and its pull (semi-implicit
    /// Euler): the centre and velocity after the step, the turn advanced; at the end of the static
    /// phase its sinkage and reaction are kept and the drive starts. Returns the new centre and
    /// velocity (also stored).
    fn move_wheel(&mut self, step: u64, held: bool, soil: &SoilOnWheel, at: &Pose) -> (P2, P2) {
        let wp = &self.scenario.wheel;
        let (dt, r_rim, f) = (self.dt, wp.rim_radius_m, soil.force_n);
        let (mut c, mut v) = (at.c, at.v);
        let ax = (f[0] - wp.pull_n) / wp.mass_kg;
        let ay = (f[1] - wp.vertical_load_n) / wp.mass_kg;
        if wp.mode == Mode::Pull && !held {
            v[0] += dt * ax;
        }
        v[1] += dt * ay;
        c[0] += dt * v[0];
        c[1] += dt * v[1];
        if !held {
            self.theta_rad = at.theta + dt * at.omega;
        }
        if held && step + 1 == self.static_steps {
            let (sum, n) = self.static_vertical;
            self.static_end = Some(StaticEnd {
                sinkage_m: self.surface.local_m(c[0], SINKAGE_HALF_WIDTH_M) - (c[1] - r_rim),
                vertical_reaction_n: sum / n.max(1) as f64,
            });
            // the drive starts: in mode `slip` at the prescribed travel speed
            v[0] = self.drive_velocity_m_s[0];
        }
        self.centre_m = c;
        self.velocity_m_s = v;
        (c, v)
    }

    /// Whether the pass ends after this step, with the wheel's centre at `x_m`: dragged back (pull
    /// not held), at an end of the bin (an error when too early for a steady part), or at its
    /// duration.
    fn check_end(
        &mut self,
        held: bool,
        x_m: f64,
        t: f64,
        t_drive: f64,
    ) -> Result<Stepped, RunError> {
        let sc = self.scenario;
        if let Some(drag) = self
            .hold
            .filter(|_| !held)
            .and_then(|h| h.check(self.start_x_m, x_m))
        {
            self.dragged = Some(drag);
            self.ended = Some((EndedBy::DraggedBack, t));
            return Ok(Stepped::Over(EndedBy::DraggedBack));
        }
        if x_m > self.reach_end || x_m < 0.0 {
            let too_early = match (sc.run.transient_m, self.averaging_from_s) {
                (_, None) => true,
                (None, Some(_)) => {
                    let transient = self.transient;
                    t_drive <= transient + sc.run.duration_s.min(transient) * 0.5
                }
                (Some(_), Some(from)) => t_drive - from <= sc.run.duration_s.min(from) * 0.5,
            };
            if too_early || x_m < 0.0 {
                return Err(RunError::EndOfBin {
                    time_s: t,
                    x_m,
                    rear: x_m < 0.0,
                });
            }
            self.ended = Some((EndedBy::EndOfBin, t));
            return Ok(Stepped::Over(EndedBy::EndOfBin));
        }
        if self.step >= self.steps {
            self.ended = Some((EndedBy::Duration, self.step as f64 * self.dt));
            return Ok(Stepped::Over(EndedBy::Duration));
        }
        Ok(Stepped::Running)
    }

    /// Disc-steps integrated against those run in this pass ([`crate::dem::sleep`]: all of them
    /// on an awake bed).
    pub fn disc_steps(&self) -> DiscSteps {
        let (now, at) = (self.world.disc_steps(), self.disc_steps0);
        DiscSteps {
            integrated: now.integrated - at.integrated,
            total: now.total - at.total,
        }
    }

    /// The wheel now.
    pub fn state(&self) -> PassState {
        PassState {
            time_s: self.step as f64 * self.dt,
            step: self.step,
            fraction_done: (self.step as f64 / self.steps.max(1) as f64).min(1.0),
            centre_m: self.centre_m,
            velocity_m_s: self.velocity_m_s,
            theta_rad: self.theta_rad,
            slip: self.slip,
            sinkage_m: self.sinkage_m,
            static_phase: self.step < self.static_steps,
            averaging: self.averaging_from_s.is_some(),
        }
    }

    /// The discs now, in storage order.
    pub fn discs(&self) -> &[Disc] {
        self.world.discs()
    }

    /// The bed and the wheel now, discs ordered by id: a snapshot for VTK output.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            time_s: self.step as f64 * self.dt,
            discs: self.world.discs_by_id(),
            wheel_centre_m: self.centre_m,
            wheel_theta_rad: self.theta_rad,
        }
    }

    /// The bed before the pass.
    pub fn initial(&self) -> &Snapshot {
        &self.initial
    }

    /// The summary of the steps run (the means over the steady part, or over the whole drive
    /// for a wheel dragged back before the window held a lug passage), with the bed before and
    /// after; `snapshots` is left empty for the caller to fill. A figure that is not finite is an
    /// error naming it ([`RunError::NotFinite`]).
    pub fn finish(self) -> Result<RunOutput, RunError> {
        let wall_s = self.t0.elapsed().as_secs_f64();
        let sc = self.scenario;
        let wp = &sc.wheel;
        let shape = sc.shape();
        let (ended_by, ended_at) = self
            .ended
            .unwrap_or((EndedBy::Duration, self.step as f64 * self.dt));
        let dragged = self.dragged;
        let window = match (&self.drive, dragged) {
            (Some(drive), Some(_)) => drive,
            _ => &self.steady,
        };
        let pull = match wp.mode {
            Mode::Pull => Some(wp.pull_n),
            Mode::Slip => None,
        };
        // a smooth wheel (no lugs) has no lug thrust by construction: its F/T is 0, not an
        // undefined figure, and with no lug passage in the window the lug figures are left out of
        // `meaningful_figures`, while its slip, sinkage, pull and torque are the result
        let m = window
            .means(pull, self.omega, dragged.is_some() || shape.lug_count == 0)
            .map_err(|e| RunError::NotFinite {
                figure: e.figure,
                reason: e.reason,
            })?;
        let n = window.steps.max(1) as f64;
        let steady_s = n * self.dt;
        let lug_passages = steady_s * self.omega / shape.pitch_rad();
        let static_sinkage_m = self.static_end.map(|s| s.sinkage_m);
        let static_vertical_reaction_n = self.static_end.map(|s| s.vertical_reaction_n);
        for (figure, v) in [
            ("static_sinkage_m", static_sinkage_m),
            ("static_vertical_reaction_n", static_vertical_reaction_n),
        ] {
            if v.is_some_and(|v| !v.is_finite()) {
                return Err(RunError::NotFinite {
                    figure,
                    reason: "a non-finite force or motion entered the static phase's sums".into(),
                });
            }
        }
        let lug_forces = window.distribution();
        check_series_and_bands(&self.series, &lug_forces)?;
        let meaningful_figures = m.meaningful_figures(
            window.lug_passages(self.dt, self.omega, shape.pitch_rad()),
            self.static_end.is_some(),
        );
        let last = Snapshot {
            time_s: ended_at,
            discs: self.world.discs_by_id(),
            wheel_centre_m: self.centre_m,
            wheel_theta_rad: self.theta_rad,
        };
        let result = RunResult {
            schema: SCHEMA.into(),
            inputs: sc.clone(),
            slip: m.slip,
            slip_std: m.slip_std,
            sinkage_m: m.sinkage_m,
            sinkage_std_m: m.sinkage_std_m,
            sinkage_bed_mean_m: Some(m.sinkage_bed_mean_m),
            static_sinkage_m,
            static_vertical_reaction_n,
            lug: LugShare {
                thrust_n: m.thrust_n,
                rolling_resistance_n: m.rolling_resistance_n,
                tractive_force_n: m.tractive_force_n,
                tractive_efficiency: m.tractive_efficiency,
            },
            wheel: WheelSummary {
                net_traction_n: m.net_traction_n,
                rim_traction_n: m.rim_traction_n,
                lugs_plus_rim_n: m.tractive_force_n + m.rim_traction_n,
                pull_n: m.pull_n,
                vertical_reaction_n: m.vertical_reaction_n,
                drive_torque_nm: m.drive_torque_nm,
                speed_m_s: m.speed_m_s,
                power_efficiency: m.power_efficiency,
            },
            steady_window_s: [ended_at - steady_s, ended_at],
            ended_by,
            pull_held: dragged.is_none(),
            stopped_reason: dragged.map(|d| d.reason(wp.pull_n)),
            dragged_back_m: dragged.map(|d| d.back_m()),
            meaningful_figures,
            unsound: soundness::judge(
                self.lowest_m,
                sc.soil.radii_m.iter().copied().fold(0.0, f64::max),
                self.world.wall_stops() - self.wall_stops0,
            ),
            lug_passages,
            uncertainty: window.batches.as_ref().map(|b| b.uncertainty()),
            lug_forces,
            time_series: self.series,
            performance: Performance {
                particles: self.world.discs().len(),
                steps: self.step,
                wall_s,
                rebuilds: self.world.rebuilds() - self.rebuilds0,
                wall_stops: self.world.wall_stops() - self.wall_stops0,
            },
        };
        Ok(RunOutput {
            result,
            initial: self.initial,
            last,
            snapshots: Vec::new(),
            shape: shape.clone(),
        })
    }
}

/// The time series and the lug force bands, checked finite: defence in depth behind the blow-up
/// checks, so that a result never holds a NaN.
fn check_series_and_bands(series: &[Sample], bands: &[LugForceBin]) -> Result<(), RunError> {
    let bad_sample = series.iter().position(|s| {
        [
            s.time_s,
            s.x_m,
            s.y_m,
            s.speed_m_s,
            s.slip,
            s.sinkage_m,
            s.net_traction_n,
            s.vertical_n,
            s.drive_torque_nm,
        ]
        .iter()
        .any(|v| !v.is_finite())
    });
    let bad_bin = bands.iter().position(|b| {
        [
            b.radial_n,
            b.tangential_n,
            b.horizontal_n,
            b.vertical_n,
            b.thrust_n,
            b.rolling_resistance_n,
        ]
        .iter()
        .any(|v| !v.is_finite())
    });
    if let Some(i) = bad_sample {
        return Err(RunError::NotFinite {
            figure: "time_series",
            reason: format!("sample {i} holds a non-finite force or motion"),
        });
    }
    if let Some(i) = bad_bin {
        return Err(RunError::NotFinite {
            figure: "lug_forces",
            reason: format!(
                "the band at {} ° holds a non-finite force",
                bands[i].angle_deg
            ),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::sync::OnceLock;

    use super::*;
    use crate::wheel::hold::HoldLimits;
    use crate::wheel::run::run;
    use crate::wheel::spec::parse;

    /// The quick-preliminary bed, settled once for these tests (8 N load, the seed's soil).
    fn quick_preliminary_bed() -> &'static World {
        static BED: OnceLock<World> = OnceLock::new();
        BED.get_or_init(|| {
            let sc = parse(r#"{"preset": "quick-preliminary"}"#).unwrap();
            sc.bed_spec().prepare().unwrap().0
        })
    }

    fn quick_preliminary(spec_wheel: &str, run_json: &str) -> Result<RunOutput, RunError> {
        let sc = parse(&format!(
            r#"{{"preset": "quick-preliminary", "wheel": {spec_wheel}, "run": {run_json}}}"#
        ))
        .unwrap();
        run(&sc, quick_preliminary_bed(), &mut |_| true)
    }

    /// Every number of the result, by path, as JSON writes them (a NaN would be a null).
    fn non_finite_figures(r: &RunResult) -> Vec<String> {
        fn walk(path: &str, v: &serde_json::Value, out: &mut Vec<String>) {
            match v {
                serde_json::Value::Null => out.push(path.to_string()),
                serde_json::Value::Object(m) => {
                    for (k, v) in m {
                        walk(&format!("{path}.{k}"), v, out);
                    }
                }
                serde_json::Value::Array(a) => {
                    for (i, v) in a.iter().enumerate() {
                        walk(&format!("{path}[{i}]"), v, out);
                    }
                }
                _ => {}
            }
        }
        let mut out = Vec::new();
        let mut v = serde_json::to_value(r).unwrap();
        // the scenario's optional keys are absent, not null; only the figures matter here
        v.as_object_mut().unwrap().remove("inputs");
        walk("", &v, &mut out);
        out
    }

    #[test]
    fn a_wheel_that_cannot_hold_12_n_on_the_quick_preliminary_bed_is_stopped_dragged_back_before_the_wall(
    ) {
        // issue 11: this pass used to end "disc 1419 left the bin" at the left wall
        let out = quick_preliminary(r#"{"pull_n": 12}"#, "{}").expect("a result, not an error");
        let r = &out.result;
        assert!(!r.pull_held);
        assert_eq!(r.ended_by, EndedBy::DraggedBack);
        assert!(r.slip > 1.0, "dragged back: slip {} > 1", r.slip);
        let lim = HoldLimits::new(out_shape(&out), 0.0025);
        let back = r.dragged_back_m.unwrap();
        // stopped at the wall line, within the step's travel (< 0.1 mm at 0.6 m/s and 1e-4 s)
        assert!(
            (back - (0.12 - lim.wall_line_m)).abs() < 1e-4,
            "dragged back {back} m, the line is {} m from the wall",
            lim.wall_line_m
        );
        assert!(out.last.wheel_centre_m[0] > lim.wall_line_m - 1e-4);
        assert!(r.stopped_reason.as_deref().unwrap().contains("12 N"));
        assert_eq!(
            r.performance.wall_stops, 0,
            "no disc needed the walls' stop"
        );
        assert!(
            r.performance.steps < 2_000,
            "stopped in the first 0.2 s: {} steps",
            r.performance.steps
        );
        // less than one lug passage: the lug's figures are flagged, the others are figures
        assert!(r.lug_passages < 1.0);
        let meaningful = r.meaningful_figures.as_ref().unwrap();
        assert!(meaningful.iter().any(|f| f == "slip"));
        assert!(!meaningful.iter().any(|f| f.starts_with("lug.")));
        assert_eq!(non_finite_figures(r), Vec::<String>::new());
        // slip over what was measured: 1 − Δx/(ω·R·Δt) over the drive
        let w = &r.inputs.wheel;
        let t = r.steady_window_s[1] - r.steady_window_s[0];
        let travel_slip = 1.0 + back / (w.angular_velocity_deg_s.to_radians() * w.rim_radius_m * t);
        assert!(
            (r.slip - travel_slip).abs() < 0.02,
            "mean slip {} against 1 − Δx/(ωRΔt) = {travel_slip}",
            r.slip
        );
    }

    /// The result without its wall time, and the final discs' bits: what must not depend on
    /// the pair kernel or the thread count.
    fn outcome(out: &RunOutput) -> (serde_json::Value, Vec<[u64; 8]>) {
        let mut v = serde_json::to_value(&out.result).unwrap();
        v["performance"].as_object_mut().unwrap().remove("wall_s");
        let discs = out
            .last
            .discs
            .iter()
            .map(|d| [d.x, d.y, d.vx, d.vy, d.w, d.r, d.inv_m, d.inv_i].map(f64::to_bits))
            .collect();
        (v, discs)
    }

    #[test]
    fn a_short_pass_is_bit_for_bit_the_same_with_the_scalar_and_vector_pair_kernels_and_on_1_and_2_threads(
    ) {
        // issue 14: the AVX2 pair kernel evaluates the same IEEE operations in the same order
        // (crate::dem::pair_kernel), and nothing is summed across threads
        let sc = parse(
            r#"{"preset": "quick-preliminary", "wheel": {"pull_n": 6}, "run": {"duration_s": 0.1}}"#,
        )
        .unwrap();
        let on = |threads: usize, scalar: bool| {
            let mut bed = quick_preliminary_bed().clone();
            bed.set_scalar_kernel(scalar);
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let out = pool.install(|| run(&sc, &bed, &mut |_| true)).unwrap();
            outcome(&out)
        };
        let reference = on(1, true);
        assert!(reference.0["performance"]["steps"].as_u64().unwrap() >= 1000);
        assert_eq!(on(1, false), reference, "vector kernel, 1 thread");
        assert_eq!(on(2, false), reference, "vector kernel, 2 threads");
    }

    fn out_shape(out: &RunOutput) -> &crate::wheel::geometry::WheelShape {
        &out.shape
    }

    #[test]
    fn a_smooth_wheel_in_slip_mode_gives_a_result_with_its_lug_figures_left_out() {
        // no lugs: no lug thrust, so F/T used to be refused as undefined
        let out = quick_preliminary(
            r#"{"lug_count": 0, "mode": "slip", "slip": 0.3}"#,
            r#"{"duration_s": 0.34}"#,
        )
        .expect("a result, not an error");
        let r = &out.result;
        assert_eq!((r.lug.thrust_n, r.lug.tractive_efficiency), (0.0, 0.0));
        assert!(
            (r.slip - 0.3).abs() < 0.01,
            "prescribed slip, got {}",
            r.slip
        );
        assert!(r.lug_passages < 1.0);
        let meaningful = r.meaningful_figures.as_ref().unwrap();
        assert!(!meaningful.iter().any(|f| f.starts_with("lug.")));
        assert!(
            meaningful.iter().any(|f| f == "wheel.pull_n"),
            "{meaningful:?}"
        );
        assert_eq!(non_finite_figures(r), Vec::<String>::new());
    }

    #[test]
    fn a_wheel_that_holds_6_n_on_the_quick_preliminary_bed_reports_pull_held() {
        let out = quick_preliminary(r#"{"pull_n": 6}"#, r#"{"duration_s": 0.3}"#).unwrap();
        let r = &out.result;
        assert!(r.pull_held);
        assert_eq!(r.ended_by, EndedBy::Duration);
        assert_eq!((r.stopped_reason.as_ref(), r.dragged_back_m), (None, None));
        assert!(r.slip < 1.0, "slip {}", r.slip);
        assert_eq!(non_finite_figures(r), Vec::<String>::new());
    }

    #[test]
    fn batch_standard_errors_on_the_quick_preliminary_bed_cover_every_figure_one_batch_a_whole_passage(
    ) {
        let sc = parse(
            r#"{"preset": "quick-preliminary", "wheel": {"pull_n": 6}, "run": {"duration_s": 2.0}}"#,
        )
        .unwrap();
        let mut pass = WheelPass::new(&sc, quick_preliminary_bed()).unwrap();
        while pass.step().unwrap() == Stepped::Running {}
        // the steps' scatter of the thrust, before `finish` consumes the sums
        let step_sd = pass.steady.thrust_step_std_n();
        let out = pass.finish().unwrap();
        let r = &out.result;
        assert!(r.pull_held);
        let u = r.uncertainty.as_ref().expect("every new result has it");
        assert_eq!(u.method, "batch means over lug passages");
        assert_eq!(
            u.batches,
            r.lug_passages.floor() as u64,
            "{}",
            r.lug_passages
        );
        assert!(u.batches >= 3, "{} passages", r.lug_passages);
        // a batch is one passage: the pitch (18°) over ω (80 °/s)
        assert!((u.batch_s - 18.0 / 80.0).abs() < 1e-12);
        let se = u.standard_error.expect("at least 2 batches");
        for (name, v) in [
            ("thrust_n", se.thrust_n),
            ("rolling_resistance_n", se.rolling_resistance_n),
            ("tractive_force_n", se.tractive_force_n),
            ("tractive_efficiency", se.tractive_efficiency),
            ("slip", se.slip),
            ("sinkage_m", se.sinkage_m),
            ("net_traction_n", se.net_traction_n),
        ] {
            assert!(v.is_finite() && v > 0.0, "SE of {name}: {v}");
        }
        // averaging over whole passages removes the lugs' in-passage swing: the mean's error is
        // below one step's scatter
        assert!(
            se.thrust_n < step_sd,
            "SE(T) {} N against the steps' sd {step_sd} N",
            se.thrust_n
        );
        assert!(u.lag1_autocorrelation.is_some());
        let s = &u.steadiness;
        assert!(s.slip_trend_per_s.is_some() && s.sinkage_trend_ci95_m_per_s.is_some());
        assert_eq!(s.steady, s.reason.is_none(), "{:?}", s.reason);
        assert_eq!(non_finite_figures(r), Vec::<String>::new());
    }
}
