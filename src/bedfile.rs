//! Settled beds on disk: the core's versioned binary in a file, and a cache keyed by the bed's spec
//! so that jobs do not pay for settling twice. (The service also shares beds through the store:
//! see `crate::queue::beds`.)

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::dem::{BedSpec, SettleReport, World};

/// Writes `world` to `path` atomically: a temporary file of this process and thread, renamed into
/// place, so that two workers preparing the same bed never write into each other's file.
pub fn save(world: &World, path: &Path) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let tmp = path.with_extension(
        format!(
            "tmp-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        )
        .replace(['(', ')'], ""),
    );
    std::fs::write(&tmp, world.to_bytes()).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("renaming into {}", path.display()))?;
    Ok(())
}

/// Reads a world saved by [`save`].
pub fn load(path: &Path) -> Result<World> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    World::from_bytes(&bytes).with_context(|| format!("loading bed {}", path.display()))
}

/// The key of a spec: SHA-256 (hex) of its canonical JSON. Beds are shared under it in the store.
pub fn spec_key(spec: &BedSpec) -> String {
    use sha2::{Digest, Sha256};
    let json = serde_json::to_vec(spec).expect("spec serialises");
    Sha256::digest(&json)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The cache file of a spec: the first 24 hex digits of its key, under `dir`.
pub fn cache_path(dir: &Path, spec: &BedSpec) -> PathBuf {
    dir.join(format!("bed-{}.bed", &spec_key(spec)[..24]))
}

/// Prepares the bed of `spec`, reporting the settled fraction of its settling time limit (0–1)
/// to `progress`. A callback rather than a bar: the service's workers settle beds too, and only
/// the CLI draws bars (see [`crate::progress::settling`]).
pub fn prepare_with(
    spec: &BedSpec,
    progress: &mut dyn FnMut(f64),
) -> Result<(World, SettleReport)> {
    let limit = spec.settle.max_time_s.max(f64::MIN_POSITIVE);
    Ok(spec.prepare_with_progress(&mut |t| progress((t / limit).clamp(0.0, 1.0)))?)
}

/// Prepares the bed of `spec`, silently.
pub fn prepare(spec: &BedSpec) -> Result<(World, SettleReport)> {
    prepare_with(spec, &mut |_| {})
}

/// The settled bed of `spec` from the cache in `dir`, preparing (with `progress`, as
/// [`prepare_with`]) and caching it if absent.
pub fn cached_with(spec: &BedSpec, dir: &Path, progress: &mut dyn FnMut(f64)) -> Result<World> {
    let path = cache_path(dir, spec);
    if path.exists() {
        if let Ok(world) = load(&path) {
            return Ok(world);
        }
    }
    let (world, _) = prepare_with(spec, progress)?;
    save(&world, &path)?;
    Ok(world)
}

/// The settled bed of `spec` from the cache in `dir`, silently.
pub fn cached(spec: &BedSpec, dir: &Path) -> Result<World> {
    cached_with(spec, dir, &mut |_| {})
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_threads_saving_the_same_bed_both_succeed_and_leave_a_loadable_file() {
        let dir = tempfile::tempdir().unwrap();
        let spec = crate::dem::presets::bed("quick-standard").unwrap();
        let world = World::new(spec.world, &spec.loose_fill().unwrap()).unwrap();
        let path = dir.path().join("bed.bed");
        std::thread::scope(|s| {
            for _ in 0..2 {
                s.spawn(|| {
                    for _ in 0..5 {
                        save(&world, &path).unwrap();
                    }
                });
            }
        });
        assert_eq!(load(&path).unwrap().discs(), world.discs());
        let leftovers = std::fs::read_dir(dir.path()).unwrap().count();
        assert_eq!(leftovers, 1, "no temporary files left behind");
    }
}
