//! The schemas the derive cannot write: the rules the service enforces on a field, stated where a
//! client generator and a contract tester read them (`schema_with` on the request types).
//!
//! * A vertex is exactly two numbers (x, y in m) and a polygon has 3 to
//!   [`crate::wheel::lug::MAX_VERTICES`] of them ([`crate::wheel::lug::LugShape::new`]; the strict
//!   reader refuses a third number).
//! * A seed is a u64: `format: uint64` (the OpenAPI format registry's unsigned 64-bit integer;
//!   utoipa writes it `u-int64`, which [`super::document_json`] respells),
//!   `minimum: 0`, `maximum: 18446744073709551615`. The service takes and stores every u64 bit for
//!   bit (`store::jobs::bed_seed_column`), and a replicate's seed `seed + k` may pass 2^63 − 1, so
//!   an `int64` with a maximum of 2^63 − 1 would declare valid seeds invalid; the explicit bounds
//!   give the range to a generator or validator that does not know the format.
//! * A preset, a contact law and a job's plot are one of a fixed list, read from the tables the
//!   service uses ([`crate::dem::presets::NAMES`], [`crate::artefacts::plots::PLOTS`]), so that
//!   the enums cannot drift from what is accepted.

use utoipa::openapi::schema::{
    AdditionalProperties, ArrayBuilder, KnownFormat, ObjectBuilder, SchemaFormat, SchemaType, Type,
};
use utoipa::openapi::{Array, Object};
use utoipa::Number;

use crate::wheel::lug::MAX_VERTICES;

/// `Type` or null (an optional field, which the server reads as absent when it is null).
fn or_null(ty: Type) -> SchemaType {
    SchemaType::from_iter([ty, Type::Null])
}

/// One vertex: exactly two numbers, x and y (m).
fn vertex() -> ArrayBuilder {
    ArrayBuilder::new()
        .items(
            ObjectBuilder::new()
                .schema_type(Type::Number)
                .format(Some(SchemaFormat::KnownFormat(KnownFormat::Double))),
        )
        .min_items(Some(2))
        .max_items(Some(2))
        .description(Some("one vertex: x, y (m), exactly two numbers"))
}

/// A lug's polygon: 3 to 64 vertices of exactly two numbers.
pub fn vertices() -> Array {
    ArrayBuilder::new()
        .items(vertex())
        .min_items(Some(3))
        .max_items(Some(MAX_VERTICES))
        .description(Some(format!(
            "Vertices in the lug frame (m): 3 to {MAX_VERTICES} points of exactly two numbers \
             (x, y), a simple polygon"
        )))
        .build()
}

/// An optional bed seed: a u64 or null.
pub fn seed() -> Object {
    ObjectBuilder::new()
        .schema_type(or_null(Type::Integer))
        .format(Some(SchemaFormat::KnownFormat(KnownFormat::UInt64)))
        .minimum(Some(Number::UInt(0)))
        .maximum(Some(Number::UInt(u64::MAX as usize)))
        .description(Some(
            "Seed of the bed fill, 0 to 2^64 − 1 (default the preset's): the first replicate's \
             bed; replicate k runs on `seed + k`",
        ))
        .build()
}

/// A string field that is one of `values`, or null.
fn one_of(values: &[&str], description: &str) -> Object {
    ObjectBuilder::new()
        .schema_type(or_null(Type::String))
        .enum_values(Some(values.iter().copied().map(Some).chain([None])))
        .description(Some(description))
        .build()
}

/// An optional preset name.
pub fn preset() -> Object {
    one_of(
        &crate::dem::presets::NAMES,
        "Preset (default `quick-standard`): its soil, wheel and run, which the other fields \
         override",
    )
}

/// The contact laws' names, as `soil.contact.law` reads them.
pub const CONTACT_MODELS: [&str; 3] = ["conventional", "modified", "modified_continuous"];

/// An optional contact law.
pub fn contact_model() -> Object {
    one_of(
        &CONTACT_MODELS,
        "The normal contact law between discs (default the preset's, `modified_continuous`)",
    )
}

/// A string that is one of `values` (a query parameter, or a field that is never null).
fn string_enum(values: &[&str]) -> Object {
    ObjectBuilder::new()
        .schema_type(Type::String)
        .enum_values(Some(values.iter().copied()))
        .build()
}

/// `format` of `GET /api/comparison`.
pub fn comparison_format() -> Object {
    string_enum(&["json", "csv", "html"])
}

/// A preset's name (as `GET /api/presets` lists them).
pub fn preset_name() -> Object {
    string_enum(&crate::dem::presets::NAMES)
}

/// The body of `POST /api/optimisations` (component `NewOptimisation`): the study spec of
/// `lugdem optimise` ([`crate::optimise::spec`]), each key optional, no other key.
pub fn new_optimisation() -> Object {
    let object = |d: &str| {
        ObjectBuilder::new()
            .schema_type(Type::Object)
            .description(Some(d))
    };
    ObjectBuilder::new()
        .schema_type(Type::Object)
        .description(Some(
            "A study spec, as `lugdem optimise` reads it; every key optional (see the guide's \
             optimisation page)",
        ))
        .property(
            "scenario",
            object("The condition: a scenario spec (preset, soil, wheel, run), default `{\"preset\": \"quick-linear\"}`"),
        )
        .property("objective", objective())
        .property("range", range())
        .property(
            "limits",
            object("Bounds on figures over the range, e.g. `{\"slip\": {\"at_most\": \"best_builtin\"}}`"),
        )
        .property(
            "pareto",
            ObjectBuilder::new()
                .schema_type(Type::String)
                .enum_values(Some(["force_efficiency", "traction_resistance"]))
                .description(Some("The two figures of the Pareto front")),
        )
        .property("family", object("The family of sections and its bounds"))
        .property("search", object("The search: initial design, beds, budget, seeds"))
        .property(
            "confirm_beds",
            ObjectBuilder::new()
                .schema_type(or_null(Type::Integer))
                .minimum(Some(0))
                .description(Some("Fresh beds of the confirmation; 0 leaves it out")),
        )
        .additional_properties(Some(AdditionalProperties::FreeForm(false)))
        .build()
}

/// An objective over the range, as a study's `objective` and the comparison over a range take
/// it ([`crate::optimise::objective`]).
pub fn objective() -> utoipa::openapi::schema::OneOfBuilder {
    let objectives: Vec<String> = crate::optimise::objective::Objective::all()
        .map(|o| o.key())
        .collect();
    utoipa::openapi::schema::OneOfBuilder::new()
        .item(
            ObjectBuilder::new()
                .schema_type(Type::String)
                .enum_values(Some(objectives))
                .description(Some(
                    "A figure by its key (`GET /api/figures`): its weighted mean over the range, \
                     default `tractive_efficiency`",
                )),
        )
        .item(
            ObjectBuilder::new()
                .schema_type(Type::Object)
                .description(Some(
                    "An objective over the range: `{\"figure\": KEY, \"statistic\": \"mean\" | \
                     \"worst\"}`, `{\"net_traction_at_slip\": S}` or `{\"slip_at_pull_n\": P}` \
                     (see the guide's optimisation page)",
                )),
        )
}

/// The working range, as a study's `range` and the comparison over a range take it
/// ([`crate::optimise::range`]).
pub fn range() -> Object {
    let numbers = |d: &str| {
        ArrayBuilder::new()
            .items(
                ObjectBuilder::new()
                    .schema_type(Type::Number)
                    .format(Some(SchemaFormat::KnownFormat(KnownFormat::Double))),
            )
            .description(Some(d))
    };
    ObjectBuilder::new()
        .schema_type(Type::Object)
        .description(Some(
            "The conditions every design runs in on the same beds: pulls (pull mode) or slips \
             (slip mode), optionally angular velocities, and a weight per condition (x varying \
             slowest); default the scenario's own condition",
        ))
        .property("pulls_n", numbers("Pulls (N), pull mode"))
        .property("slips", numbers("Prescribed slips, slip mode"))
        .property(
            "angular_velocities_deg_s",
            numbers("Angular velocities (°/s), default the scenario's"),
        )
        .property(
            "weights",
            numbers("A weight ≥ 0 per condition (a duty cycle), default equal"),
        )
        .additional_properties(Some(AdditionalProperties::FreeForm(false)))
        .build()
}

/// The body of `POST /api/soiltests` (component `NewSoilTest`): which test, beside the keys of
/// the soil-test spec `lugdem soiltest` reads ([`crate::soiltest::spec`]); `test` and `soil`
/// required, no other key.
pub fn new_soil_test() -> Object {
    let object = |d: &str| {
        ObjectBuilder::new()
            .schema_type(Type::Object)
            .description(Some(d))
    };
    let integer = |d: &str, lo: i32, hi: i32| {
        ObjectBuilder::new()
            .schema_type(Type::Integer)
            .minimum(Some(lo))
            .maximum(Some(hi))
            .description(Some(d))
    };
    ObjectBuilder::new()
        .schema_type(Type::Object)
        .description(Some(
            "A soil-test spec, as `lugdem soiltest` reads it, with the test beside its keys (see \
             the guide's soil-test page)",
        ))
        .property(
            "test",
            string_enum(&["shear", "bevameter", "repose", "density"]),
        )
        .property(
            "soil",
            utoipa::openapi::schema::OneOfBuilder::new()
                .item(preset_name())
                .item(object(
                    "Disc parameters: a preset with fields overridden ({\"preset\": …, …}) or \
                     given in full (radii_m, density_kg_m3, kn_n_m, contact, thickness_m, …)",
                )),
        )
        .property(
            "beds",
            integer("Beds (specimens, heaps) per test, default 3", 1, 32),
        )
        .property(
            "first_seed",
            ObjectBuilder::new()
                .schema_type(Type::Integer)
                .minimum(Some(0))
                .description(Some("Seed of the first bed, default 1")),
        )
        .property("shear", object("Settings of the biaxial (shear) test"))
        .property("bevameter", object("Settings of the plate-sinkage test"))
        .property("repose", object("Settings of the angle-of-repose test"))
        .property("density", object("Settings of the density test"))
        .required("test")
        .required("soil")
        .additional_properties(Some(AdditionalProperties::FreeForm(false)))
        .build()
}

/// The file of a job's plot: `<name>.svg`.
pub fn plot_file() -> Object {
    let files: Vec<String> = crate::artefacts::plots::PLOTS
        .iter()
        .map(|p| format!("{p}.svg"))
        .collect();
    ObjectBuilder::new()
        .schema_type(Type::String)
        .enum_values(Some(files))
        .description(Some("The plot's file: `<name>.svg`"))
        .build()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The enums are the lists the service reads: every preset and contact law they name is
    /// accepted by the scenario reader.
    #[test]
    fn every_enumerated_preset_and_contact_law_is_one_the_reader_takes() {
        for name in crate::dem::presets::NAMES {
            assert!(crate::wheel::spec::preset(name).is_ok(), "{name}");
        }
        for law in CONTACT_MODELS {
            let read: Result<crate::dem::params::ContactLaw, _> =
                serde_json::from_value(serde_json::json!(law));
            assert!(read.is_ok(), "{law}");
        }
        assert_eq!(crate::artefacts::plots::PLOTS.len(), plot_file_count());
    }

    fn plot_file_count() -> usize {
        let v = serde_json::to_value(plot_file()).unwrap();
        v["enum"].as_array().unwrap().len()
    }

    #[test]
    fn a_seed_is_documented_over_the_whole_u64_range() {
        let v = serde_json::to_value(seed()).unwrap();
        // kebab-cased by utoipa; the served document spells it `uint64` (`document_json`)
        assert_eq!(v["format"], "u-int64");
        assert_eq!(v["minimum"], 0);
        assert_eq!(v["maximum"].as_u64(), Some(u64::MAX));
    }
}
