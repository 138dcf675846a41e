//! Saved worlds: a compact, versioned binary.
//!
//! Layout: the 8-byte magic `LUGDEMBD`, a little-endian u32 format version, then the world in
//! postcard (serde's compact binary: varints, f64 as 8 little-endian bytes). A file of an unknown
//! version is refused with a message, never misread.
//!
//! Postcard is not self-describing: a field that JSON leaves out when it is `None` (so that a
//! default scenario's JSON, and with it its hash, does not change) must still be written here, or
//! the reader loses its place. The world's parameters are therefore saved through an explicit
//! layout ([`params_layout`]) in which every optional field is written as an option.
//!
//! * Version 3 (written): the parameters include `damping_ratio_wall`, the elastic–plastic
//!   `kr_nm_rad` and the `epsd2` rolling model.
//! * Version 2 (still read): the same world without them; they load as their defaults, which is
//!   what a version-2 bed was settled with.

use std::cell::Cell;

use crate::error::DemError;
use crate::world::World;

/// First bytes of every saved world.
pub const MAGIC: &[u8; 8] = b"LUGDEMBD";
/// Current format version; bump on any change to the saved fields.
pub const VERSION: u32 = 3;
/// Oldest version still read.
pub const OLDEST_READ: u32 = 2;

thread_local! {
    /// The version being decoded on this thread: the parameter layout depends on it, and serde
    /// gives a field's deserializer no other context. Postcard decodes on the calling thread.
    static DECODING: Cell<u32> = const { Cell::new(VERSION) };
}

pub(crate) fn encode(world: &World) -> Vec<u8> {
    let mut out = Vec::with_capacity(64 * world.discs().len() + 64 * world.neighbour_pairs() + 64);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    // serialising plain data into a Vec cannot fail
    out.extend_from_slice(&postcard::to_stdvec(world).expect("world serialises"));
    out
}

pub(crate) fn decode(bytes: &[u8]) -> Result<World, DemError> {
    if bytes.len() < 12 || &bytes[..8] != MAGIC {
        return Err(DemError::BadSnapshot(
            "not a lugdem bed file (bad magic)".into(),
        ));
    }
    let version = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
    if !(OLDEST_READ..=VERSION).contains(&version) {
        return Err(DemError::BadSnapshot(format!(
            "format version {version}, this lugdem reads versions {OLDEST_READ} to {VERSION}"
        )));
    }
    let previous = DECODING.replace(version);
    let out = postcard::from_bytes(&bytes[12..]).map_err(|e| DemError::BadSnapshot(e.to_string()));
    DECODING.set(previous);
    out
}

/// The saved layout of [`crate::WorldParams`], per format version (see the module docs).
pub(crate) mod params_layout {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use super::DECODING;
    use crate::params::{ContactLaw, ContactParams, RollingResistance};
    use crate::walls::Bin;
    use crate::world::WorldParams;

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
                    RollingV3::ConstantTorque { mu_r } => {
                        RollingResistance::ConstantTorque { mu_r }
                    }
                    RollingV3::ElasticPlastic { mu_r, kr_nm_rad } => {
                        RollingResistance::ElasticPlastic { mu_r, kr_nm_rad }
                    }
                    RollingV3::Epsd2 { mu_r } => RollingResistance::Epsd2 { mu_r },
                },
            }
        }
    }

    impl From<ContactV2> for ContactParams {
        fn from(c: ContactV2) -> ContactParams {
            ContactParams {
                law: c.law,
                tension_ratio: c.tension_ratio,
                tangential_ratio: c.tangential_ratio,
                damping_ratio: c.damping_ratio,
                damping_ratio_wall: None,
                friction_disc: c.friction_disc,
                friction_wall: c.friction_wall,
                rolling: match c.rolling {
                    RollingV2::Off => RollingResistance::Off,
                    RollingV2::ConstantTorque { mu_r } => {
                        RollingResistance::ConstantTorque { mu_r }
                    }
                    RollingV2::ElasticPlastic { mu_r } => RollingResistance::ElasticPlastic {
                        mu_r,
                        kr_nm_rad: None,
                    },
                },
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
        Params {
            bin: p.bin,
            thickness_m: p.thickness_m,
            gravity_m_s2: p.gravity_m_s2,
            time_step_s: p.time_step_s,
            contact,
            skin_fraction: p.skin_fraction,
            sort_every: p.sort_every,
        }
        .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<WorldParams, D::Error> {
        Ok(if DECODING.get() == 2 {
            Params::<ContactV2>::deserialize(d)?.map(ContactParams::from)
        } else {
            Params::<ContactV3>::deserialize(d)?.map(ContactParams::from)
        }
        .into())
    }
}
