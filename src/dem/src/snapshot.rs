//! Saved worlds: a compact, versioned binary.
//!
//! Layout: the 8-byte magic `LUGDEMBD`, a little-endian u32 format version, then the world in
//! postcard (serde's compact binary: varints, f64 as 8 little-endian bytes). A file of an unknown
//! version is refused with a message, never misread. The world's parameters are written in an
//! explicit layout per version ([`crate::saved_params`]):
//!
//! * version 3 (written): the parameters include `damping_ratio_wall`, the elastic–plastic
//!   `kr_nm_rad` and the `epsd2` rolling model;
//! * version 2 (still read): the same world without them; they load as their defaults, which is
//!   what a version-2 bed was settled with.
//!
//! A loaded world's derived state (the pairs' forces and constants, the neighbour list's reverse
//! index) is rebuilt exactly as a build makes it, so it steps bit for bit like the one saved.

use crate::error::DemError;
use crate::world::World;

/// First bytes of every saved world.
pub const MAGIC: &[u8; 8] = b"LUGDEMBD";
/// Newest format version; bump on any change to the saved fields. A world without a bond is
/// still written as version 3 ([`crate::saved_params`]).
pub const VERSION: u32 = 4;
/// Oldest version still read.
pub const OLDEST_READ: u32 = 2;

/// `world` as bytes, in the current format version.
pub fn save(world: &World) -> Vec<u8> {
    let mut out = Vec::with_capacity(64 * world.discs().len() + 64 * world.neighbour_pairs() + 64);
    out.extend_from_slice(MAGIC);
    let version = crate::saved_params::version_of(world.params());
    out.extend_from_slice(&version.to_le_bytes());
    // serialising plain data into a Vec cannot fail
    let body = crate::saved_params::encoding(version, || postcard::to_stdvec(world));
    out.extend_from_slice(&body.expect("world serialises"));
    out
}

/// A world from [`save`]'s bytes, of any version from [`OLDEST_READ`] to [`VERSION`].
pub fn load(bytes: &[u8]) -> Result<World, DemError> {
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
    let world: World = crate::saved_params::decoding(version, || {
        postcard::from_bytes(&bytes[12..]).map_err(|e| DemError::BadSnapshot(e.to_string()))
    })?;
    world.restored()
}
