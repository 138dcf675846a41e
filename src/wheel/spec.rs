//! Run specs: a preset, overridden field by field from JSON.
//!
//! A spec names a preset and overrides any of its fields, e.g.
//! `{"preset": "quick-linear", "lug": "type-1", "wheel": {"pull_n": 7.4}}`. The preset is expanded to
//! a full [`Scenario`], the spec's objects are merged into it key by key (an enum such as a depth
//! profile is replaced whole when the spec names another variant), and the result is read back with
//! every unknown key refused by its dotted path (`wheel.pul_n`). `lug` is a built-in section's name
//! or `{"name": …, "vertices_m": [[x, y], …]}`.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use thiserror::Error;

use crate::dem::{presets, BedSpec, Bin, ContactParams, DepthProfile, SettleParams, WorldParams};

use super::bounds;
use super::geometry::WheelShape;
use super::lug::{LugError, LugShape};

/// How the wheel is driven.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// A horizontal pull force resists travel; the travel speed (and so the slip) is free.
    #[default]
    Pull,
    /// The travel speed is prescribed from the slip; the drawbar pull is measured.
    Slip,
}

/// The soil bin and its discs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoilSpec {
    /// Bin width (m).
    pub width_m: f64,
    /// Height of the bin walls (m); a disc above it has been thrown out.
    pub bin_height_m: f64,
    /// Disc thickness (m), the bin's depth.
    pub thickness_m: f64,
    /// Number of discs (ignored when `fill_height_m` is given).
    pub disc_count: usize,
    /// If given, the disc count that fills the bin to about this settled height (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fill_height_m: Option<f64>,
    /// Disc radii (m), in equal numbers.
    pub radii_m: Vec<f64>,
    /// Density by depth (kg/m³).
    pub density_kg_m3: DepthProfile,
    /// Compression stiffness by depth (N/m).
    pub kn_n_m: DepthProfile,
    /// Contact law and constants (disc–disc and bin walls).
    pub contact: ContactParams,
    /// Gravity (m/s²).
    pub gravity_m_s2: f64,
    /// Settling criterion.
    pub settle: SettleParams,
}

/// The wheel and how it is loaded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelParams {
    /// Rim radius (m); seed 0.21.
    pub rim_radius_m: f64,
    /// Mass (kg), for the wheel's inertia; seed 1.5.
    pub mass_kg: f64,
    /// Lugs on the rim; seed 20 (one every 18°).
    pub lug_count: usize,
    /// Prescribed angular velocity (°/s); seed 80.
    pub angular_velocity_deg_s: f64,
    /// Net vertical load on the wheel (N), its weight included (the test rig balances the rest
    /// with a counterweight); seed 8 N in the preliminary run.
    pub vertical_load_n: f64,
    /// Horizontal pull resisting travel (N), mode `pull`; seed 6 N in the preliminary run.
    pub pull_n: f64,
    /// `pull` (default) or `slip`.
    pub mode: Mode,
    /// Prescribed slip, mode `slip`.
    pub slip: f64,
    /// Wheel–soil friction coefficient; seed 1.8 (preliminary), 0.52 (calibration).
    pub friction: f64,
    /// Initial x of the wheel centre (m).
    pub start_x_m: f64,
    /// Damping ratio ζ of the disc–wheel contacts (rim and lugs), 0 ≤ ζ < 10; default the soil's
    /// `contact.damping_ratio`. Left out of the JSON when not given, so that a default scenario's
    /// JSON and hash do not change.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<f64>,
}

/// The run itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunParams {
    /// Simulated duration (s); seed 4.
    pub duration_s: f64,
    /// Time step (s); seed 1e-4.
    pub time_step_s: f64,
    /// Seed of the random bed fill.
    pub seed: u64,
    /// Start-up transient discarded from the averages (s), counted from the end of the static
    /// phase; default a third of the duration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transient_s: Option<f64>,
    /// Or the transient as the wheel's travel from where it was set down (m): averaging starts
    /// once the centre has travelled this far. Not with `transient_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transient_m: Option<f64>,
    /// Static phase of a testbed before the drive (s), default 0: the wheel is set down under its
    /// vertical load and neither turns nor travels (ω = 0, v_x = 0, v_y free); then it is driven
    /// for `duration_s`. The run lasts `static_s + duration_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub static_s: Option<f64>,
    /// Interval of the time series (s).
    pub sample_interval_s: f64,
    /// Interval of disc snapshots for VTK output (s); 0 = none.
    pub snapshot_interval_s: f64,
}

/// Where the lug section comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum LugSpec {
    /// A built-in section, `type-1` … `type-4`.
    Builtin(String),
    /// A polygon of the caller's.
    Polygon {
        /// Name for reports.
        name: String,
        /// Vertices in the lug frame (m).
        vertices_m: Vec<[f64; 2]>,
    },
}

/// A complete, explicit run description as data: every field public, not yet checked. It becomes
/// a [`Scenario`] through [`Scenario::new`], the one place where a run description is validated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Preset it was expanded from.
    pub preset: String,
    /// The lug section.
    pub lug: LugSpec,
    /// Soil bin.
    pub soil: SoilSpec,
    /// Wheel.
    pub wheel: WheelParams,
    /// Run.
    pub run: RunParams,
}

/// What is wrong with a spec.
#[derive(Debug, Error)]
pub enum SpecError {
    /// Not JSON, or not an object.
    #[error("the spec is not a JSON object: {0}")]
    NotAnObject(String),
    /// No such preset.
    #[error("unknown preset `{0}`; presets are: {list}", list = presets::NAMES.join(", "))]
    UnknownPreset(String),
    /// A key the scenario does not have, a wrong type, a bad value.
    #[error("`{path}`: {message}")]
    Field {
        /// Dotted path of the field.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The lug polygon is not usable.
    #[error("`lug`: {0}")]
    Lug(#[from] LugError),
}

impl SpecError {
    /// The dotted path of the offending field, if known.
    pub fn field(&self) -> Option<String> {
        match self {
            SpecError::Field { path, .. } => Some(path.clone()),
            SpecError::Lug(e) => Some(match e.vertex() {
                Some(v) => format!("lug.vertices_m[{v}]"),
                None => "lug.vertices_m".into(),
            }),
            SpecError::UnknownPreset(_) => Some("preset".into()),
            SpecError::NotAnObject(_) => None,
        }
    }
}

pub(super) fn field(path: &str, message: impl Into<String>) -> SpecError {
    SpecError::Field {
        path: path.into(),
        message: message.into(),
    }
}

/// The full scenario of preset `name`.
pub fn preset(name: &str) -> Result<Scenario, SpecError> {
    Scenario::new(preset_spec(name)?)
}

/// The full run description of preset `name`, as data: the preset's bed, and the wheel and run
/// of its kind — the seed's preliminary run ([`WheelParams::preliminary`]) for the
/// `*-preliminary` presets, its calibration wheel ([`WheelParams::default`]) for the others; the
/// seed's 4 s drive ([`RunParams::default`]) for the `seed-*` presets, 1.2 s ([`RunParams::quick`])
/// for the small `quick-*` beds.
fn preset_spec(name: &str) -> Result<ScenarioSpec, SpecError> {
    let bed = presets::bed(name).ok_or_else(|| SpecError::UnknownPreset(name.into()))?;
    let wheel = if name.ends_with("-preliminary") {
        WheelParams::preliminary()
    } else {
        WheelParams::default()
    };
    let run = if name.starts_with("quick-") {
        RunParams::quick()
    } else {
        RunParams::default()
    };
    Ok(ScenarioSpec {
        preset: name.into(),
        lug: LugSpec::Builtin("type-1".into()),
        soil: SoilSpec::from(&bed),
        wheel,
        run: RunParams {
            time_step_s: bed.world.time_step_s,
            seed: bed.seed,
            ..run
        },
    })
}

impl From<&BedSpec> for SoilSpec {
    /// The soil of a bed spec, its disc count as given (no `fill_height_m`).
    fn from(bed: &BedSpec) -> SoilSpec {
        SoilSpec {
            width_m: bed.world.bin.width_m,
            bin_height_m: bed.world.bin.height_m,
            thickness_m: bed.world.thickness_m,
            disc_count: bed.disc_count,
            fill_height_m: None,
            radii_m: bed.radii_m.clone(),
            density_kg_m3: bed.density_kg_m3,
            kn_n_m: bed.kn_n_m,
            contact: bed.world.contact,
            gravity_m_s2: bed.world.gravity_m_s2,
            settle: bed.settle,
        }
    }
}

impl Default for WheelParams {
    /// The seed's calibration wheel: rim 0.21 m, 1.5 kg, 20 lugs (one every 18°), 80 °/s, wheel–soil
    /// friction 0.52, set down 0.12 m from the left wall, in pull mode at 7.4 N (the seed's Fig. 11
    /// pull). The seed gives a vertical load (8 N) for its preliminary run only; its calibration
    /// pulls reach 23.3 N, which an 8 N wheel cannot develop, so 40 N keeps them below 60 % of the
    /// load. `slip` 0.2 is what slip mode uses when a spec switches to it without a slip.
    fn default() -> WheelParams {
        WheelParams {
            rim_radius_m: 0.21,
            mass_kg: 1.5,
            lug_count: 20,
            angular_velocity_deg_s: 80.0,
            vertical_load_n: 40.0,
            pull_n: 7.4,
            mode: Mode::Pull,
            slip: 0.2,
            friction: 0.52,
            start_x_m: 0.12,
            damping_ratio: None,
        }
    }
}

impl WheelParams {
    /// The seed's preliminary run: 8 N vertical load, 6 N pull, wheel–soil friction 1.8.
    pub fn preliminary() -> WheelParams {
        WheelParams {
            vertical_load_n: 8.0,
            pull_n: 6.0,
            friction: 1.8,
            ..WheelParams::default()
        }
    }
}

impl Default for RunParams {
    /// The seed's run: 4 s of drive at its 1e-4 s step, seed 0, the default transient (a third of
    /// the duration), no static phase, the time series every 5 ms, no disc snapshots.
    fn default() -> RunParams {
        RunParams {
            duration_s: 4.0,
            time_step_s: 1e-4,
            seed: 0,
            transient_s: None,
            transient_m: None,
            static_s: None,
            sample_interval_s: 0.005,
            snapshot_interval_s: 0.0,
        }
    }
}

impl RunParams {
    /// A short run for the small `quick-*` beds: 1.2 s of drive, otherwise the default.
    pub fn quick() -> RunParams {
        RunParams {
            duration_s: 1.2,
            ..RunParams::default()
        }
    }
}

/// Reads a spec: a preset (default `quick-standard`) with overrides.
pub fn parse(json: &str) -> Result<Scenario, SpecError> {
    let value: Value =
        serde_json::from_str(json).map_err(|e| SpecError::NotAnObject(e.to_string()))?;
    from_value(value)
}

/// As [`parse`], from a JSON value.
pub fn from_value(value: Value) -> Result<Scenario, SpecError> {
    let Value::Object(mut spec) = value else {
        return Err(SpecError::NotAnObject("expected an object".into()));
    };
    let rig = rig_layer(&mut spec)?;
    let name = match &rig {
        Some(r) => r["preset"].as_str().unwrap_or("quick-standard").to_string(),
        None => preset_name(&spec)?.unwrap_or("quick-standard").to_string(),
    };
    let spec = Value::Object(infer_mode(spec)?);
    let layers: Vec<&Value> = rig.iter().chain([&spec]).collect();
    Scenario::new(expand(&name, &layers)?)
}

/// Takes a spec's `rig` out and gives its slice scenario as a layer to go under the spec's other
/// keys ([`crate::rig::scenario_layer`]): a rig is one more form of a spec. Its refusals name
/// `rig.<field>`.
fn rig_layer(spec: &mut Map<String, Value>) -> Result<Option<Value>, SpecError> {
    let Some(rig) = spec.remove("rig") else {
        return Ok(None);
    };
    if spec.contains_key("preset") {
        return Err(field(
            "preset",
            "a rig gives its own soil: give `rig` or `preset`, not both",
        ));
    }
    crate::rig::scenario_layer(&rig).map(Some).map_err(|e| {
        let path = if e.path.is_empty() {
            "rig".to_string()
        } else {
            format!("rig.{}", e.path)
        };
        field(&path, e.message)
    })
}

/// The run description of the spec objects `layers`, each merged over the ones before it (so a
/// later layer's `preset` names the preset that is expanded under them all, default
/// `quick-standard`), read with every unknown key refused by its path but not yet checked: the
/// caller sets what it prescribes in typed fields (a diagnosis's operating point: its lug, load
/// and control) and checks the whole with [`Scenario::new`]. Unlike [`from_value`], the wheel's
/// mode is not inferred from a layer's `slip` or `pull_n`: the caller prescribes it.
pub fn layered(layers: &[&Value]) -> Result<ScenarioSpec, SpecError> {
    let mut name = "quick-standard".to_string();
    let mut read = Vec::with_capacity(layers.len());
    for layer in layers {
        let Value::Object(spec) = layer else {
            return Err(SpecError::NotAnObject("expected an object".into()));
        };
        let mut spec = spec.clone();
        if let Some(rig) = rig_layer(&mut spec)? {
            name = rig["preset"].as_str().unwrap_or("quick-standard").into();
            read.push(rig);
        }
        if let Some(n) = preset_name(&spec)? {
            name = n.into();
        }
        read.push(Value::Object(spec));
    }
    let read: Vec<&Value> = read.iter().collect();
    expand(&name, &read)
}

/// A lug section as a spec's `lug` gives it (a built-in's name or `{"name", "vertices_m"}`), with
/// the refusals a spec's `lug` gets; the polygon and the built-in's name are checked with the
/// scenario it goes into ([`Scenario::new`]).
pub fn lug_of(value: &Value) -> Result<LugSpec, SpecError> {
    #[derive(Deserialize)]
    struct Lug {
        lug: LugSpec,
    }
    check_lug(value)?;
    let read: Lug = crate::strict_json::from_value(serde_json::json!({ "lug": value }))
        .map_err(|e| field(e.path(), e.message()))?;
    Ok(read.lug)
}

/// The preset a spec names, if it names one.
fn preset_name(spec: &Map<String, Value>) -> Result<Option<&str>, SpecError> {
    match spec.get("preset") {
        None => Ok(None),
        Some(Value::String(s)) => Ok(Some(s)),
        Some(_) => Err(field("preset", "must be a preset name (a string)")),
    }
}

/// Preset `name` with `layers` merged over it in turn, read strictly.
fn expand(name: &str, layers: &[&Value]) -> Result<ScenarioSpec, SpecError> {
    let base = preset_spec(name)?;
    let mut merged = serde_json::to_value(&base).expect("scenario serialises");
    for layer in layers {
        merge(&mut merged, layer, "")?;
    }
    check_lug(&merged["lug"])?;
    crate::strict_json::from_value(merged).map_err(|e| field(e.path(), e.message()))
}

/// Reads the wheel's mode from what the spec gives: `wheel.slip` without `wheel.mode` means slip
/// mode (the slip is prescribed), `wheel.pull_n` without it pull mode; a spec that gives a slip
/// and a pull, or a mode and the other mode's quantity, is refused, since one of the two would be
/// silently ignored.
fn infer_mode(mut spec: Map<String, Value>) -> Result<Map<String, Value>, SpecError> {
    let Some(Value::Object(wheel)) = spec.get_mut("wheel") else {
        return Ok(spec);
    };
    let (has_slip, has_pull) = (wheel.contains_key("slip"), wheel.contains_key("pull_n"));
    match wheel.get("mode").and_then(Value::as_str) {
        None if has_slip && has_pull => Err(field(
            "wheel.slip",
            "give either `slip` (slip mode: the travel speed is prescribed) or `pull_n` (pull \
             mode: the pull is prescribed), not both",
        )),
        None if has_slip => {
            wheel.insert("mode".into(), Value::String("slip".into()));
            Ok(spec)
        }
        Some("pull") if has_slip => Err(field(
            "wheel.slip",
            "a prescribed slip needs `\"mode\": \"slip\"`; in pull mode the slip is the result",
        )),
        Some("slip") if has_pull => Err(field(
            "wheel.pull_n",
            "in slip mode the drawbar pull is the result; give `slip`, or `\"mode\": \"pull\"`",
        )),
        _ => Ok(spec),
    }
}

/// Checks the `lug` of a merged spec before it is read, so that a malformed lug is refused by its
/// own field with what would be accepted (serde's untagged enum would only say that no variant
/// matched).
fn check_lug(lug: &Value) -> Result<(), SpecError> {
    const ACCEPTED: &str = "a built-in section's name (type-1 … type-4) or \
                            {\"name\": \"…\", \"vertices_m\": [[x, y], …]}";
    match lug {
        Value::String(_) => Ok(()),
        Value::Object(o) => {
            if let Some(k) = o
                .keys()
                .find(|k| !matches!(k.as_str(), "name" | "vertices_m"))
            {
                return Err(field(
                    &format!("lug.{k}"),
                    format!("unknown key; a lug is {ACCEPTED}"),
                ));
            }
            match o.get("name") {
                Some(Value::String(n)) if !n.trim().is_empty() => {}
                Some(_) => return Err(field("lug.name", "must be a non-empty string")),
                None => {
                    return Err(field(
                        "lug.name",
                        "missing: a lug polygon needs a name for its reports",
                    ))
                }
            }
            if !o.contains_key("vertices_m") {
                return Err(field(
                    "lug.vertices_m",
                    "missing: the polygon's vertices in the lug frame, [[x, y], …] in m",
                ));
            }
            Ok(())
        }
        _ => Err(field("lug", format!("must be {ACCEPTED}"))),
    }
}

/// Merges `patch` into `base`: objects key by key, anything else replaced. A key that `base`
/// lacks is refused by its path, except inside a single-key object (an enum variant such as
/// `{"linear": {…}}`), which a patch naming another variant replaces whole.
fn merge(base: &mut Value, patch: &Value, path: &str) -> Result<(), SpecError> {
    match (base, patch) {
        (Value::Object(b), Value::Object(p)) => {
            let variant_swap =
                b.len() == 1 && p.len() == 1 && !b.contains_key(p.keys().next().expect("one key"));
            if variant_swap {
                *b = p.clone();
                return Ok(());
            }
            for (k, v) in p {
                let sub = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match b.get_mut(k) {
                    Some(existing) => merge(existing, v, &sub)?,
                    None if is_optional(&sub) => {
                        b.insert(k.clone(), v.clone());
                    }
                    None => return Err(field(&sub, "unknown key")),
                }
            }
            Ok(())
        }
        (b, p) => {
            *b = p.clone();
            Ok(())
        }
    }
}

/// Keys that a scenario may leave out, so a preset's JSON does not show them.
fn is_optional(path: &str) -> bool {
    matches!(
        path,
        "soil.fill_height_m"
            | "run.transient_s"
            | "run.transient_m"
            | "run.static_s"
            | "soil.contact.damping_ratio_wall"
            | "soil.contact.bond_pa"
            | "soil.settle.deposit_friction"
            | "wheel.damping_ratio"
    )
}

/// Packing fraction assumed when a disc count is derived from a fill height.
pub(super) const FILL_PACKING: f64 = 0.84;

impl ScenarioSpec {
    /// Checks every field against its physical bounds ([`super::bounds`]), naming the first bad
    /// one, and builds the wheel's shape.
    fn validate(&self) -> Result<WheelShape, SpecError> {
        bounds::wheel(self)?;
        bounds::run(self)?;
        bounds::soil(self)?;
        let shape = self.wheel_shape()?;
        self.bed_spec().validate().map_err(bounds::soil_error)?;
        bounds::wheel_on_bed(self, &shape)?;
        bounds::require_passages(self, bounds::MIN_PASSAGES)?;
        // The time step needs the discs: it is checked at submission (`bounds::time_step`) and
        // where the discs exist (settling the bed, starting the run), and refused as
        // `run.time_step_s` with the largest step accepted.
        Ok(shape)
    }

    /// ζ of the disc–wheel contacts: `wheel.damping_ratio`, or the soil's `damping_ratio`.
    pub fn wheel_damping_ratio(&self) -> f64 {
        self.wheel
            .damping_ratio
            .unwrap_or(self.soil.contact.damping_ratio)
    }

    /// The lug section.
    fn lug_shape(&self) -> Result<LugShape, SpecError> {
        match &self.lug {
            LugSpec::Builtin(name) => LugShape::builtin(name).ok_or_else(|| {
                field(
                    "lug",
                    format!(
                        "unknown built-in lug `{name}`; built-ins are: {}",
                        super::lug::BUILTIN.join(", ")
                    ),
                )
            }),
            LugSpec::Polygon { name, vertices_m } => Ok(LugShape::new(name.clone(), vertices_m)?),
        }
    }

    /// The wheel shape (lug section on the rim), checked for overlapping neighbours.
    fn wheel_shape(&self) -> Result<WheelShape, SpecError> {
        Ok(WheelShape::new(
            self.wheel.rim_radius_m,
            self.wheel.lug_count,
            self.lug_shape()?,
        )?)
    }

    /// The bed to prepare (or take from the cache).
    pub fn bed_spec(&self) -> BedSpec {
        let s = &self.soil;
        let disc_count = match s.fill_height_m {
            Some(h) => {
                let mean_area = s
                    .radii_m
                    .iter()
                    .map(|r| std::f64::consts::PI * r * r)
                    .sum::<f64>()
                    / s.radii_m.len().max(1) as f64;
                ((s.width_m * h * FILL_PACKING / mean_area).round() as usize).max(1)
            }
            None => s.disc_count,
        };
        BedSpec {
            world: WorldParams {
                bin: Bin {
                    width_m: s.width_m,
                    height_m: s.bin_height_m,
                },
                thickness_m: s.thickness_m,
                gravity_m_s2: s.gravity_m_s2,
                time_step_s: self.run.time_step_s,
                contact: s.contact,
                ..WorldParams::default()
            },
            disc_count,
            radii_m: s.radii_m.clone(),
            density_kg_m3: s.density_kg_m3,
            kn_n_m: s.kn_n_m,
            seed: self.run.seed,
            settle: s.settle,
        }
    }

    /// The start-up transient (s), counted from the end of the static phase; with
    /// `run.transient_m` the averaging starts by distance instead, and this is not used.
    pub fn transient_s(&self) -> f64 {
        self.run.transient_s.unwrap_or(self.run.duration_s / 3.0)
    }

    /// The static phase (s), 0 without one.
    pub fn static_s(&self) -> f64 {
        self.run.static_s.unwrap_or(0.0)
    }
}

/// A checked run description: built only by [`Scenario::new`] (or read back from JSON through
/// it), so everything downstream — the wheel pass, the store, the queue, the API — can trust it
/// without checking again. It holds the parsed wheel shape, so a custom polygon is validated once.
///
/// It reads as its [`ScenarioSpec`] (through `Deref`) and serialises as it, so its JSON, and the
/// job identity hashed from that JSON, are the spec's. To change a field, take the spec
/// ([`Scenario::modified`]) and check it again.
#[derive(Debug, Clone)]
pub struct Scenario {
    spec: ScenarioSpec,
    shape: WheelShape,
}

impl Scenario {
    /// Checks `spec`, naming the first bad field.
    pub fn new(spec: ScenarioSpec) -> Result<Scenario, SpecError> {
        let shape = spec.validate()?;
        Ok(Scenario { spec, shape })
    }

    /// The run description.
    pub fn spec(&self) -> &ScenarioSpec {
        &self.spec
    }

    /// The run description, to change and check again.
    pub fn into_spec(self) -> ScenarioSpec {
        self.spec
    }

    /// A copy with `change` applied to its description, checked again.
    pub fn modified(&self, change: impl FnOnce(&mut ScenarioSpec)) -> Result<Scenario, SpecError> {
        let mut spec = self.spec.clone();
        change(&mut spec);
        Scenario::new(spec)
    }

    /// The same run on the bed of another fill seed (a seed never makes a scenario invalid).
    pub fn with_seed(&self, seed: u64) -> Scenario {
        let mut s = self.clone();
        s.spec.run.seed = seed;
        s
    }

    /// The wheel: its lug section on the rim.
    pub fn shape(&self) -> &WheelShape {
        &self.shape
    }

    /// The lug section.
    pub fn lug_shape(&self) -> &LugShape {
        &self.shape.lug
    }
}

impl std::ops::Deref for Scenario {
    type Target = ScenarioSpec;
    fn deref(&self) -> &ScenarioSpec {
        &self.spec
    }
}

impl PartialEq for Scenario {
    fn eq(&self, other: &Scenario) -> bool {
        self.spec == other.spec
    }
}

impl Serialize for Scenario {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.spec.serialize(s)
    }
}

impl<'de> Deserialize<'de> for Scenario {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Scenario, D::Error> {
        Scenario::new(ScenarioSpec::deserialize(d)?).map_err(serde::de::Error::custom)
    }
}

/// Every preset as a scenario, for `lugdem presets`.
pub fn all_presets() -> Vec<Scenario> {
    presets::NAMES
        .iter()
        .map(|n| preset(n).expect("listed presets exist"))
        .collect()
}

/// The JSON object of a scenario, for echoing inputs.
pub fn to_json(s: &Scenario) -> Map<String, Value> {
    match serde_json::to_value(s).expect("scenario serialises") {
        Value::Object(m) => m,
        _ => unreachable!("a struct serialises to an object"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issue_example_spec_overrides_only_what_it_names() {
        let s = parse(r#"{"preset": "quick-linear", "lug": "type-1", "wheel": {"pull_n": 7.4}}"#)
            .unwrap();
        assert_eq!(s.preset, "quick-linear");
        assert_eq!(s.wheel.pull_n, 7.4);
        assert_eq!(s.wheel.rim_radius_m, 0.21);
        assert!(matches!(s.soil.kn_n_m, DepthProfile::Linear { .. }));
    }

    #[test]
    fn unknown_keys_are_refused_by_their_dotted_path() {
        let e = parse(r#"{"wheel": {"pul_n": 7.4}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("wheel.pul_n"));
        let e = parse(r#"{"soil": {"contact": {"lawz": "conventional"}}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("soil.contact.lawz"));
        let e = parse(r#"{"colour": 1}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("colour"));
    }

    #[test]
    fn wrong_types_and_ranges_name_the_field() {
        let e = parse(r#"{"wheel": {"pull_n": "seven"}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("wheel.pull_n"), "{e}");
        let e = parse(r#"{"run": {"duration_s": -1}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("run.duration_s"), "{e}");
        let e = parse(r#"{"preset": "seed-clay"}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("preset"));
        assert!(parse("[1, 2]").is_err());
    }

    #[test]
    fn a_depth_profile_can_switch_variant_and_a_custom_lug_is_checked() {
        let s = parse(r#"{"soil": {"kn_n_m": {"linear": {"top": 1000, "bottom": 2000}}, "contact": {"law": "conventional"}}}"#)
            .unwrap();
        assert_eq!(
            s.soil.kn_n_m,
            DepthProfile::Linear {
                top: 1000.0,
                bottom: 2000.0
            }
        );
        assert_eq!(s.soil.contact.law, crate::dem::ContactLaw::Conventional);
        let e = parse(
            r#"{"lug": {"name": "bow", "vertices_m": [[0,0],[0.01,0.01],[0.01,0],[0,0.01]]}}"#,
        )
        .unwrap_err();
        assert_eq!(e.field().as_deref(), Some("lug.vertices_m[0]"));
        assert!(e.to_string().contains("crosses"), "{e}");
    }

    #[test]
    fn runaway_output_settings_and_a_featherweight_wheel_are_refused() {
        let e = parse(r#"{"run": {"snapshot_interval_s": 1e-4}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("run.snapshot_interval_s"));
        let e = parse(r#"{"run": {"sample_interval_s": 1e-6}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("run.sample_interval_s"));
        let e = parse(r#"{"wheel": {"mass_kg": 1e-6}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("wheel.mass_kg"));
    }

    #[test]
    fn a_slip_without_a_mode_means_slip_mode_and_contradictions_are_refused() {
        let s = parse(r#"{"wheel": {"slip": 0.3}}"#).unwrap();
        assert_eq!((s.wheel.mode, s.wheel.slip), (Mode::Slip, 0.3));
        let s = parse(r#"{"wheel": {"pull_n": 3}}"#).unwrap();
        assert_eq!(s.wheel.mode, Mode::Pull);
        let e = parse(r#"{"wheel": {"slip": 0.3, "pull_n": 3}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("wheel.slip"), "{e}");
        let e = parse(r#"{"wheel": {"mode": "pull", "slip": 0.3}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("wheel.slip"), "{e}");
        let e = parse(r#"{"wheel": {"mode": "slip", "pull_n": 3}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("wheel.pull_n"), "{e}");
    }

    #[test]
    fn a_malformed_lug_is_refused_by_its_own_field_with_what_is_accepted() {
        let e = parse(r#"{"lug": {"vertices_m": [[0, 0], [0.01, 0], [0, 0.02]]}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("lug.name"), "{e}");
        assert!(!e.to_string().contains("untagged"), "{e}");
        let e = parse(r#"{"lug": {"name": "w"}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("lug.vertices_m"), "{e}");
        let e = parse(r#"{"lug": {"name": "w", "vertices": []}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("lug.vertices"), "{e}");
        let e = parse(r#"{"lug": 3}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("lug"), "{e}");
        assert!(e.to_string().contains("type-1"), "{e}");
        let e = parse(r#"{"lug": "type-9"}"#).unwrap_err();
        assert!(e.to_string().contains("type-1, type-2"), "{e}");
    }

    #[test]
    fn a_scenario_read_back_from_json_is_checked_and_keeps_its_json() {
        let s = parse(r#"{"preset": "quick-linear", "wheel": {"pull_n": 5}}"#).unwrap();
        let json = serde_json::to_string(&s).unwrap();
        assert_eq!(json, serde_json::to_string(s.spec()).unwrap());
        let back: Scenario = serde_json::from_str(&json).unwrap();
        assert_eq!(back, s);
        assert_eq!(back.shape().lug.name(), "type-1");
        let bad = json.replace("\"pull_n\":5.0", "\"pull_n\":1e9");
        assert!(serde_json::from_str::<Scenario>(&bad).is_err());
        let changed = s.modified(|sp| sp.wheel.friction = -1.0).unwrap_err();
        assert_eq!(changed.field().as_deref(), Some("wheel.friction"));
    }

    #[test]
    fn a_transient_by_distance_and_a_static_phase_are_checked_and_hidden_at_their_default() {
        let s = parse(r#"{"run": {"transient_m": 0.1, "static_s": 0.2}}"#).unwrap();
        assert_eq!((s.run.transient_m, s.static_s()), (Some(0.1), 0.2));
        let e = parse(r#"{"run": {"transient_m": 0.1, "transient_s": 0.2}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("run.transient_m"), "{e}");
        assert!(e.to_string().contains("not both"), "{e}");
        let e = parse(r#"{"run": {"transient_m": 5}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("run.transient_m"), "{e}");
        let e = parse(r#"{"run": {"static_s": -1}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("run.static_s"), "{e}");
        // the job identity of a preset is unchanged: the new keys are absent at their default
        let json = serde_json::to_string(&preset("quick-standard").unwrap()).unwrap();
        assert!(
            !json.contains("static_s") && !json.contains("transient_m"),
            "{json}"
        );
    }

    #[test]
    fn fill_height_sets_the_disc_count() {
        let s = parse(r#"{"soil": {"fill_height_m": 0.05}}"#).unwrap();
        let n = s.bed_spec().disc_count;
        // 0.6 m × 0.05 m × 0.84 / (π·(2² + 2.5²)/2 mm²) ≈ 1566
        assert!((1500..1650).contains(&n), "{n}");
    }
}

#[cfg(test)]
mod rig_tests {
    use super::*;
    use serde_json::json;

    fn rig() -> Value {
        json!({"wheel": {"radius_m": 0.05, "width_m": 0.1},
               "grousers": {"count": 6, "height_m": 0.014, "thickness_m": 0.01},
               "vertical_load_n": 100, "control": {"slips": [0.1, 0.3]},
               "rim_speed_m_s": 0.0785, "soil": "quick-standard"})
    }

    #[test]
    fn a_rig_is_a_spec_its_first_point_with_the_specs_other_keys_over_it() {
        let s = from_value(json!({"rig": rig()})).unwrap();
        assert_eq!((s.wheel.mode, s.wheel.slip), (Mode::Slip, 0.1));
        assert_eq!(s.wheel.lug_count, 6);
        assert!((s.wheel.vertical_load_n - 10.0).abs() < 1e-12);
        let s = from_value(json!({"rig": rig(), "wheel": {"slip": 0.3}})).unwrap();
        assert_eq!(s.wheel.slip, 0.3);
        // the diagnosis's reader takes it too
        let layered =
            layered(&[&json!({"rig": rig()}), &json!({"wheel": {"friction": 0.7}})]).unwrap();
        assert_eq!(layered.wheel.friction, 0.7);
        assert_eq!(layered.wheel.lug_count, 6);
    }

    #[test]
    fn a_rig_the_slice_cannot_represent_is_refused_by_its_field_under_rig() {
        let mut r = rig();
        r["grousers"]["thickness_m"] = json!(0.0004);
        let e = from_value(json!({"rig": r})).unwrap_err();
        assert_eq!(
            e.field().as_deref(),
            Some("rig.grousers.thickness_m"),
            "{e}"
        );
        let e = from_value(json!({"rig": rig(), "preset": "quick-linear"})).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("preset"), "{e}");
        let e = from_value(json!({"rig": {"wheel": {}}})).unwrap_err();
        assert!(e.field().unwrap().starts_with("rig."), "{e}");
    }
}

#[cfg(test)]
mod contact_param_tests {
    use super::*;
    use crate::dem::RollingResistance;

    #[test]
    fn an_unknown_key_inside_a_rolling_resistance_variant_is_refused_by_its_path() {
        let e =
            parse(r#"{"soil":{"contact":{"rolling":{"elastic_plastic":{"mu_r":0.1,"bogus":1}}}}}"#)
                .unwrap_err();
        assert_eq!(
            e.field().as_deref(),
            Some("soil.contact.rolling.elastic_plastic.bogus"),
            "{e}"
        );
        assert!(
            e.to_string().contains("kr_nm_rad"),
            "says what is accepted: {e}"
        );
        let e =
            parse(r#"{"soil":{"contact":{"rolling":{"epsd2":{"mu_r":0.1,"kr":1}}}}}"#).unwrap_err();
        assert_eq!(
            e.field().as_deref(),
            Some("soil.contact.rolling.epsd2.kr"),
            "{e}"
        );
        let e =
            parse(r#"{"soil":{"kn_n_m":{"linear":{"top":1,"bottom":2,"middle":3}}}}"#).unwrap_err();
        assert_eq!(
            e.field().as_deref(),
            Some("soil.kn_n_m.linear.middle"),
            "{e}"
        );
        let e = parse(r#"{"soil":{"settle":{"max_time":3}}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("soil.settle.max_time"), "{e}");
    }

    /// User story: a soil with a bond (a pull-off force that does not grow with the preload) is
    /// one key of a spec; without it the scenario's JSON, and so its digest, is as before; a
    /// negative bond is refused by its path.
    #[test]
    fn a_bond_is_read_from_a_spec_and_left_out_of_the_json_without_one() {
        let s = parse(r#"{"soil":{"contact":{"bond_pa":1500}}}"#).unwrap();
        assert_eq!(s.soil.contact.bond_pa, 1500.0);
        let json = serde_json::to_string(&parse("{}").unwrap()).unwrap();
        assert!(!json.contains("bond_pa"), "{json}");
        let e = parse(r#"{"soil":{"contact":{"bond_pa":-1}}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("soil.contact.bond_pa"), "{e}");
    }

    #[test]
    fn rolling_models_and_separate_damping_ratios_are_read_and_default_to_todays_json() {
        let s = parse(
            r#"{"soil":{"contact":{"damping_ratio_wall":0.3,
                "rolling":{"elastic_plastic":{"mu_r":0.1,"kr_nm_rad":2e-5}}}},
                "wheel":{"damping_ratio":0.5}}"#,
        )
        .unwrap();
        assert_eq!(s.soil.contact.damping_ratio_wall, Some(0.3));
        assert_eq!(s.wheel_damping_ratio(), 0.5);
        assert_eq!(
            s.soil.contact.rolling,
            RollingResistance::ElasticPlastic {
                mu_r: 0.1,
                kr_nm_rad: Some(2e-5)
            }
        );
        let s = parse(r#"{"soil":{"contact":{"rolling":{"epsd2":{"mu_r":0.2}}}}}"#).unwrap();
        assert_eq!(
            s.soil.contact.rolling,
            RollingResistance::Epsd2 { mu_r: 0.2 }
        );
        // defaults: the wheel takes the soil's ζ, and the JSON has none of the new keys
        let s = parse("{}").unwrap();
        assert_eq!(s.wheel_damping_ratio(), s.soil.contact.damping_ratio);
        let json = serde_json::to_string(&s).unwrap();
        for key in [
            "damping_ratio_wall",
            "kr_nm_rad",
            "\"wheel\":{\"damping_ratio\"",
        ] {
            assert!(!json.contains(key), "{key} in {json}");
        }
        let e = parse(r#"{"wheel":{"damping_ratio":12}}"#).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("wheel.damping_ratio"), "{e}");
        let e = parse(
            r#"{"soil":{"contact":{"rolling":{"elastic_plastic":{"mu_r":0.1,"kr_nm_rad":-1}}}}}"#,
        )
        .unwrap_err();
        assert_eq!(
            e.field().as_deref(),
            Some("soil.contact.rolling.elastic_plastic.kr_nm_rad"),
            "{e}"
        );
    }
}
