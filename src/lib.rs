//! # lugdem: lug cross-section design exploration
//!
//! A 2D discrete-element model of a lugged wheel driven over a soil bin (Oida & Ohkubo's modified
//! contact law with its tension spring for adhesion), and the service around it. The layers, each
//! knowing only those below it:
//!
//! * [`dem`] (the member package `lugdem-dem` under `src/dem/`): discs, contact laws, neighbour
//!   search, integration; pure, no IO;
//! * [`wheel`]: lug sections, the wheel pass and what it measures, scenarios and their bounds;
//! * [`figures`]: the one table of the figures a run yields (key, store column, unit, direction);
//! * [`soiltest`], [`calibrate`]: virtual lab tests of the disc bed, and its calibration to a
//!   soil's lab sheet;
//! * [`compare`], [`optimise`], [`diagnosis`]: the statistics of lug comparisons, the search for a
//!   better section, and the sim-to-real gap diagnosis;
//! * [`render`], [`artefacts`], [`bedfile`]: plots, VTK, reports and files written from results;
//! * [`store`] (SQLite or PostgreSQL via sqlx), [`queue`] (workers, leases), [`api`] (axum) and
//!   [`cli`] (clap): the edges, and [`strict_json`], the reader that refuses unknown keys by path.

pub use lugdem_model::{
    artefacts, bedfile, calibrate, compare, dem, diagnosis, digest, figures, optimise, render, rig,
    soiltest, strict_json, wheel,
};

pub mod api;
pub mod cli;
pub mod queue;
pub mod store;
