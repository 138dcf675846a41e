//! A testbed as its operator describes it: the wheel (radius, width), its grousers (height,
//! thickness and count, or a lug polygon), the vertical load, how it is driven (the slips, or the
//! pulls), the rim speed, the soil, and the bin if known. All at rig scale, in SI units.
//!
//! ```json
//! {"name": "rig A", "wheel": {"radius_m": 0.1, "width_m": 0.1},
//!  "grousers": {"count": 14, "height_m": 0.02, "thickness_m": 0.005},
//!  "vertical_load_n": 24.5, "control": {"slips": [0.1, 0.3, 0.5]},
//!  "rim_speed_m_s": 0.02, "soil": {"file": "soil.json"}}
//! ```
//!
//! The soil is a soil spec as [`crate::soiltest::soil`] reads it (a preset, a preset with
//! overrides, or the discs in full, as `lugdem calibrate` writes `soil.json`), inline or as
//! `{"file": "soil.json"}`, a path relative to the rig file that only the command line resolves
//! ([`soil_file`]): a service never reads a file a request names.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::soiltest::soil::Soil;

use super::error::RigError;

/// The wheel–soil friction coefficient when a rig does not give one: the seed's calibration
/// wheel's (0.52).
pub const DEFAULT_WHEEL_FRICTION: f64 = 0.52;

/// A testbed description (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rig {
    /// A name for reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The wheel.
    pub wheel: RigWheel,
    /// Its grousers; none for a smooth wheel.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grousers: Option<Grousers>,
    /// Vertical load on the wheel at rig scale (N), its weight included.
    pub vertical_load_n: f64,
    /// The slips or the pulls of the test.
    pub control: Control,
    /// Rim speed ω·R of the rig (m/s).
    pub rim_speed_m_s: f64,
    /// Rim speed of the simulation (m/s), if not the rig's: a quasi-static test (inertial number
    /// well under 10⁻²) may be run faster than the rig turned to fit the cost ceilings; every
    /// output states it. Default: the rig's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub simulated_rim_speed_m_s: Option<f64>,
    /// The soil spec, or `{"file": "soil.json"}` (module docs).
    pub soil: Value,
    /// The soil bin, if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bin: Option<RigBin>,
    /// The largest sinkage expected (m), e.g. the largest measured: the bed is made at least four
    /// times as deep (plus the grousers and two layers of discs). Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expected_sinkage_m: Option<f64>,
    /// Seed of the first bed (the beds of a prediction are `seed`, `seed + 1`, …). Default 0.
    #[serde(default)]
    pub seed: u64,
}

/// The rig's wheel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigWheel {
    /// Rim radius (m), to the rim's surface (grousers stand out of it).
    pub radius_m: f64,
    /// Width (m): the slice's forces are scaled to it.
    pub width_m: f64,
    /// Mass (kg), for the wheel's inertia; default the vertical load over g.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// Wheel–soil friction coefficient; default [`DEFAULT_WHEEL_FRICTION`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
}

/// Grousers: a rectangular section by height and thickness, or a lug polygon, and their count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grousers {
    /// Grousers on the rim, evenly spaced.
    pub count: usize,
    /// Height above the rim (m), with `thickness_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_m: Option<f64>,
    /// Thickness along the rim (m), with `height_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thickness_m: Option<f64>,
    /// Or the section as a lug polygon `{"name", "vertices_m"}` in the lug frame (m; x along the
    /// rim, y out of it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Value>,
}

/// How the rig drives the wheel: exactly one of the two lists.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Control {
    /// Prescribed slips (slip-controlled rig): the drawbar pull is measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slips: Option<Vec<f64>>,
    /// Prescribed drawbar pulls at rig scale (N, pull-controlled rig): the slip is measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pulls_n: Option<Vec<f64>>,
}

/// The soil bin of the rig, if known.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigBin {
    /// Length of the bin along the travel (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
    /// Depth of the soil (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth_m: Option<f64>,
}

/// One operating point of the rig.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Operating {
    /// A prescribed slip.
    Slip(f64),
    /// A prescribed drawbar pull at rig scale (N).
    PullN(f64),
}

impl Rig {
    /// Reads a rig document, every unknown key refused by its path, and checks it.
    pub fn from_value(value: Value) -> Result<Rig, RigError> {
        let rig: Rig = crate::strict_json::from_value(value)
            .map_err(|e| RigError::new(e.path(), e.message()))?;
        rig.validate()?;
        Ok(rig)
    }

    /// The soil, checked (a soil file must have been resolved).
    pub fn soil(&self) -> Result<Soil, RigError> {
        if soil_file(&self.soil)?.is_some() {
            return Err(RigError::new(
                "soil.file",
                "a soil file is read by `lugdem rig` relative to the rig file; here give the soil \
                 inline (the JSON of soil.json)",
            ));
        }
        Soil::from_value(self.soil.clone()).map_err(|e| RigError::new(e.path, e.message))
    }

    /// The operating points, in the order given.
    pub fn operating_points(&self) -> Vec<Operating> {
        match (&self.control.slips, &self.control.pulls_n) {
            (Some(s), _) => s.iter().map(|&s| Operating::Slip(s)).collect(),
            (None, Some(p)) => p.iter().map(|&p| Operating::PullN(p)).collect(),
            (None, None) => Vec::new(),
        }
    }

    /// The simulated rim speed (m/s).
    pub fn simulated_rim_speed_m_s(&self) -> f64 {
        self.simulated_rim_speed_m_s.unwrap_or(self.rim_speed_m_s)
    }

    /// The wheel–soil friction coefficient.
    pub fn wheel_friction(&self) -> f64 {
        self.wheel.friction.unwrap_or(DEFAULT_WHEEL_FRICTION)
    }

    /// Checks the plain ranges, naming the first bad field (what the slice can represent is
    /// judged when it is sized, [`super::sizing`]).
    pub fn validate(&self) -> Result<(), RigError> {
        positive("wheel.radius_m", self.wheel.radius_m, 10.0)?;
        positive("wheel.width_m", self.wheel.width_m, 10.0)?;
        if let Some(m) = self.wheel.mass_kg {
            positive("wheel.mass_kg", m, 1e4)?;
        }
        if let Some(f) = self.wheel.friction {
            if !(f.is_finite() && (0.0..=10.0).contains(&f)) {
                return Err(RigError::new("wheel.friction", "must be in [0, 10]"));
            }
        }
        positive("vertical_load_n", self.vertical_load_n, 1e5)?;
        positive("rim_speed_m_s", self.rim_speed_m_s, 10.0)?;
        if let Some(v) = self.simulated_rim_speed_m_s {
            positive("simulated_rim_speed_m_s", v, 10.0)?;
        }
        if let Some(g) = &self.grousers {
            g.validate()?;
        }
        self.control.validate(self.vertical_load_n)?;
        if let Some(bin) = &self.bin {
            if let Some(l) = bin.length_m {
                positive("bin.length_m", l, 100.0)?;
            }
            if let Some(d) = bin.depth_m {
                positive("bin.depth_m", d, 10.0)?;
            }
        }
        if let Some(z) = self.expected_sinkage_m {
            positive("expected_sinkage_m", z, self.wheel.radius_m)?;
        }
        Ok(())
    }
}

impl Grousers {
    fn validate(&self) -> Result<(), RigError> {
        if !(1..=360).contains(&self.count) {
            return Err(RigError::new(
                "grousers.count",
                format!("must be 1 to 360, got {}", self.count),
            ));
        }
        match (self.height_m, self.thickness_m, &self.polygon) {
            (Some(h), Some(t), None) => {
                positive("grousers.height_m", h, 1.0)?;
                positive("grousers.thickness_m", t, 1.0)
            }
            (None, None, Some(_)) => Ok(()),
            (_, _, Some(_)) => Err(RigError::new(
                "grousers.polygon",
                "give either `height_m` and `thickness_m` or a `polygon`, not both",
            )),
            (None, _, None) => Err(RigError::new(
                "grousers.height_m",
                "missing: a grouser's height above the rim (m), or a `polygon`",
            )),
            (Some(_), None, None) => Err(RigError::new(
                "grousers.thickness_m",
                "missing: a grouser's thickness along the rim (m), or a `polygon`",
            )),
        }
    }

    /// The section in the lug frame: a rectangle of the thickness and height standing on the rim,
    /// or the polygon given.
    pub fn lug_value(&self) -> Value {
        match (&self.polygon, self.height_m, self.thickness_m) {
            (Some(p), _, _) => p.clone(),
            (None, Some(h), Some(t)) => serde_json::json!({
                "name": format!("grouser-{:.1}x{:.1}mm", h * 1e3, t * 1e3),
                "vertices_m": [[-t / 2.0, 0.0], [t / 2.0, 0.0], [t / 2.0, h], [-t / 2.0, h]],
            }),
            _ => Value::Null,
        }
    }

    /// The smallest feature across the section: (thickness, height) (m). A polygon's are its
    /// extent along the rim and its highest point.
    pub fn features_m(&self) -> (f64, f64) {
        if let (Some(h), Some(t)) = (self.height_m, self.thickness_m) {
            return (t, h);
        }
        let vertices: Vec<[f64; 2]> = self
            .polygon
            .as_ref()
            .and_then(|p| p.get("vertices_m"))
            .and_then(|v| serde_json::from_value(v.clone()).ok())
            .unwrap_or_default();
        let (x0, x1, top) = vertices.iter().fold(
            (f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY),
            |(a, b, c), p| (a.min(p[0]), b.max(p[0]), c.max(p[1])),
        );
        (x1 - x0, top)
    }
}

impl Control {
    fn validate(&self, load_n: f64) -> Result<(), RigError> {
        let (path, list) =
            match (&self.slips, &self.pulls_n) {
                (Some(_), Some(_)) => return Err(RigError::new(
                    "control.pulls_n",
                    "give either `slips` (a slip-controlled rig) or `pulls_n` (a pull-controlled \
                     rig), not both",
                )),
                (None, None) => {
                    return Err(RigError::new(
                        "control.slips",
                        "missing: the rig's `slips`, or its `pulls_n`",
                    ))
                }
                (Some(s), None) => ("control.slips", s),
                (None, Some(p)) => ("control.pulls_n", p),
            };
        if list.is_empty() || list.len() > 32 {
            return Err(RigError::new(path, "give 1 to 32 operating points"));
        }
        for (i, &v) in list.iter().enumerate() {
            let ok = if self.slips.is_some() {
                v.is_finite() && (0.0..0.95).contains(&v)
            } else {
                v.is_finite() && v >= 0.0 && v <= 2.0 * load_n
            };
            if !ok {
                let range = if self.slips.is_some() {
                    "a slip in [0, 0.95)".to_string()
                } else {
                    format!("a pull in [0, {}] N (twice the load)", 2.0 * load_n)
                };
                return Err(RigError::new(
                    format!("{path}[{i}]"),
                    format!("must be {range}, got {v}"),
                ));
            }
        }
        Ok(())
    }
}

/// The file a soil `{"file": …}` names, if it is one.
/// The file a soil names, `{"file": "soil.json"}`, if it names one; a soil whose `file` is not a
/// path or stands beside other keys is refused by `soil.file`.
pub fn soil_file(soil: &Value) -> Result<Option<&str>, RigError> {
    let Value::Object(o) = soil else {
        return Ok(None);
    };
    match o.get("file") {
        None => Ok(None),
        Some(Value::String(f)) if o.len() == 1 => Ok(Some(f)),
        Some(Value::String(_)) => Err(RigError::new(
            "soil.file",
            "a soil file stands alone: `{\"file\": \"soil.json\"}`",
        )),
        Some(_) => Err(RigError::new("soil.file", "must be a path (a string)")),
    }
}

/// Refuses a value that is not finite, not > 0 or above `max`.
fn positive(path: &str, v: f64, max: f64) -> Result<(), RigError> {
    if v.is_finite() && v > 0.0 && v <= max {
        Ok(())
    } else {
        Err(RigError::new(
            path,
            format!("must be in (0, {max}], got {v}"),
        ))
    }
}
