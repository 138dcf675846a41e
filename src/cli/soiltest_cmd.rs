//! `lugdem soiltest SPEC --test shear|bevameter|repose|density --out DIR`: a virtual soil test of
//! the disc bed, with its result files ([`crate::artefacts::soiltest`]). A test that ran but
//! failed one of its own checks is a result: its files are written, one line per problem says
//! what, and the exit code is 0. A refused spec writes nothing and exits 1, naming the field.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde_json::Value;

use crate::artefacts::soiltest::soiltest_files;
use crate::bedfile;
use crate::cli::progress;
use crate::soiltest::{self, Outcome, SoilTestSpec, TestKind};

/// The tests, as the command line names them.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Test {
    /// Biaxial compression at each confinement: Mohr–Coulomb φ and c, peak and critical state.
    Shear,
    /// Plate sinkage: p(z) and Bekker's k and n.
    Bevameter,
    /// Angle of repose of a heap from a lifted container.
    Repose,
    /// Packing fraction, porosity and bulk density of the settled bed.
    Density,
}

impl From<Test> for TestKind {
    fn from(t: Test) -> TestKind {
        match t {
            Test::Shear => TestKind::Shear,
            Test::Bevameter => TestKind::Bevameter,
            Test::Repose => TestKind::Repose,
            Test::Density => TestKind::Density,
        }
    }
}

/// Arguments of `lugdem soiltest`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The spec: a JSON file, or the JSON itself, e.g. '{"soil": "quick-standard", "beds": 3}'.
    spec: String,
    /// Which test to run.
    #[arg(long, value_enum)]
    test: Test,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Directory caching settled beds (the bevameter and density tests' beds).
    #[arg(long, env = "LUGDEM_CACHE_DIR", default_value = "target/lugdem-cache")]
    cache: PathBuf,
}

/// A spec from a file, or inline JSON (an argument starting with `{`). A soil
/// `{"file": "soil.json"}` (what `lugdem calibrate` writes) is read relative to the spec file, or
/// to the working directory for an inline spec, as `lugdem rig` reads a rig's soil.
pub fn read_spec(arg: &str) -> Result<SoilTestSpec> {
    let (text, base, within) = if arg.trim_start().starts_with('{') {
        (
            arg.to_string(),
            Path::new("."),
            "the spec given on the command line".to_string(),
        )
    } else {
        let text = std::fs::read_to_string(arg).with_context(|| format!("reading {arg}"))?;
        let base = Path::new(arg).parent().unwrap_or(Path::new("."));
        (text, base, arg.to_string())
    };
    let text = with_soil_file(&text, base).with_context(|| format!("in {within}"))?;
    SoilTestSpec::parse(&text).with_context(|| format!("in {within}"))
}

/// `text` with a soil `{"file": …}` replaced by that file's JSON, read relative to `base`; any
/// other text as it is (the spec's parser says what is wrong with it).
fn with_soil_file(text: &str, base: &Path) -> Result<String> {
    let Ok(Value::Object(mut spec)) = serde_json::from_str::<Value>(text) else {
        return Ok(text.to_string());
    };
    let resolved = match spec.get_mut("soil") {
        Some(soil) => crate::cli::soil_file::resolve(soil, base)?,
        None => false,
    };
    // a spec without a soil file is handed on as written, so its reader's messages point into
    // the text the user wrote
    Ok(if resolved {
        Value::Object(spec).to_string()
    } else {
        text.to_string()
    })
}

pub fn run(args: Args) -> Result<()> {
    let spec = read_spec(&args.spec)?;
    let test = TestKind::from(args.test);
    let pb = progress::bar(1000, test.name());
    let cache = args.cache.clone();
    let beds = move |bed: &crate::dem::BedSpec| -> Result<crate::dem::World, soiltest::BedError> {
        Ok(bedfile::cached(bed, &cache)?)
    };
    // on a rayon thread: the beds run in parallel and each step's loops need the pool
    let result = crate::dem::on_pool(|| {
        soiltest::run(test, &spec, &beds, &|f| {
            pb.set_position((f * 1000.0) as u64);
            true
        })
    });
    pb.finish_and_clear();
    let result = result?;
    for (name, text) in soiltest_files(&result)? {
        let p = args.out.join(&name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("creating {}", parent.display()))?;
        }
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
    }
    summary(&result)?;
    for p in &result.problems {
        outln!("not valid: {p}")?;
    }
    Ok(())
}

/// One line of the test's figures, each with its 95 % interval over beds and n.
fn summary(r: &soiltest::SoilTestResult) -> Result<()> {
    let f = |o: &soiltest::over_beds::OverBeds, digits: usize| match o.ci95 {
        Some(h) => format!("{:.*} ± {:.*}", digits, o.mean, digits, h),
        None => format!("{:.*}", digits, o.mean),
    };
    let line = match &r.outcome {
        Outcome::Shear(s) => format!(
            "peak φ {}° c {} Pa; critical state φ {}° c {} Pa",
            f(&s.peak.friction_angle_deg, 1),
            f(&s.peak.cohesion_pa, 0),
            f(&s.critical.friction_angle_deg, 1),
            f(&s.critical.cohesion_pa, 0)
        ),
        Outcome::Bevameter(b) => format!(
            "Bekker k {} Pa/m^n, n {}; p at half the sinkage {} Pa (plate {} m, slice {} m)",
            f(&b.k_pa_per_m_n, 0),
            f(&b.n, 3),
            f(&b.pressure_at_half_sinkage_pa, 0),
            b.settings.plate_width_m,
            b.slice_thickness_m
        ),
        Outcome::Repose(h) => format!(
            "angle of repose {}°, heap {} m high",
            f(&h.angle_deg, 1),
            f(&h.heap_height_m, 4)
        ),
        Outcome::Density(d) => format!(
            "packing fraction {}, porosity {}, slice bulk density {} kg/m³ (slice {} m)",
            f(&d.packing_fraction, 4),
            f(&d.porosity, 4),
            f(&d.bulk_density_kg_m3, 0),
            d.slice_thickness_m
        ),
    };
    outln!(
        "{line}  [95 % intervals over {} beds; {}; {:.1} s]",
        r.beds,
        if r.valid { "valid" } else { "NOT valid" },
        r.wall_s
    )?;
    Ok(())
}
