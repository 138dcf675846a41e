//! Saved worlds: a compact, versioned binary.
//!
//! Layout: the 8-byte magic `LUGDEMBD`, a little-endian u32 format version, then the world in
//! postcard (serde's compact binary: varints, f64 as 8 little-endian bytes). A file of another
//! version is refused with a message, never misread.

use crate::error::DemError;
use crate::world::World;

/// First bytes of every saved world.
pub const MAGIC: &[u8; 8] = b"LUGDEMBD";
/// Current format version; bump on any change to the saved fields.
pub const VERSION: u32 = 2;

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
    if version != VERSION {
        return Err(DemError::BadSnapshot(format!(
            "format version {version}, this lugdem reads version {VERSION}"
        )));
    }
    postcard::from_bytes(&bytes[12..]).map_err(|e| DemError::BadSnapshot(e.to_string()))
}
