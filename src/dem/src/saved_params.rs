//! The saved layout of [`crate::WorldParams`], per format version of [`crate::snapshot`].
//!
//! Postcard is not self-describing: a field that JSON leaves out when it is `None` (so that a
//! default scenario's JSON, and with it its hash, does not change) must still be written in a
//! saved world, or the reader loses its place. The parameters are therefore saved through this
//! explicit layout, in which every optional field is written as an option, and read by the layout
//! of the version being decoded ([`decoding`]).
//!
//! * Version 4: version 3's parameters and the bond stress `bond_pa`. Written only for a world
//!   with a bond, so that every bed without one keeps its version-3 bytes.
//! * Version 3: the parameters include `damping_ratio_wall`, the elastic–plastic `kr_nm_rad` and
//!   the `epsd2` rolling model.
//! * Version 2: the same without them; they load as their defaults, which is what a version-2 bed
//!   was settled with.

use std::cell::Cell;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::params::{ContactLaw, ContactParams, RollingResistance};
use crate::walls::Bin;
use crate::world_params::WorldParams;

/// The layout of a world being read outside [`decoding`]: the newest.
const NEWEST: u32 = u32::MAX;

thread_local! {
    /// The version being decoded on this thread: the parameter layout depends on it, and serde
    /// gives a field's deserializer no other context. Postcard decodes on the calling thread.
    static DECODING: Cell<u32> = const { Cell::new(NEWEST) };
}

thread_local! {
    /// The version being encoded on this thread ([`encoding`]); outside it, the newest layout.
    static ENCODING: Cell<u32> = const { Cell::new(NEWEST) };
}

/// Runs `encode` with the parameters written in the layout of format `version`.
pub(crate) fn encoding<T>(version: u32, encode: impl FnOnce() -> T) -> T {
    let previous = ENCODING.replace(version);
    let out = encode();
    ENCODING.set(previous);
    out
}

/// Runs `decode` with the parameters read in the layout of format `version`.
pub(crate) fn decoding<T>(version: u32, decode: impl FnOnce() -> T) -> T {
    let previous = DECODING.replace(version);
    let out = decode();
    DECODING.set(previous);
    out
}

#[derive(Serialize, Deserialize)]
struct Params<C> {
    bin: Bin,
    thickness_m: f64,
    gravity_m_s2: f64,
    time_step_s: f64,
    contact: C,
    skin_fraction: f64,
    sort_every: u32,
}

#[derive(Serialize, Deserialize)]
struct ContactV3 {
    law: ContactLaw,
    tension_ratio: f64,
    tangential_ratio: f64,
    damping_ratio: f64,
    friction_disc: f64,
    friction_wall: f64,
    rolling: RollingV3,
    damping_ratio_wall: Option<f64>,
}

#[derive(Serialize, Deserialize)]
struct ContactV4 {
    v3: ContactV3,
    bond_pa: f64,
}

#[derive(Serialize, Deserialize)]
enum RollingV3 {
    Off,
    ConstantTorque { mu_r: f64 },
    ElasticPlastic { mu_r: f64, kr_nm_rad: Option<f64> },
    Epsd2 { mu_r: f64 },
}

#[derive(Deserialize)]
struct ContactV2 {
    law: ContactLaw,
    tension_ratio: f64,
    tangential_ratio: f64,
    damping_ratio: f64,
    friction_disc: f64,
    friction_wall: f64,
    rolling: RollingV2,
}

#[derive(Deserialize)]
enum RollingV2 {
    Off,
    ConstantTorque { mu_r: f64 },
    ElasticPlastic { mu_r: f64 },
}

impl<C> Params<C> {
    fn map<D>(self, f: impl FnOnce(C) -> D) -> Params<D> {
        Params {
            bin: self.bin,
            thickness_m: self.thickness_m,
            gravity_m_s2: self.gravity_m_s2,
            time_step_s: self.time_step_s,
            contact: f(self.contact),
            skin_fraction: self.skin_fraction,
            sort_every: self.sort_every,
        }
    }
}

impl From<Params<ContactParams>> for WorldParams {
    fn from(p: Params<ContactParams>) -> WorldParams {
        WorldParams {
            bin: p.bin,
            thickness_m: p.thickness_m,
            gravity_m_s2: p.gravity_m_s2,
            time_step_s: p.time_step_s,
            contact: p.contact,
            skin_fraction: p.skin_fraction,
            sort_every: p.sort_every,
        }
    }
}

impl From<ContactV3> for ContactParams {
    fn from(c: ContactV3) -> ContactParams {
        ContactParams {
            law: c.law,
            tension_ratio: c.tension_ratio,
            tangential_ratio: c.tangential_ratio,
            damping_ratio: c.damping_ratio,
            damping_ratio_wall: c.damping_ratio_wall,
            friction_disc: c.friction_disc,
            friction_wall: c.friction_wall,
            rolling: match c.rolling {
                RollingV3::Off => RollingResistance::Off,
                RollingV3::ConstantTorque { mu_r } => RollingResistance::ConstantTorque { mu_r },
                RollingV3::ElasticPlastic { mu_r, kr_nm_rad } => {
                    RollingResistance::ElasticPlastic { mu_r, kr_nm_rad }
                }
                RollingV3::Epsd2 { mu_r } => RollingResistance::Epsd2 { mu_r },
            },
            bond_pa: 0.0,
        }
    }
}

impl From<ContactV4> for ContactParams {
    fn from(c: ContactV4) -> ContactParams {
        ContactParams {
            bond_pa: c.bond_pa,
            ..ContactParams::from(c.v3)
        }
    }
}

/// The format version `p` is saved in: 4 with a bond, else 3 (module docs).
pub(crate) fn version_of(p: &WorldParams) -> u32 {
    if p.contact.bond_pa != 0.0 {
        4
    } else {
        3
    }
}

impl From<ContactV2> for ContactV3 {
    /// A version-2 contact is a version-3 one with the fields version 3 added at their defaults.
    fn from(c: ContactV2) -> ContactV3 {
        ContactV3 {
            law: c.law,
            tension_ratio: c.tension_ratio,
            tangential_ratio: c.tangential_ratio,
            damping_ratio: c.damping_ratio,
            friction_disc: c.friction_disc,
            friction_wall: c.friction_wall,
            rolling: match c.rolling {
                RollingV2::Off => RollingV3::Off,
                RollingV2::ConstantTorque { mu_r } => RollingV3::ConstantTorque { mu_r },
                RollingV2::ElasticPlastic { mu_r } => RollingV3::ElasticPlastic {
                    mu_r,
                    kr_nm_rad: None,
                },
            },
            damping_ratio_wall: None,
        }
    }
}

pub fn serialize<S: Serializer>(p: &WorldParams, s: S) -> Result<S::Ok, S::Error> {
    let c = &p.contact;
    let contact = ContactV3 {
        law: c.law,
        tension_ratio: c.tension_ratio,
        tangential_ratio: c.tangential_ratio,
        damping_ratio: c.damping_ratio,
        friction_disc: c.friction_disc,
        friction_wall: c.friction_wall,
        rolling: match c.rolling {
            RollingResistance::Off => RollingV3::Off,
            RollingResistance::ConstantTorque { mu_r } => RollingV3::ConstantTorque { mu_r },
            RollingResistance::ElasticPlastic { mu_r, kr_nm_rad } => {
                RollingV3::ElasticPlastic { mu_r, kr_nm_rad }
            }
            RollingResistance::Epsd2 { mu_r } => RollingV3::Epsd2 { mu_r },
        },
        damping_ratio_wall: c.damping_ratio_wall,
    };
    let params = Params {
        bin: p.bin,
        thickness_m: p.thickness_m,
        gravity_m_s2: p.gravity_m_s2,
        time_step_s: p.time_step_s,
        contact,
        skin_fraction: p.skin_fraction,
        sort_every: p.sort_every,
    };
    if ENCODING.get() != 3 {
        params
            .map(|v3| ContactV4 {
                v3,
                bond_pa: c.bond_pa,
            })
            .serialize(s)
    } else {
        params.serialize(s)
    }
}

pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<WorldParams, D::Error> {
    Ok(match DECODING.get() {
        2 => Params::<ContactV2>::deserialize(d)?.map(|c| ContactParams::from(ContactV3::from(c))),
        3 => Params::<ContactV3>::deserialize(d)?.map(ContactParams::from),
        _ => Params::<ContactV4>::deserialize(d)?.map(ContactParams::from),
    }
    .into())
}
