//! Physical bounds of a run description: every field of a [`ScenarioSpec`] is refused outside the
//! range in which the model means something, naming its dotted path and the accepted range.
//! [`super::spec::Scenario::new`] applies them all (and so does every stored row read back); the
//! service adds its cost ceilings ([`super::cost`]), the one-passage measuring window
//! ([`MEASURING_PASSAGES`]) and the time-step check of [`time_step`] at submission.
//!
//! The bounds that are not plain ranges, with r̄ the mean and r_max the largest disc radius, φ =
//! 0.84 the packing a fill height assumes, N the lug count, R the rim radius and R_out the wheel's
//! outer radius:
//!
//! * In pull mode, 0 ≤ pull ≤ twice the vertical load ([`MAX_TRACTION_COEFFICIENT`]). A pull the
//!   wheel cannot hold is a result (it is dragged back, [`super::hold`]), so the bound only keeps
//!   out pulls whose verdict is foregone.
//! * ω ∈ [1, 360] °/s, and the lug tip no faster than v_max = ½·sqrt(kn/(π·ρ·t)) (the least
//!   kn/ρ of the bed): a disc of mass m = ρ·π·r²·t struck at v by a rigid face overlaps it by
//!   δ = v·sqrt(m/kn) before it rebounds, so v_max is the speed at which δ reaches half a radius,
//!   whatever the radius. The seed turns at 80 °/s (lug tip 0.32 m/s); its soils (kn/ρ = 0.25
//!   m³/s²) give v_max = 1.41 m/s, 350 °/s on its wheel. Below 1 °/s a lug passage lasts over
//!   18 s, beyond any run the service takes.
//! * A lug at least one mean disc diameter 2·r̄ high (above the rim) and wide (its extent along
//!   the rim): a smaller section cannot push a disc ahead of it, discs roll over or past it (a
//!   1 µm lug measured 106% F/T). A lug whose highest point is on or inside the rim is refused.
//! * A rim radius of at least 10·r_max: the seed's is 84 disc radii; below ten, the wheel is a
//!   grain among grains.
//! * Enough discs for a bed: the settled depth N_discs·π·r̄²/(W·φ) must reach the lug height plus
//!   two layers of the largest discs (4·r_max), so that a lug at zero sinkage still has soil under
//!   its tip (a smooth wheel: the two layers). One disc, or 60 on the quick bin, is no bed.
//! * The measuring window, duration − transient (with `run.transient_m`, the transient's shortest
//!   duration: the distance at the wheel's fastest travel, (1 − s)·ω·R in slip mode, ω·R in pull
//!   mode), must cover [`MIN_PASSAGES`] lug passages of 2π/N/ω each; a smooth wheel (N = 0, which
//!   runs: rim traction only) is measured by angle, a passage being the seed's 18° pitch. The
//!   service asks for a whole passage ([`MEASURING_PASSAGES`]): over one, the N lugs together
//!   sweep every angle of the lug-force distribution once.

use std::f64::consts::{PI, TAU};

use crate::dem::DemError;

use super::geometry::WheelShape;
use super::spec::{field, Mode, ScenarioSpec, SpecError, FILL_PACKING};

/// Slowest accepted wheel (°/s): a passage of the seed's 18° pitch takes 18 s.
pub const MIN_ANGULAR_VELOCITY_DEG_S: f64 = 1.0;
/// Fastest accepted wheel (°/s): one turn a second, 4.5 times the seed's 80 °/s.
pub const MAX_ANGULAR_VELOCITY_DEG_S: f64 = 360.0;
/// Largest overlap of a disc struck by the lug tip, as a fraction of its radius, that the tip
/// speed may cause (module docs).
pub const MAX_IMPACT_OVERLAP: f64 = 0.5;
/// Longest bin (m): the longest soil bins built are a few tens of metres long; the seed's is 1 m.
pub const MAX_WIDTH_M: f64 = 100.0;
/// Gravity (m/s²): from a small body's surface (Ceres, 0.28) to ten Earths.
pub const GRAVITY_M_S2: [f64; 2] = [0.1, 100.0];
/// Largest friction coefficient (disc–disc, disc–wall, wheel–soil); the seed's largest is 2.0.
pub const MAX_FRICTION: f64 = 10.0;
/// Smallest lug height and width, in mean disc diameters.
pub const MIN_LUG_DIAMETERS: f64 = 1.0;
/// Smallest rim radius, in largest disc radii.
pub const MIN_RIM_RADII: f64 = 10.0;
/// Layers of the largest discs the bed must have under a lug at zero sinkage.
pub const MIN_LAYERS_UNDER_LUG: f64 = 2.0;
/// The angle (°) that stands for a lug passage on a smooth wheel: the seed's pitch.
pub const SMOOTH_PASSAGE_DEG: f64 = 18.0;
/// Lug passages the measuring window must cover in any run. A quarter, not one: the golden
/// fixtures' seed-scale passes (0.1 s, 0.30 passages) are regression guards, not measurements,
/// and must stay valid; a quarter passage still refuses a window with no steady part at all
/// (`duration_s: 1e-9` finished "done" with a null slip).
pub const MIN_PASSAGES: f64 = 0.25;
/// Lug passages the measuring window must cover in a run of the service (a measurement).
pub const MEASURING_PASSAGES: f64 = 1.0;
/// Largest accepted vertical load and pull (N).
pub const MAX_FORCE_N: f64 = 10_000.0;
/// Largest pull over vertical load in pull mode. Soils give a driven wheel a net traction
/// coefficient of 0.3–0.8, so a pull above the load is one the wheel cannot hold — a result (the
/// wheel is dragged back and the pass stops, [`super::hold`]), which the issue's 12 N on the 8 N
/// quick-preliminary wheel must give; beyond twice the load that verdict is foregone.
pub const MAX_TRACTION_COEFFICIENT: f64 = 2.0;

/// Checks `v` is finite and in `[lo, hi]`, naming `path` and the range.
fn within(path: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<(), SpecError> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(field(
            path,
            format!("must be between {lo} and {hi}{unit}, got {v}"),
        ))
    }
}

/// Checks `v` is finite and in `(0, hi]`.
fn positive_up_to(path: &str, v: f64, hi: f64, unit: &str) -> Result<(), SpecError> {
    if v.is_finite() && v > 0.0 && v <= hi {
        Ok(())
    } else {
        Err(field(
            path,
            format!("must be > 0 and at most {hi}{unit}, got {v}"),
        ))
    }
}

/// Checks `v` is finite and > 0.
fn positive(path: &str, v: f64) -> Result<(), SpecError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(field(path, format!("must be a finite number > 0, got {v}")))
    }
}

/// The wheel's own fields.
pub(super) fn wheel(s: &ScenarioSpec) -> Result<(), SpecError> {
    let w = &s.wheel;
    positive_up_to("wheel.rim_radius_m", w.rim_radius_m, 1.0, " m")?;
    within("wheel.mass_kg", w.mass_kg, 0.01, 1000.0, " kg")?;
    within(
        "wheel.angular_velocity_deg_s",
        w.angular_velocity_deg_s,
        MIN_ANGULAR_VELOCITY_DEG_S,
        MAX_ANGULAR_VELOCITY_DEG_S,
        " °/s (the seed turns at 80 °/s)",
    )?;
    // a load of 0 leaves the wheel floating on the surface, and it slides back off the bin
    positive_up_to(
        "wheel.vertical_load_n",
        w.vertical_load_n,
        MAX_FORCE_N,
        " N",
    )?;
    match w.mode {
        // a negative pull pushes the wheel forward: it is then not driving but driven
        Mode::Pull => within(
            "wheel.pull_n",
            w.pull_n,
            0.0,
            MAX_FORCE_N,
            " N in pull mode",
        )?,
        Mode::Slip => within("wheel.pull_n", w.pull_n, -MAX_FORCE_N, MAX_FORCE_N, " N")?,
    }
    if w.mode == Mode::Pull && w.pull_n > MAX_TRACTION_COEFFICIENT * w.vertical_load_n {
        return Err(field(
            "wheel.pull_n",
            format!(
                "a pull of {} N on a vertical load of {} N asks for a net traction coefficient \
                 above {MAX_TRACTION_COEFFICIENT}; soils give a driven wheel 0.3–0.8, so it would \
                 only be dragged back: at most {} N",
                w.pull_n,
                w.vertical_load_n,
                MAX_TRACTION_COEFFICIENT * w.vertical_load_n
            ),
        ));
    }
    match w.mode {
        // 1 is a wheel spinning in place: no travel, no measurement; below 0 it is braked
        Mode::Slip if !(w.slip.is_finite() && (0.0..1.0).contains(&w.slip)) => {
            return Err(field(
                "wheel.slip",
                format!(
                    "a prescribed slip must be in [0, 1) (0: rolling without slip, towards 1: \
                     spinning in place), got {}",
                    w.slip
                ),
            ))
        }
        _ => within("wheel.slip", w.slip, -1.0, 1.0, "")?,
    }
    if !(w.friction.is_finite() && w.friction > 0.0 && w.friction <= MAX_FRICTION) {
        return Err(field(
            "wheel.friction",
            format!(
                "must be > 0 and at most {MAX_FRICTION} (a small coefficient such as 0.05 is \
                 accepted), got {}",
                w.friction
            ),
        ));
    }
    if w.lug_count > 360 {
        return Err(field("wheel.lug_count", "at most 360"));
    }
    if !(w.start_x_m.is_finite() && w.start_x_m > 0.0 && w.start_x_m < s.soil.width_m) {
        return Err(field("wheel.start_x_m", "must lie inside the bin"));
    }
    if let Some(z) = w.damping_ratio {
        crate::dem::params::damping_ratio("wheel.damping_ratio", z)
            .map_err(|e| field("wheel.damping_ratio", e.to_string()))?;
    }
    Ok(())
}

/// The run's fields that need no bed: duration, step, output intervals, transient, static phase.
pub(super) fn run(s: &ScenarioSpec) -> Result<(), SpecError> {
    let r = &s.run;
    positive_up_to("run.duration_s", r.duration_s, 60.0, " s")?;
    positive("run.time_step_s", r.time_step_s)?;
    positive("run.sample_interval_s", r.sample_interval_s)?;
    if r.sample_interval_s < r.time_step_s || r.duration_s / r.sample_interval_s > 100_000.0 {
        return Err(field(
            "run.sample_interval_s",
            "must be at least one time step, and give at most 100000 samples",
        ));
    }
    if !(r.snapshot_interval_s.is_finite() && r.snapshot_interval_s >= 0.0) {
        return Err(field("run.snapshot_interval_s", "must be ≥ 0"));
    }
    if r.snapshot_interval_s > 0.0 && r.duration_s / r.snapshot_interval_s > 1000.0 {
        return Err(field(
            "run.snapshot_interval_s",
            "would take more than 1000 snapshots",
        ));
    }
    if let Some(t) = r.transient_s {
        if !(t.is_finite() && t >= 0.0 && t < r.duration_s) {
            return Err(field(
                "run.transient_s",
                "must be ≥ 0 and shorter than the run",
            ));
        }
    }
    if let Some(d) = r.transient_m {
        if r.transient_s.is_some() {
            return Err(field(
                "run.transient_m",
                "give either `run.transient_s` (the transient as a time) or \
                 `run.transient_m` (as a travel distance), not both",
            ));
        }
        let room = s.soil.width_m - s.wheel.start_x_m;
        if !(d.is_finite() && d >= 0.0 && d < room) {
            return Err(field(
                "run.transient_m",
                format!("must be ≥ 0 m and shorter than the bin ahead of the wheel ({room} m)"),
            ));
        }
    }
    if let Some(st) = r.static_s {
        within("run.static_s", st, 0.0, 60.0, " s")?;
        let total = st + r.duration_s;
        if total / r.sample_interval_s > 100_000.0
            || (r.snapshot_interval_s > 0.0 && total / r.snapshot_interval_s > 1000.0)
        {
            return Err(field(
                "run.static_s",
                "with the drive, would give more than 100000 samples or 1000 snapshots",
            ));
        }
    }
    Ok(())
}

/// The soil's fields that the core leaves open: the bin's length, gravity, the frictions.
pub(super) fn soil(s: &ScenarioSpec) -> Result<(), SpecError> {
    let soil = &s.soil;
    positive_up_to(
        "soil.width_m",
        soil.width_m,
        MAX_WIDTH_M,
        " m (the seed's bin is 1 m long)",
    )?;
    // without gravity nothing holds the bed together or the wheel on it
    within(
        "soil.gravity_m_s2",
        soil.gravity_m_s2,
        GRAVITY_M_S2[0],
        GRAVITY_M_S2[1],
        " m/s² (Earth: 9.81)",
    )?;
    // frictionless grains are a fluid, and a frictionless floor lets the whole bed slide on it
    positive_up_to(
        "soil.contact.friction_disc",
        soil.contact.friction_disc,
        MAX_FRICTION,
        "",
    )?;
    positive_up_to(
        "soil.contact.friction_wall",
        soil.contact.friction_wall,
        MAX_FRICTION,
        "",
    )?;
    if let Some(h) = soil.fill_height_m {
        positive("soil.fill_height_m", h)?;
    }
    Ok(())
}

/// The bounds that join the wheel and the bed (module docs): rim and lug against the discs, the
/// bed's depth against the lug, the lug tip's speed against the soil's stiffness.
pub(super) fn wheel_on_bed(s: &ScenarioSpec, shape: &WheelShape) -> Result<(), SpecError> {
    let soil = &s.soil;
    let r_max = soil.radii_m.iter().copied().fold(0.0, f64::max);
    let r_mean = soil.radii_m.iter().sum::<f64>() / soil.radii_m.len() as f64;
    let rim_min = MIN_RIM_RADII * r_max;
    if s.wheel.rim_radius_m < rim_min {
        return Err(field(
            "wheel.rim_radius_m",
            format!(
                "must be at least {MIN_RIM_RADII} radii of the largest disc ({rim_min} m), got {}",
                s.wheel.rim_radius_m
            ),
        ));
    }
    let lug_height = if shape.lug_count > 0 {
        lug_size(shape, r_mean)?
    } else {
        0.0
    };
    bed_depth(s, lug_height, r_max)?;
    tip_speed(s, shape)
}

/// Refuses a lug lower or narrower than [`MIN_LUG_DIAMETERS`] mean disc diameters, or inside the
/// rim; gives its height above the rim (m).
fn lug_size(shape: &WheelShape, r_mean: f64) -> Result<f64, SpecError> {
    let v = shape.lug.vertices_m();
    let top = v.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max);
    if top <= 0.0 {
        return Err(field(
            "lug.vertices_m",
            format!(
                "the lug lies wholly inside the rim (its highest point is at y = {top} m): a lug \
                 must stand out of the rim (y > 0)"
            ),
        ));
    }
    let (x0, x1) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p[0]), b.max(p[0]))
        });
    let least = MIN_LUG_DIAMETERS * 2.0 * r_mean;
    for (what, size) in [("high", top), ("wide", x1 - x0)] {
        if size < least {
            return Err(field(
                "lug.vertices_m",
                format!(
                    "the lug is {size} m {what}; it must be at least one mean disc diameter \
                     ({least} m for radii {r_mean} m on average) {what}, or it cannot push a \
                     disc ahead of it"
                ),
            ));
        }
    }
    Ok(top)
}

/// Refuses a bed shallower than the lug height plus [`MIN_LAYERS_UNDER_LUG`] layers of the
/// largest discs, naming the field that sets the disc count.
fn bed_depth(s: &ScenarioSpec, lug_height_m: f64, r_max: f64) -> Result<(), SpecError> {
    let soil = &s.soil;
    let mean_area =
        soil.radii_m.iter().map(|r| PI * r * r).sum::<f64>() / soil.radii_m.len() as f64;
    let need_m = lug_height_m + MIN_LAYERS_UNDER_LUG * 2.0 * r_max;
    let why = if lug_height_m > 0.0 {
        format!(
            "the lug's {lug_height_m} m plus {MIN_LAYERS_UNDER_LUG} layers of the largest discs"
        )
    } else {
        format!("{MIN_LAYERS_UNDER_LUG} layers of the largest discs under the smooth rim")
    };
    let discs_needed = (need_m * soil.width_m * FILL_PACKING / mean_area).ceil();
    match soil.fill_height_m {
        Some(h) if h < need_m => Err(field(
            "soil.fill_height_m",
            format!("a bed must be at least {need_m} m deep ({why}), got {h} m"),
        )),
        Some(_) => Ok(()),
        None => {
            let depth = soil.disc_count as f64 * mean_area / (soil.width_m * FILL_PACKING);
            if depth < need_m {
                return Err(field(
                    "soil.disc_count",
                    format!(
                        "{} discs fill the {} m bin to about {depth:.4} m; a bed must be at least \
                         {need_m} m deep ({why}): at least {discs_needed} discs for this bin, or a \
                         shorter `soil.width_m`",
                        soil.disc_count, soil.width_m
                    ),
                ));
            }
            Ok(())
        }
    }
}

/// The least kn/ρ of the bed (m³/s²), over its depth.
fn least_stiffness_over_density(s: &ScenarioSpec) -> f64 {
    (0..=20)
        .map(|i| {
            let z = i as f64 / 20.0;
            s.soil.kn_n_m.at(z) / s.soil.density_kg_m3.at(z)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Refuses a lug tip faster than the impact speed at which a struck disc overlaps it by
/// [`MAX_IMPACT_OVERLAP`] of its radius (module docs).
fn tip_speed(s: &ScenarioSpec, shape: &WheelShape) -> Result<(), SpecError> {
    let v_max =
        MAX_IMPACT_OVERLAP * (least_stiffness_over_density(s) / (PI * s.soil.thickness_m)).sqrt();
    let r_out = if shape.lug_count > 0 {
        shape.outer_radius_m()
    } else {
        shape.rim_radius_m
    };
    let omega = s.wheel.angular_velocity_deg_s.to_radians();
    if omega * r_out > v_max {
        return Err(field(
            "wheel.angular_velocity_deg_s",
            format!(
                "the wheel's outermost point would move at {:.3} m/s; on this soil a disc struck \
                 faster than {v_max:.3} m/s overlaps the lug by more than half its radius: at most \
                 {:.1} °/s with an outer radius of {r_out} m",
                omega * r_out,
                (v_max / r_out).to_degrees()
            ),
        ));
    }
    Ok(())
}

/// The measuring window of a run and the length of a lug passage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Duration less the transient (s); with `run.transient_m`, less its shortest duration.
    pub window_s: f64,
    /// One lug passage 2π/N/ω, or [`SMOOTH_PASSAGE_DEG`]/ω on a smooth wheel (s).
    pub passage_s: f64,
    /// The transient counted (s).
    pub transient_s: f64,
}

impl Window {
    /// Lug passages in the window.
    pub fn passages(&self) -> f64 {
        self.window_s / self.passage_s
    }
}

/// The measuring window of `s` (module docs).
pub fn window(s: &ScenarioSpec) -> Window {
    let omega = s.wheel.angular_velocity_deg_s.to_radians();
    let transient_s = match s.run.transient_m {
        Some(d) => {
            let slip = if s.wheel.mode == Mode::Slip {
                s.wheel.slip
            } else {
                0.0
            };
            d / ((1.0 - slip) * omega * s.wheel.rim_radius_m)
        }
        None => s.transient_s(),
    };
    let passage_rad = match s.wheel.lug_count {
        0 => SMOOTH_PASSAGE_DEG.to_radians(),
        n => TAU / n as f64,
    };
    Window {
        window_s: s.run.duration_s - transient_s,
        passage_s: passage_rad / omega,
        transient_s,
    }
}

/// Refuses a run whose measuring window covers fewer than `passages` lug passages, naming
/// `run.duration_s` and the shortest duration that would do.
pub fn require_passages(s: &ScenarioSpec, passages: f64) -> Result<(), SpecError> {
    let w = window(s);
    if w.passages() >= passages {
        return Ok(());
    }
    let need_window = passages * w.passage_s;
    let need_duration = match (s.run.transient_s, s.run.transient_m) {
        (None, None) => 1.5 * need_window,
        _ => w.transient_s + need_window,
    };
    let passage = match s.wheel.lug_count {
        0 => format!(
            "{SMOOTH_PASSAGE_DEG}° of rotation on a smooth wheel, {:.4} s",
            w.passage_s
        ),
        n => format!("{:.4} s with {n} lugs", w.passage_s),
    };
    Err(field(
        "run.duration_s",
        format!(
            "the measuring window ({} s less a transient of {:.4} s) covers {:.3} lug passages \
             ({passage} at {} °/s); at least {passages} needed: `run.duration_s` ≥ {:.4} s",
            s.run.duration_s,
            w.transient_s,
            w.passages(),
            s.wheel.angular_velocity_deg_s,
            need_duration
        ),
    ))
}

/// The field of the scenario that a bed-spec error of the core names (`bin.width_m` is
/// `soil.width_m`, `time_step_s` is `run.time_step_s`, the rest sits under `soil.`).
pub(super) fn soil_error(e: DemError) -> SpecError {
    let path = |f: &str| match f {
        "bin.width_m" | "world.bin.width_m" => "soil.width_m".to_string(),
        "bin.height_m" | "world.bin.height_m" => "soil.bin_height_m".to_string(),
        "time_step_s" => "run.time_step_s".to_string(),
        f => format!("soil.{f}"),
    };
    match e {
        DemError::InvalidParameter { field: f, reason } => field(&path(&f), reason),
        e @ DemError::TimeStepTooLarge { .. } => {
            field("run.time_step_s", e.at_field("run.time_step_s").to_string())
        }
        other => field("soil", other.to_string()),
    }
}

/// Refuses a time step above the stability bound of the bed's loose fill with the wheel's
/// damping ratio in force, as `run.time_step_s` with the largest step accepted
/// ([`crate::dem::BedSpec::check_time_step`]). Not part of [`super::spec::Scenario::new`]: it
/// fills the bed (disc_count discs), which reading a stored row back should not cost; the service
/// calls it once its disc ceiling has been checked.
pub fn time_step(s: &ScenarioSpec) -> Result<(), SpecError> {
    s.bed_spec()
        .check_time_step(s.wheel_damping_ratio())
        .map_err(soil_error)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wheel::spec::{parse, preset};

    #[test]
    fn every_preset_and_the_golden_passes_are_within_bounds() {
        for name in crate::dem::presets::NAMES {
            let s = preset(name).unwrap();
            time_step(&s).unwrap();
            require_passages(&s, MEASURING_PASSAGES).unwrap();
            // the golden fixtures' passes: 0.3 s on the quick bins, 0.1 s on the seed's
            let d = if name.starts_with("quick-") { 0.3 } else { 0.1 };
            parse(&format!(
                r#"{{"preset": "{name}", "run": {{"duration_s": {d}}}}}"#
            ))
            .unwrap_or_else(|e| panic!("{name} at {d} s: {e}"));
        }
    }

    /// Each row: a spec (on quick-standard unless it names a preset), the field its refusal must
    /// name, and a word of the message.
    #[test]
    fn each_absurd_value_is_refused_by_its_field_with_the_accepted_range() {
        let rows: &[(&str, &str, &str)] = &[
            (r#"{"soil": {"width_m": 1e7}}"#, "soil.width_m", "100"),
            (r#"{"soil": {"width_m": 1e6}}"#, "soil.width_m", "100"),
            (
                r#"{"wheel": {"angular_velocity_deg_s": 1e-9}}"#,
                "wheel.angular_velocity_deg_s",
                "between 1 and 360",
            ),
            (
                r#"{"wheel": {"angular_velocity_deg_s": 1000}}"#,
                "wheel.angular_velocity_deg_s",
                "between 1 and 360",
            ),
            // a soft, heavy soil: the tip at 80 °/s (0.32 m/s) overlaps its discs by a radius
            (
                r#"{"soil": {"kn_n_m": {"uniform": {"value": 300}}}}"#,
                "wheel.angular_velocity_deg_s",
                "overlaps",
            ),
            (
                r#"{"lug": {"name": "micro", "vertices_m": [[-5e-7, 0], [5e-7, 0], [5e-7, 1e-6], [-5e-7, 1e-6]]}}"#,
                "lug.vertices_m",
                "mean disc diameter",
            ),
            (
                r#"{"lug": {"name": "blade", "vertices_m": [[-1e-4, 0], [1e-4, 0], [1e-4, 0.02], [-1e-4, 0.02]]}}"#,
                "lug.vertices_m",
                "wide",
            ),
            (
                r#"{"lug": {"name": "sunk", "vertices_m": [[-0.005, -0.02], [0.005, -0.02], [0.005, 0], [-0.005, 0]]}}"#,
                "lug.vertices_m",
                "inside the rim",
            ),
            (
                r#"{"wheel": {"rim_radius_m": 0.01, "lug_count": 0}}"#,
                "wheel.rim_radius_m",
                "largest disc",
            ),
            (
                r#"{"soil": {"gravity_m_s2": 0}}"#,
                "soil.gravity_m_s2",
                "between 0.1 and 100",
            ),
            (
                r#"{"wheel": {"vertical_load_n": 0}}"#,
                "wheel.vertical_load_n",
                "> 0",
            ),
            (r#"{"wheel": {"pull_n": -3}}"#, "wheel.pull_n", "pull mode"),
            (
                r#"{"wheel": {"pull_n": 100}}"#,
                "wheel.pull_n",
                "traction coefficient",
            ),
            (r#"{"wheel": {"slip": -1}}"#, "wheel.slip", "[0, 1)"),
            (r#"{"wheel": {"slip": 1}}"#, "wheel.slip", "[0, 1)"),
            (r#"{"wheel": {"friction": 0}}"#, "wheel.friction", "0.05"),
            (
                r#"{"soil": {"contact": {"friction_disc": 0}}}"#,
                "soil.contact.friction_disc",
                "> 0",
            ),
            (
                r#"{"soil": {"contact": {"friction_wall": 0}}}"#,
                "soil.contact.friction_wall",
                "> 0",
            ),
            (
                r#"{"soil": {"disc_count": 1}}"#,
                "soil.disc_count",
                "at least",
            ),
            (
                r#"{"soil": {"disc_count": 60}}"#,
                "soil.disc_count",
                "at least",
            ),
            (
                r#"{"soil": {"fill_height_m": 0.01}}"#,
                "soil.fill_height_m",
                "deep",
            ),
            (
                r#"{"run": {"duration_s": 1e-9}}"#,
                "run.duration_s",
                "lug passages",
            ),
            (
                r#"{"wheel": {"lug_count": 0}, "run": {"duration_s": 0.05}}"#,
                "run.duration_s",
                "smooth wheel",
            ),
        ];
        for (spec, path, word) in rows {
            let e = parse(spec).unwrap_err();
            assert_eq!(e.field().as_deref(), Some(*path), "{spec}: {e}");
            assert!(e.to_string().contains(word), "{spec}: `{word}` not in {e}");
        }
    }

    #[test]
    fn small_but_positive_wheel_friction_and_a_smooth_wheel_stay_allowed() {
        let s = parse(r#"{"wheel": {"friction": 0.05}}"#).unwrap();
        assert_eq!(s.wheel.friction, 0.05);
        // a smooth wheel runs today (rim traction only): measured by angle, 18° at 80 °/s =
        // 0.225 s of window, so the default transient of a third needs 0.3375 s
        let s = parse(r#"{"wheel": {"lug_count": 0}, "run": {"duration_s": 0.34}}"#).unwrap();
        let w = window(&s);
        assert!((w.passage_s - 0.225).abs() < 1e-12, "{w:?}");
        require_passages(&s, MEASURING_PASSAGES).unwrap();
        let e = require_passages(
            &s.modified(|sp| sp.run.duration_s = 0.33).unwrap(),
            MEASURING_PASSAGES,
        )
        .unwrap_err();
        assert!(e.to_string().contains("≥ 0.3375 s"), "{e}");
    }

    #[test]
    fn a_lug_passage_is_the_pitch_over_omega_and_the_window_follows_the_transient() {
        // 20 lugs at 80 °/s: 18°/80 °/s = 0.225 s; 1.2 s less a third
        let s = preset("quick-standard").unwrap();
        let w = window(&s);
        assert!((w.passage_s - 0.225).abs() < 1e-12);
        assert!((w.window_s - 0.8).abs() < 1e-12);
        // by distance: 0.1 m at ω·R = 1.396 rad/s · 0.21 m in pull mode
        let s = parse(r#"{"run": {"transient_m": 0.1}}"#).unwrap();
        let t = 0.1 / (80f64.to_radians() * 0.21);
        assert!((window(&s).transient_s - t).abs() < 1e-12);
        // the service's floor: 0.3 s covers 0.889 passages, refused with the duration that would do
        let s = parse(r#"{"run": {"duration_s": 0.3}}"#).unwrap();
        let e = require_passages(&s, MEASURING_PASSAGES).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("run.duration_s"));
        assert!(e.to_string().contains("0.889"), "{e}");
        assert!(e.to_string().contains("≥ 0.3375 s"), "{e}");
        let s = parse(r#"{"run": {"duration_s": 0.5, "transient_s": 0.4}}"#).unwrap();
        let e = require_passages(&s, MEASURING_PASSAGES).unwrap_err();
        assert!(e.to_string().contains("≥ 0.6250 s"), "{e}");
    }

    #[test]
    fn the_time_step_is_refused_at_submission_as_run_time_step_s_with_the_largest_step() {
        let s = parse(r#"{"run": {"time_step_s": 1e-3}}"#).unwrap();
        let e = time_step(&s).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("run.time_step_s"));
        // quick-standard: 0.1 of 2·sqrt(m/k), ζ = 1
        let m = 50_000.0 * PI * 0.002f64.powi(2) * 0.01;
        let limit = 0.1 * 2.0 * (m / 12_500.0f64).sqrt();
        assert!(
            e.to_string().contains(&format!("at most {limit:e} s")),
            "{e}"
        );
        // the wheel's ζ counts too: ζ = 9 on the rim needs a step below 0.1/9 of the critical
        let s = parse(r#"{"wheel": {"damping_ratio": 9}}"#).unwrap();
        assert_eq!(
            time_step(&s).unwrap_err().field().as_deref(),
            Some("run.time_step_s")
        );
    }
}
