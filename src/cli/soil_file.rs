//! A soil given as `{"file": "soil.json"}` (what `lugdem calibrate` writes), read relative to the
//! file that names it: a rig (`lugdem rig`, `predict`, `bench`) or a soil-test spec
//! (`lugdem soiltest`). One rule for both, [`crate::rig::spec::soil_file`]: the key `file`
//! stands alone and is a path.

use std::path::Path;

use anyhow::{anyhow, Context, Result};
use serde_json::Value;

/// Replaces `soil`, when it names a file, by that file's JSON, read relative to `base`, and says
/// whether it did; any other soil is left as it is (its own reader says what is wrong with it).
pub fn resolve(soil: &mut Value, base: &Path) -> Result<bool> {
    let Some(file) = crate::rig::spec::soil_file(soil).map_err(|e| anyhow!("{e}"))? else {
        return Ok(false);
    };
    let path = base.join(file);
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("`soil.file`: reading {}", path.display()))?;
    *soil = serde_json::from_str(&text)
        .with_context(|| format!("`soil.file`: {} is not JSON", path.display()))?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// A soil file is read relative to the file naming it; a soil without one is untouched; a
    /// file beside other keys, or one that is not there, is refused naming `soil.file`.
    #[test]
    fn a_soil_file_is_read_beside_its_spec_and_a_bad_one_is_refused_by_its_field() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("soil.json"), r#"{"preset": "quick-loose"}"#).unwrap();
        let mut soil = json!({"file": "soil.json"});
        assert!(resolve(&mut soil, dir.path()).unwrap());
        assert_eq!(soil, json!({"preset": "quick-loose"}));
        let mut inline = json!({"preset": "quick-standard"});
        assert!(!resolve(&mut inline, dir.path()).unwrap());
        assert_eq!(inline, json!({"preset": "quick-standard"}));
        for bad in [
            json!({"file": "soil.json", "preset": "quick-standard"}),
            json!({"file": 3}),
            json!({"file": "absent.json"}),
        ] {
            let e = resolve(&mut bad.clone(), dir.path()).unwrap_err();
            assert!(format!("{e:#}").contains("soil.file"), "{e:#}");
        }
    }
}
