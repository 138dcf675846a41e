//! # lugdem-dem: the pure 2D discrete-element core of lugdem
//!
//! Discs (2D, with an out-of-plane thickness) in a soil bin, with the conventional linear
//! spring–dashpot contact law and Oida & Ohkubo's modified law whose tension spring represents soil
//! adhesion. Plain data in, plain data out: no IO, no async, no clock.
//!
//! * [`contact`]: the contact laws and their equations;
//! * [`world`]: the time step, parallel and deterministic;
//! * [`neighbour`]: the cell grid and Verlet list;
//! * [`pair_kernel`]: the disc–disc force of every listed pair, scalar or AVX2 (bitwise equal);
//! * [`bed`]: filling and settling a bed, and measuring it;
//! * [`presets`]: the seed's soils;
//! * [`boundary`]: how a rigid body (the wheel) joins the step;
//! * [`sleep`]: discs at rest far from the wheel left out of the step (off by default);
//! * [`rig`]: the moving boxes and rough base of virtual laboratory tests.
//!
//! SI units throughout.

pub mod bed;
pub mod boundary;
pub mod contact;
pub mod disc;
pub mod error;
pub mod neighbour;
pub mod pair_kernel;
pub mod parallel;
pub mod params;
pub mod presets;
pub mod profile;
pub mod rig;
mod saved_params;
pub mod sleep;
pub mod snapshot;
pub mod walls;
pub mod world;
pub mod world_params;

pub use bed::{BedSpec, SettleParams, SettleReport};
pub use boundary::{BodyHistory, Boundary, NoBoundary};
pub use disc::{Disc, DiscInit};
pub use error::DemError;
pub use params::{ContactLaw, ContactParams, RollingResistance};
pub use profile::DepthProfile;
pub use sleep::{DiscSteps, SleepRule};
pub use walls::Bin;
pub use world::{on_pool, ContactStats, WallReactions, World};
pub use world_params::WorldParams;
