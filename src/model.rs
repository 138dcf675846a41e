//! # lugdem-model: the model above the DEM core
//!
//! Everything lugdem computes, without the service around it (see the `lugdem` crate's docs for
//! the layers):
//!
//! * [`dem`] (the member package `lugdem-dem` under `src/dem/`): discs, contact laws, neighbour
//!   search, integration; pure, no IO;
//! * [`wheel`]: lug sections, the wheel pass and what it measures, scenarios and their bounds;
//! * [`figures`]: the one table of the figures a run yields (key, store column, unit, direction);
//! * [`soiltest`], [`calibrate`], [`rig`]: virtual lab tests of the disc bed, its calibration to a
//!   soil's lab sheet, and a real testbed's wheel as a 2D slice;
//! * [`compare`], [`optimise`], [`diagnosis`]: the statistics of lug comparisons, the search for a
//!   better section, and the sim-to-real gap diagnosis;
//! * [`render`], [`artefacts`], [`bedfile`]: plots, VTK, reports and files written from results,
//!   and settled beds as files;
//! * [`strict_json`]: the reader that refuses unknown keys by path; [`digest`]: content hashes.
//!
//! A package of its own so that the dev profile builds it optimised (its passes are the test
//! suite's time) while the service above it, whose async code costs the optimiser most and runs
//! least, builds unoptimised.

pub use lugdem_dem as dem;

pub mod artefacts;
pub mod bedfile;
pub mod calibrate;
pub mod compare;
pub mod diagnosis;
pub mod digest;
pub mod figures;
pub mod optimise;
pub mod render;
pub mod rig;
pub mod soiltest;
pub mod strict_json;
pub mod wheel;
