//! The figures of a run, declared once: [`Figure`] and the table [`FIGURES`] that the store, the
//! comparison, the CSV, the optimisation objectives, the sweep rows, the plots and the pages
//! (through `GET /api/figures`) all read.
//!
//! A layer of its own above [`crate::wheel`] (it reads a typed [`RunResult`]) and below
//! [`crate::compare`], [`crate::store`], [`crate::optimise`], [`crate::artefacts`] and
//! [`crate::api`].
//!
//! # An entry
//! Its key (the JSON name, also the prefix of its CSV columns and the name of its optimisation
//! objective), its column in the store's `jobs`, its path in result.json, a label, a symbol, its
//! SI unit and the unit a designer reads it in (`display = SI · display_scale`: m → mm, a
//! fraction → %), whether higher is better, whether the pull sets it in pull mode, and how it is
//! read from a [`RunResult`] (a function, so that a renamed result field fails to compile).
//!
//! # When a run has no such figure
//! [`Measured::of`] gives a figure as `None` when the run does not have it, which is never the
//! same as a value:
//!
//! * the power efficiency P·v/(T·ω) of a wheel that takes no drive power (mean drive torque ≤ 0:
//!   towed, or over-run in slip mode) is reported as 0 in result.json and left out of its
//!   `meaningful_figures` ([`crate::wheel::measure`]): here it is `None`;
//! * in pull mode the steady net traction balances the applied pull whatever the lug
//!   ([`Entry::set_by_pull`]): it is a figure in slip mode only.
//!
//! A `None` leaves that figure out for that run, and only that figure: the store keeps the column
//! NULL, the comparison counts the run in every other figure's n and not in this one's, no
//! objective is read from it. A value that is not finite (a NaN written as `null`) is another
//! thing: the run is no sound result, and it is left out of every figure ([`crate::compare`]).
//!
//! # A pull not held
//! A wheel that cannot hold its pull is dragged back, and its run stops short: its figures are
//! those of a short pass, none a steady figure ([`crate::wheel::hold`]). What a designer reads
//! at that pull is a loss: in the field the tractor stalls, the slip goes to 1 and the wheel
//! stops travelling (v = 0), so the drawbar delivers no power, P·v/(T·ω) = 0. Those two figures
//! have a value at stall ([`Figure::at_stall`], [`Measured::stalled`]); the others (thrust, F/T,
//! sinkage of a wheel that digs in on the spot) have none. An objective over a range that reads
//! only figures with a value at stall counts a pull not held as that loss
//! ([`crate::optimise::objective::Goal::counted`]); any other leaves the candidate out.
//!
//! # Adding a figure
//! An entry here and a migration: the column (`ALTER TABLE jobs ADD COLUMN <column> REAL`, or
//! `DOUBLE PRECISION` on PostgreSQL) and `UPDATE jobs SET figures_stale = TRUE WHERE status =
//! 'done'`, so that the store reads the new figure of the jobs done before it from their stored
//! result.json when it opens ([`crate::store::backfill`]). The comparison's rows, pairs and groups,
//! comparison.csv, the optimisation objectives, the sweep rows and the pages follow the table.

use std::fmt;

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

use crate::wheel::run::RunResult;
use crate::wheel::spec::Mode;

/// One figure's entry in [`FIGURES`] (module docs).
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Entry {
    /// The figure.
    #[serde(skip)]
    pub figure: Figure,
    /// Its JSON name: the key of a comparison row's `figures`, the prefix of its CSV columns
    /// (`<key>_mean`, `<key>_ci95`), the name of its optimisation objective.
    pub key: &'static str,
    /// Its column in the store's `jobs` table.
    #[serde(skip)]
    pub column: &'static str,
    /// Its path in result.json (`lug.thrust_n`), as `meaningful_figures` names it.
    pub path: &'static str,
    /// What it is, in words (`tractive efficiency F/T`).
    pub label: &'static str,
    /// Its short name, for column heads (`F/T`).
    pub symbol: &'static str,
    /// Its SI unit (empty for a ratio).
    pub unit: &'static str,
    /// The unit a designer reads it in (`%`, `mm`).
    pub display_unit: &'static str,
    /// display value = SI value × this.
    pub display_scale: f64,
    /// Decimals shown in the display unit.
    pub digits: usize,
    /// Whether the larger value is the better lug.
    pub higher_is_better: bool,
    /// In pull mode the condition sets it (the steady wheel balances the applied pull): no figure
    /// of a pull-mode run, no objective there.
    pub set_by_pull: bool,
    /// Its value in a run, `None` when the run has no such figure (module docs).
    #[serde(skip)]
    #[schema(ignore)]
    pub read: Reader,
}

/// How a figure is read from a run: `None` when the run has no such figure.
pub type Reader = fn(&RunResult) -> Option<f64>;

/// Declares [`Figure`] and [`FIGURES`] from one list of entries, in the order the CSV and the
/// pages show them.
macro_rules! figures {
    ($($(#[$doc:meta])* $variant:ident { $($field:ident: $value:expr),* $(,)? }),* $(,)?) => {
        /// A figure of a run (its entry in [`FIGURES`] says everything else); as JSON its key.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
        #[serde(try_from = "String", into = "&'static str")]
        pub enum Figure {
            $($(#[$doc])* $variant),*
        }

        /// The figures, in their order.
        pub static FIGURES: [Entry; [$(Figure::$variant),*].len()] = [
            $(Entry { figure: Figure::$variant, $($field: $value),* }),*
        ];
    };
}

figures! {
    /// A single lug's thrust T (N).
    ThrustN {
        key: "thrust_n", column: "lug_thrust_n", path: "lug.thrust_n", label: "thrust T",
        symbol: "T", unit: "N", display_unit: "N", display_scale: 1.0, digits: 3,
        higher_is_better: true, set_by_pull: false, read: |r| Some(r.lug.thrust_n),
    },
    /// A single lug's rolling resistance R (N).
    RollingResistanceN {
        key: "rolling_resistance_n", column: "lug_rolling_resistance_n",
        path: "lug.rolling_resistance_n", label: "rolling resistance R", symbol: "R", unit: "N",
        display_unit: "N", display_scale: 1.0, digits: 3, higher_is_better: false,
        set_by_pull: false, read: |r| Some(r.lug.rolling_resistance_n),
    },
    /// A single lug's tractive force F = T − R (N).
    TractiveForceN {
        key: "tractive_force_n", column: "lug_tractive_force_n", path: "lug.tractive_force_n",
        label: "tractive force F", symbol: "F", unit: "N", display_unit: "N", display_scale: 1.0,
        digits: 3, higher_is_better: true, set_by_pull: false,
        read: |r| Some(r.lug.tractive_force_n),
    },
    /// A single lug's tractive efficiency F/T; the default ranking.
    TractiveEfficiency {
        key: "tractive_efficiency", column: "lug_tractive_efficiency",
        path: "lug.tractive_efficiency", label: "tractive efficiency F/T", symbol: "F/T",
        unit: "", display_unit: "%", display_scale: 100.0, digits: 1, higher_is_better: true,
        set_by_pull: false, read: |r| Some(r.lug.tractive_efficiency),
    },
    /// Steady slip.
    Slip {
        key: "slip", column: "steady_slip", path: "slip", label: "slip", symbol: "slip",
        unit: "", display_unit: "", display_scale: 1.0, digits: 3, higher_is_better: false,
        set_by_pull: false, read: |r| Some(r.slip),
    },
    /// Steady sinkage (m), local definition ([`crate::wheel::measure`]).
    SinkageM {
        key: "sinkage_m", column: "steady_sinkage_m", path: "sinkage_m", label: "sinkage",
        symbol: "sinkage", unit: "m", display_unit: "mm", display_scale: 1e3, digits: 2,
        higher_is_better: false, set_by_pull: false, read: |r| Some(r.sinkage_m),
    },
    /// The wheel's net traction (N): in slip mode the drawbar pull it develops.
    NetTractionN {
        key: "net_traction_n", column: "wheel_net_traction_n", path: "wheel.net_traction_n",
        label: "net traction", symbol: "net traction", unit: "N", display_unit: "N",
        display_scale: 1.0, digits: 3, higher_is_better: true, set_by_pull: true,
        read: |r| Some(r.wheel.net_traction_n),
    },
    /// The mean torque that keeps the wheel turning (N·m): what the drive pays.
    DriveTorqueNm {
        key: "drive_torque_nm", column: "wheel_drive_torque_nm", path: "wheel.drive_torque_nm",
        label: "drive torque", symbol: "torque", unit: "N·m", display_unit: "N·m",
        display_scale: 1.0, digits: 3, higher_is_better: false, set_by_pull: false,
        read: |r| Some(r.wheel.drive_torque_nm),
    },
    /// Drawbar power over drive power, P·v/(T·ω); none for a wheel without drive torque.
    PowerEfficiency {
        key: "power_efficiency", column: "wheel_power_efficiency",
        path: "wheel.power_efficiency", label: "power efficiency P·v/(T·ω)", symbol: "P·v/(T·ω)",
        unit: "", display_unit: "%", display_scale: 100.0, digits: 1, higher_is_better: true,
        set_by_pull: false,
        read: |r| (r.wheel.drive_torque_nm > 0.0).then_some(r.wheel.power_efficiency),
    },
}

/// How many figures there are.
pub const COUNT: usize = FIGURES.len();

impl Figure {
    /// Its value for a wheel that cannot hold its pull, where physics gives one (module docs, "A
    /// pull not held"): slip 1 and power efficiency 0 for the stalled wheel; `None` for every
    /// other figure.
    pub fn at_stall(self) -> Option<f64> {
        match self {
            Figure::Slip => Some(1.0),
            Figure::PowerEfficiency => Some(0.0),
            _ => None,
        }
    }

    /// Every figure, in the table's order.
    pub fn all() -> impl Iterator<Item = Figure> {
        FIGURES.iter().map(|e| e.figure)
    }

    /// Its entry.
    pub fn entry(self) -> &'static Entry {
        &FIGURES[self as usize]
    }

    /// Its key (`thrust_n`).
    pub fn key(self) -> &'static str {
        self.entry().key
    }

    /// Whether the larger value is the better lug.
    pub fn higher_is_better(self) -> bool {
        self.entry().higher_is_better
    }

    /// Its label (`tractive efficiency F/T`).
    pub fn label(self) -> &'static str {
        self.entry().label
    }

    /// Its label with the display unit, for an axis (`sinkage (mm)`).
    pub fn axis_label(self) -> String {
        with_unit(self.label(), self.entry().display_unit)
    }

    /// Its label with the SI unit, for an axis of SI values (`sinkage (m)`).
    pub fn si_label(self) -> String {
        with_unit(self.label(), self.entry().unit)
    }

    /// Its symbol with the display unit, for a column head (`F/T (%)`).
    pub fn column_title(self) -> String {
        with_unit(self.entry().symbol, self.entry().display_unit)
    }

    /// `x` (SI) in the display unit, with the entry's decimals; "–" when not finite.
    pub fn display(self, x: f64) -> String {
        let e = self.entry();
        if x.is_finite() {
            format!("{:.*}", e.digits, x * e.display_scale)
        } else {
            "–".into()
        }
    }

    /// The figure of key `s`.
    pub fn parse(s: &str) -> Option<Figure> {
        Figure::all().find(|f| f.key() == s)
    }

    /// The keys, comma-separated, for messages.
    pub fn keys() -> String {
        Figure::all()
            .map(Figure::key)
            .collect::<Vec<_>>()
            .join(", ")
    }
}

fn with_unit(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({unit})")
    }
}

/// The comparison's default ranking.
impl Default for Figure {
    fn default() -> Figure {
        Figure::TractiveEfficiency
    }
}

impl fmt::Display for Figure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.key())
    }
}

impl From<Figure> for &'static str {
    fn from(f: Figure) -> &'static str {
        f.key()
    }
}

impl TryFrom<String> for Figure {
    type Error = String;
    fn try_from(s: String) -> Result<Figure, String> {
        Figure::parse(&s).ok_or_else(|| format!("unknown figure `{s}`: one of {}", Figure::keys()))
    }
}

impl utoipa::PartialSchema for Figure {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        utoipa::openapi::schema::ObjectBuilder::new()
            .schema_type(utoipa::openapi::schema::Type::String)
            .enum_values(Some(Figure::all().map(Figure::key)))
            .description(Some("A figure's key (`GET /api/figures` lists them)"))
            .into()
    }
}

impl utoipa::ToSchema for Figure {}

/// One value (or none) per figure, indexed by [`Figure`]; as JSON an object keyed by the figures'
/// keys, `null` for none (missing keys read as none, unknown keys are skipped).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FigureValues([Option<f64>; COUNT]);

impl FigureValues {
    /// The value of `f`.
    pub fn get(&self, f: Figure) -> Option<f64> {
        self.0[f as usize]
    }

    /// Sets the value of `f`.
    pub fn set(&mut self, f: Figure, v: Option<f64>) {
        self.0[f as usize] = v;
    }

    /// With `f` set to `v`.
    pub fn with(mut self, f: Figure, v: f64) -> FigureValues {
        self.set(f, Some(v));
        self
    }

    /// (figure, value) in the table's order.
    pub fn iter(&self) -> impl Iterator<Item = (Figure, Option<f64>)> + '_ {
        Figure::all().map(|f| (f, self.get(f)))
    }

    /// Whether every value there is finite (figures without a value do not count).
    pub fn finite(&self) -> bool {
        self.0.iter().flatten().all(|v| v.is_finite())
    }
}

impl Serialize for FigureValues {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(COUNT))?;
        for (f, v) in self.iter() {
            m.serialize_entry(f.key(), &v)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for FigureValues {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<FigureValues, D::Error> {
        d.deserialize_map(ValuesVisitor).map(|m| m.values)
    }
}

/// What a run gives each figure ([`Measured::of`]) and whether its wheel held the pull: one
/// simulation as the comparison and the optimisation read it. As JSON the figures' keys beside
/// `pull_held` (an optimisation simulation's stored result).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measured {
    /// Per figure its value, `None` when the run has no such figure.
    pub values: FigureValues,
    /// Whether the wheel held its pull (always true in slip mode).
    pub pull_held: bool,
    /// Whether the pass measured a wheel on soil ([`crate::wheel::soundness`]); an unsound one
    /// has values but no figure an objective or a comparison reads.
    pub sound: bool,
}

impl Measured {
    /// The figures of a finished pass (module docs: a figure the run does not have is `None`).
    pub fn of(r: &RunResult) -> Measured {
        let pull_mode = r.inputs.wheel.mode == Mode::Pull;
        let mut values = FigureValues::default();
        for e in &FIGURES {
            let set = e.set_by_pull && pull_mode;
            values.set(e.figure, if set { None } else { (e.read)(r) });
        }
        Measured {
            values,
            pull_held: r.pull_held,
            sound: r.is_sound(),
        }
    }

    /// The value of `f`, NaN when the run has none or is unsound (what an objective reads: never
    /// a 0, never a figure of a wheel on the floor).
    pub fn value(&self, f: Figure) -> f64 {
        self.values
            .get(f)
            .filter(|_| self.sound)
            .unwrap_or(f64::NAN)
    }

    /// The run as a wheel that stalls at its pull (module docs, "A pull not held"): the figures
    /// with a value at stall ([`Figure::at_stall`]) and no other; `pull_held` and `sound` kept.
    pub fn stalled(&self) -> Measured {
        let mut values = FigureValues::default();
        for f in Figure::all() {
            values.set(f, f.at_stall());
        }
        Measured { values, ..*self }
    }
}

impl Serialize for Measured {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        for (f, v) in self.values.iter() {
            m.serialize_entry(f.key(), &v)?;
        }
        m.serialize_entry("pull_held", &self.pull_held)?;
        if !self.sound {
            m.serialize_entry("sound", &false)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Measured {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Measured, D::Error> {
        let m = d.deserialize_map(ValuesVisitor)?;
        Ok(Measured {
            values: m.values,
            pull_held: m
                .pull_held
                .ok_or_else(|| de::Error::missing_field("pull_held"))?,
            // written only when false; older ones were not judged
            sound: m.sound.unwrap_or(true),
        })
    }
}

/// Reads an object of figure values (and `pull_held`).
struct ValuesVisitor;

struct Read {
    values: FigureValues,
    pull_held: Option<bool>,
    sound: Option<bool>,
}

impl<'de> Visitor<'de> for ValuesVisitor {
    type Value = Read;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an object of figures by their keys")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Read, A::Error> {
        let mut out = Read {
            values: FigureValues::default(),
            pull_held: None,
            sound: None,
        };
        while let Some(key) = map.next_key::<String>()? {
            if key == "pull_held" {
                out.pull_held = Some(map.next_value()?);
            } else if key == "sound" {
                out.sound = Some(map.next_value()?);
            } else if let Some(f) = Figure::parse(&key) {
                out.values.set(f, map.next_value()?);
            } else {
                map.next_value::<de::IgnoredAny>()?;
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn recorded(preset: &str) -> RunResult {
        let json = std::fs::read_to_string(format!(
            "{}/tests/fixtures/golden/{preset}.result.json",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../..")
        ))
        .unwrap();
        serde_json::from_str(&json).unwrap()
    }

    #[test]
    fn the_table_is_in_the_enum_s_order_with_unique_keys_and_columns() {
        for (i, e) in FIGURES.iter().enumerate() {
            assert_eq!(e.figure as usize, i, "{}", e.key);
            assert_eq!(Figure::parse(e.key), Some(e.figure));
            assert_eq!(serde_json::to_value(e.figure).unwrap(), e.key);
        }
        for (i, a) in FIGURES.iter().enumerate() {
            for b in &FIGURES[i + 1..] {
                assert!(
                    a.key != b.key && a.column != b.column,
                    "{} {}",
                    a.key,
                    b.key
                );
            }
        }
    }

    /// Each entry's read function and its result.json path name the same number: the path is
    /// what the pages and `meaningful_figures` use, the function what the store and the
    /// comparison use.
    #[test]
    fn each_figure_is_read_from_the_result_json_path_its_entry_names() {
        let mut r = recorded("quick-standard");
        // every figure is one in slip mode
        r.inputs = r.inputs.modified(|s| s.wheel.mode = Mode::Slip).unwrap();
        let json = serde_json::to_value(&r).unwrap();
        let m = Measured::of(&r);
        for e in &FIGURES {
            let at = e.path.split('.').fold(&json, |v, k| &v[k]);
            assert_eq!(m.values.get(e.figure), at.as_f64(), "{}", e.path);
        }
    }

    /// Meaningful figures: a wheel without drive torque has no power efficiency (not a 0), and in
    /// pull mode the net traction is the pull's, no figure; the other figures are there.
    #[test]
    fn a_figure_the_run_does_not_have_is_none_never_a_zero() {
        let mut r = recorded("quick-standard");
        assert_eq!(r.inputs.wheel.mode, Mode::Pull);
        let m = Measured::of(&r);
        assert_eq!(m.values.get(Figure::NetTractionN), None);
        assert!(m.values.get(Figure::PowerEfficiency).unwrap() > 0.0);
        r.wheel.drive_torque_nm = -0.02;
        r.wheel.power_efficiency = 0.0;
        let m = Measured::of(&r);
        assert_eq!(m.values.get(Figure::PowerEfficiency), None);
        assert!(m.value(Figure::PowerEfficiency).is_nan());
        assert_eq!(m.values.get(Figure::DriveTorqueNm), Some(-0.02));
        assert_eq!(m.values.get(Figure::ThrustN), Some(r.lug.thrust_n));
        assert!(m.values.finite());
    }

    /// A stalled wheel (slip 1, no travel) delivers no drawbar power: power efficiency 0, slip 1,
    /// and no other figure (F/T, thrust, sinkage of a short pass are no steady figures).
    #[test]
    fn a_wheel_that_stalls_has_slip_one_power_efficiency_zero_and_no_other_figure() {
        let mut r = recorded("quick-standard");
        r.pull_held = false;
        let m = Measured::of(&r).stalled();
        assert_eq!(m.values.get(Figure::Slip), Some(1.0));
        assert_eq!(m.values.get(Figure::PowerEfficiency), Some(0.0));
        assert_eq!(m.value(Figure::PowerEfficiency), 0.0);
        for f in Figure::all().filter(|f| !matches!(f, Figure::Slip | Figure::PowerEfficiency)) {
            assert_eq!(m.values.get(f), None, "{}", f.key());
        }
        assert!(!m.pull_held && m.sound);
    }

    #[test]
    fn a_pass_with_its_wheel_on_the_floor_has_no_figure_an_objective_reads() {
        // issue 26: a wheel on the floor ended "done" and would have entered a comparison
        let mut r = recorded("quick-standard");
        r.unsound = crate::wheel::soundness::judge(-0.017, 0.0025, 90_106);
        let m = Measured::of(&r);
        assert!(!m.sound);
        assert_eq!(
            m.values.get(Figure::ThrustN),
            Some(r.lug.thrust_n),
            "kept for display"
        );
        assert!(m.value(Figure::ThrustN).is_nan(), "never read as a figure");
        let json = serde_json::to_string(&m).unwrap();
        assert!(json.contains(r#""sound":false"#), "{json}");
        assert_eq!(serde_json::from_str::<Measured>(&json).unwrap(), m);
        assert!(Measured::of(&recorded("quick-standard")).sound);
    }

    #[test]
    fn measured_reads_back_its_json_and_an_older_one_without_the_newer_figures() {
        let m = Measured::of(&recorded("quick-linear"));
        let json = serde_json::to_string(&m).unwrap();
        assert_eq!(serde_json::from_str::<Measured>(&json).unwrap(), m);
        // what an optimisation simulation stored before the table: seven figures and pull_held
        let old = r#"{"thrust_n": 2.0, "rolling_resistance_n": 0.4, "tractive_force_n": 1.6,
            "tractive_efficiency": 0.8, "net_traction_n": 10.0, "slip": 0.2, "sinkage_m": 0.01,
            "pull_held": true}"#;
        let m: Measured = serde_json::from_str(old).unwrap();
        assert_eq!(m.value(Figure::TractiveEfficiency), 0.8);
        assert_eq!(m.values.get(Figure::DriveTorqueNm), None);
        assert!(m.pull_held);
        assert!(serde_json::from_str::<Measured>(r#"{"slip": 0.2}"#).is_err());
    }

    #[test]
    fn display_units_are_the_designer_s() {
        assert_eq!(Figure::SinkageM.display(0.004673), "4.67");
        assert_eq!(Figure::TractiveEfficiency.display(0.7820), "78.2");
        assert_eq!(Figure::SinkageM.axis_label(), "sinkage (mm)");
        assert_eq!(Figure::TractiveEfficiency.column_title(), "F/T (%)");
        assert_eq!(Figure::Slip.column_title(), "slip");
        assert_eq!(Figure::ThrustN.display(f64::NAN), "–");
    }
}
