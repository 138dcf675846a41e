//! `lugdem rig RIG.json --out DIR`: a testbed as 2D slice scenarios, one spec per wheel and
//! operating point, with the slice's scaling and sizes printed and written (`slice.json`);
//! `--check-domain` runs the convergence check of the bin's length and the bed's depth.
//!
//! `lugdem predict RIG.json [--data DATA.csv] --out DIR`: the rig's drawbar pull, torque and
//! sinkage against slip for the lugged and the smooth wheel with 95 % prediction intervals over
//! `--beds` beds, against the measured points when given; with `--fit path=v1,v2,…` the two-step
//! protocol (calibrate on the smooth wheel, predict the lugged one); with `--calibration
//! calibration.json` the intervals carry the calibrated parameters' uncertainty too
//! ([`crate::rig::propagate`]).
//!
//! A rig's soil `{"file": "soil.json"}` (what `lugdem calibrate` writes) is read relative to the
//! rig file.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use anyhow::{anyhow, Context, Result};
use serde_json::{json, Value};

use crate::bedfile;
use crate::cli::{pass_cache, progress};
use crate::dem::World;
use crate::rig::data::MeasuredSet;
use crate::rig::predict::{predict, Band, Outcome, PassFigures, Predicted, Simulator};
use crate::rig::propagate::{from_calibration, propagate, Contribution, Uncertain};
use crate::rig::report::{compare, plots, predicted_csv, Report};
use crate::rig::sizing::Domain;
use crate::rig::two_step::{two_step, Search};
use crate::rig::{Rig, RigSlice, WheelKind};
use crate::wheel::cost::Ceilings;
use crate::wheel::run;
use crate::wheel::spec::Scenario;

/// Arguments of `lugdem rig`.
#[derive(Debug, clap::Args)]
pub struct RigArgs {
    /// The rig description (JSON).
    rig: PathBuf,
    /// Output directory: slice.json and one scenario spec per wheel and operating point.
    #[arg(long)]
    out: PathBuf,
    /// Run the convergence check: the bin's length and the bed's depth doubled in turn, at one
    /// point, on `--beds` paired beds each.
    #[arg(long)]
    check_domain: bool,
    /// Beds per domain of the convergence check.
    #[arg(long, default_value_t = 3)]
    beds: usize,
    /// Directory caching settled beds.
    #[arg(long, env = "LUGDEM_CACHE_DIR", default_value = "target/lugdem-cache")]
    cache: PathBuf,
}

/// Arguments of `lugdem predict`.
#[derive(Debug, clap::Args)]
pub struct PredictArgs {
    /// The rig description (JSON).
    rig: PathBuf,
    /// Measured points (CSV: wheel,slip,drawbar_pull_n,torque_nm,sinkage_m); the rig runs at
    /// their slips.
    #[arg(long)]
    data: Option<PathBuf>,
    /// Output directory: predicted.csv, comparison.csv, report.json, drawbar_pull.svg,
    /// sinkage.svg.
    #[arg(long)]
    out: PathBuf,
    /// Beds per point (the prediction interval needs at least 2).
    #[arg(long, default_value_t = 3)]
    beds: usize,
    /// The two-step protocol: a soil parameter and its candidates, e.g.
    /// `contact.friction_disc=0.3,0.5,0.7` (needs --data with smooth-wheel points).
    #[arg(long)]
    fit: Option<String>,
    /// A calibration (calibration.json of `lugdem calibrate`) whose parameters' 95 % intervals
    /// the prediction intervals carry beside the bed scatter: each parameter runs every point at
    /// both ends of its interval on the same beds (three times the passes for one parameter).
    /// Not with `--fit`, whose refit of a soil parameter it would not carry through.
    #[arg(long, conflicts_with = "fit")]
    calibration: Option<PathBuf>,
    /// Directory caching settled beds.
    #[arg(long, env = "LUGDEM_CACHE_DIR", default_value = "target/lugdem-cache")]
    cache: PathBuf,
}

/// Reads a rig file, its soil file (if it names one) relative to it.
pub fn read_rig(path: &Path) -> Result<Rig> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{} is not JSON", path.display()))?;
    let mut rig: Rig = crate::strict_json::from_value(value)
        .map_err(|e| anyhow!("in {}: `{}`: {}", path.display(), e.path(), e.message()))?;
    crate::cli::soil_file::resolve(&mut rig.soil, path.parent().unwrap_or(Path::new(".")))
        .with_context(|| format!("in {}", path.display()))?;
    rig.validate()
        .map_err(|e| anyhow!("in {}: {e}", path.display()))?;
    Ok(rig)
}

/// A point's scenario as the spec reader takes it (`lugdem run`, the service): the wheel's mode
/// with only its own quantity, since the reader refuses a slip-mode spec that also names a pull
/// (or a pull-mode one a slip) rather than silently ignore one of them.
fn as_read(scenario: &crate::wheel::spec::Scenario) -> Result<Value> {
    let mut value = serde_json::to_value(scenario)?;
    if let Some(wheel) = value.get_mut("wheel").and_then(Value::as_object_mut) {
        let idle = match wheel.get("mode").and_then(Value::as_str) {
            Some("slip") => "pull_n",
            _ => "slip",
        };
        wheel.remove(idle);
    }
    Ok(value)
}

pub fn run_rig(args: RigArgs) -> Result<()> {
    let rig = read_rig(&args.rig)?;
    let slice = RigSlice::new(&rig).map_err(|e| anyhow!("in {}: {e}", args.rig.display()))?;
    slice
        .check_time_step()
        .map_err(|e| anyhow!("in {}: {e}", args.rig.display()))?;
    for line in slice.describe() {
        outln!("{line}")?;
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    for p in &slice.points {
        let path = args.out.join(format!("{}.json", p.label));
        std::fs::write(&path, serde_json::to_string_pretty(&as_read(&p.scenario)?)?)
            .with_context(|| format!("writing {}", path.display()))?;
        outln!("{}", path.display())?;
    }
    let summary = json!({
        "slice": slice.slice,
        "rig_per_slice": slice.slice.rig_per_slice(),
        "scaling": slice.slice.statement(),
        "sizing": slice.sizing,
        "time_step_s": slice.time_step_s,
        "specs": slice.points.iter().map(|p| format!("{}.json", p.label)).collect::<Vec<_>>(),
    });
    std::fs::write(
        args.out.join("slice.json"),
        serde_json::to_string_pretty(&summary)?,
    )?;
    if args.check_domain {
        check_domain(&rig, args.beds, &args.cache, &args.out)?;
    }
    Ok(())
}

/// The convergence check: the rig's first point of its lugged wheel (the smooth one without
/// grousers) on the sized domain, with the length doubled, and with the depth doubled, on the
/// same `beds` seeds; each doubling should move the drawbar pull and the sinkage by less than
/// their bed-to-bed standard deviation on the sized domain.
fn check_domain(rig: &Rig, beds: usize, cache: &Path, out: &Path) -> Result<()> {
    let sim = DemRig::new(cache);
    let mut lines = Vec::new();
    let mut reference: Option<(Band, Band)> = None;
    for (name, length, depth) in [
        ("sized", 1.0, 1.0),
        ("length ×2", 2.0, 1.0),
        ("depth ×2", 1.0, 2.0),
    ] {
        let mut slice = RigSlice::with_domain(rig, Domain { length, depth }, &Ceilings::DEFAULT)
            .map_err(|e| anyhow!("the convergence check's {name} domain: {e}"))?;
        slice.points.truncate(1);
        let p = &predict(&slice, beds, &sim).map_err(|e| anyhow!("{e}"))?[0];
        let (dp, z) = (p.drawbar_pull_n, p.sinkage_m);
        let verdict = match &reference {
            None => "the reference".to_string(),
            Some((a, b)) => {
                let (moved_dp, moved_z) = ((dp.mean - a.mean).abs(), (z.mean - b.mean).abs());
                let within = |m: f64, sd: Option<f64>| sd.is_some_and(|s| m < s);
                format!(
                    "drawbar pull moved {moved_dp:.3} N (bed-to-bed sd {:.3} N), sinkage {:.2} mm \
                     (sd {:.2} mm): {}",
                    a.sd.unwrap_or(f64::NAN),
                    moved_z * 1e3,
                    b.sd.unwrap_or(f64::NAN) * 1e3,
                    if within(moved_dp, a.sd) && within(moved_z, b.sd) {
                        "within the scatter"
                    } else {
                        "NOT within the scatter: the domain is too small"
                    }
                )
            }
        };
        reference.get_or_insert((dp, z));
        let line = format!(
            "{name}: bin {:.3} m × bed {:.3} m, {}: drawbar pull {:.3} N, sinkage {:.2} mm over {} \
             beds; {verdict}",
            slice.sizing.bin_length_m,
            slice.sizing.bed_depth_m,
            slice.points[0].label,
            dp.mean,
            z.mean * 1e3,
            dp.n
        );
        outln!("{line}")?;
        lines.push(line);
    }
    std::fs::write(out.join("domain_check.txt"), lines.join("\n") + "\n")?;
    Ok(())
}

pub fn run_predict(args: PredictArgs) -> Result<()> {
    let rig = read_rig(&args.rig)?;
    let data = match &args.data {
        Some(p) => Some(
            MeasuredSet::from_csv(
                &std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?,
            )
            .map_err(|e| anyhow!("in {}: {e}", p.display()))?,
        ),
        None => None,
    };
    let uncertain = match &args.calibration {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            let json: Value = serde_json::from_str(&text)
                .with_context(|| format!("{} is not JSON", p.display()))?;
            from_calibration(&json).map_err(|e| anyhow!("in {}: {e}", p.display()))?
        }
        None => Vec::new(),
    };
    let planned = planned_passes(
        &rig,
        data.as_ref(),
        args.fit.as_deref(),
        args.beds,
        &uncertain,
    );
    let sim = DemRig::new(&args.cache).with_passes(planned);
    std::fs::create_dir_all(&args.out)?;
    let title = rig.name.clone().unwrap_or_else(|| "rig".into());
    let outcome = predict_rig(
        &rig,
        data.as_ref(),
        args.fit.as_deref(),
        args.beds,
        &uncertain,
        &sim,
    );
    sim.finish();
    let outcome = outcome?;
    for line in outcome.lines(&rig)? {
        outln!("{line}")?;
    }
    let (run, kept) = sim.counts();
    outln!(
        "{run} passes run, {kept} from the pass cache ({})",
        args.cache.join("passes").display()
    )?;
    outcome.write(&args.out, data.as_ref(), &title)?;
    Ok(())
}

/// The passes [`predict_rig`] runs: every point on every bed; with a calibration, again at both
/// ends of each parameter's interval; with a fit, the points before it, the smooth wheel's at
/// every candidate and the lugged wheel's after it. Where the request is refused, 0 (the refusal
/// comes from [`predict_rig`] itself).
fn planned_passes(
    rig: &Rig,
    data: Option<&MeasuredSet>,
    fit: Option<&str>,
    beds: usize,
    uncertain: &[Uncertain],
) -> u64 {
    let rig = match data {
        Some(d) => crate::rig::two_step::at_measured_slips(rig, d),
        None => rig.clone(),
    };
    let Ok(slice) = RigSlice::new(&rig) else {
        return 0;
    };
    let count = |w: WheelKind| slice.points.iter().filter(|p| p.wheel == w).count();
    let points = slice.points.len();
    let per_bed = match fit.map(Search::parse) {
        Some(Ok(search)) => {
            points + search.values.len() * count(WheelKind::Smooth) + count(WheelKind::Lugged)
        }
        Some(Err(_)) => 0,
        None => points * (1 + 2 * uncertain.len()),
    };
    (per_bed * beds) as u64
}

/// What `lugdem predict` found.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PredictOutcome {
    /// The predictions (after the fit, with one).
    pub predicted: Vec<Predicted>,
    /// Against the data (after the fit, with one).
    pub report: Option<Report>,
    /// The two-step protocol, with a fit.
    pub two_step: Option<crate::rig::two_step::TwoStep>,
    /// Per point, what each calibrated parameter's interval adds ([`crate::rig::propagate`]);
    /// empty when no calibration was carried in.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub calibration_parts: Vec<Vec<Contribution>>,
}

/// Predicts `rig` (at the data's slips when there is data), with the two-step protocol when
/// `fit` is given, and the calibration's parameter intervals `uncertain` carried into the
/// bands when there are any.
pub fn predict_rig(
    rig: &Rig,
    data: Option<&MeasuredSet>,
    fit: Option<&str>,
    beds: usize,
    uncertain: &[Uncertain],
    sim: &dyn Simulator,
) -> Result<PredictOutcome> {
    match (fit, data) {
        (Some(_), _) if !uncertain.is_empty() => Err(anyhow!(
            "--calibration with --fit: the two-step protocol refits a soil parameter on the \
             smooth wheel, and carrying the first calibration's intervals through that refit is \
             not built; give one of them"
        )),
        (Some(fit), Some(data)) => {
            let search = Search::parse(fit).map_err(|e| anyhow!("{e}"))?;
            let t = two_step(rig, data, &search, beds, sim).map_err(|e| anyhow!("{e}"))?;
            Ok(PredictOutcome {
                predicted: t.predicted_after.clone(),
                report: Some(t.after.clone()),
                two_step: Some(t),
                calibration_parts: Vec::new(),
            })
        }
        (Some(_), None) => Err(anyhow!(
            "--fit needs --data: it calibrates on measured points"
        )),
        (None, data) => {
            let rig = match data {
                Some(d) => crate::rig::two_step::at_measured_slips(rig, d),
                None => rig.clone(),
            };
            let slice = RigSlice::new(&rig).map_err(|e| anyhow!("{e}"))?;
            let (predicted, calibration_parts) = if uncertain.is_empty() {
                let p = predict(&slice, beds, sim).map_err(|e| anyhow!("{e}"))?;
                (p, Vec::new())
            } else {
                let p = propagate(&slice, beds, sim, uncertain)
                    .map_err(|e| anyhow!("the calibration's {e}"))?;
                (p.predicted, p.contributions)
            };
            let report = data.map(|d| compare(&predicted, d));
            Ok(PredictOutcome {
                predicted,
                report,
                two_step: None,
                calibration_parts,
            })
        }
    }
}

impl PredictOutcome {
    /// Lines for people, the answer first.
    pub fn lines(&self, rig: &Rig) -> Result<Vec<String>> {
        let slice = RigSlice::new(rig).map_err(|e| anyhow!("{e}"))?;
        let mut out = Vec::new();
        if let Some(t) = &self.two_step {
            out.push(format!(
                "two-step: `{}` = {} fits the smooth wheel best of {:?} (scores {:?})",
                t.search.path, t.best, t.search.values, t.scores
            ));
            out.push("before the smooth-wheel calibration:".into());
            out.extend(t.before.lines().into_iter().map(|l| format!("  {l}")));
            out.push("after it:".into());
        }
        if let Some(r) = &self.report {
            out.extend(r.lines());
        }
        for p in &self.predicted {
            let h = |b: Band, k: f64| {
                let cal = b
                    .calibration_half_width
                    .map(|c| format!(" (calibration {:.3})", c * k))
                    .unwrap_or_default();
                b.half_width
                    .map(|h| format!(" ± {:.3}{cal}", h * k))
                    .unwrap_or_default()
            };
            out.push(format!(
                "{} at slip {:.2}: drawbar pull {:.3}{} N ({:.1} N/m), torque {:.4}{} N·m, \
                 sinkage {:.2}{} mm over {} beds{}",
                p.wheel.name(),
                p.prescribed_slip().unwrap_or(p.slip.mean),
                p.drawbar_pull_n.mean,
                h(p.drawbar_pull_n, 1.0),
                p.drawbar_pull_n_per_m.mean,
                p.torque_nm.mean,
                h(p.torque_nm, 1.0),
                p.sinkage_m.mean * 1e3,
                h(p.sinkage_m, 1e3),
                p.drawbar_pull_n.n,
                if p.left_out.is_empty() {
                    String::new()
                } else {
                    format!("; left out: {}", p.left_out.join("; "))
                }
            ));
        }
        out.push(slice.slice.statement());
        Ok(out)
    }

    /// Writes predicted.csv, comparison.csv, report.json and the plots to `dir`.
    pub fn write(&self, dir: &Path, data: Option<&MeasuredSet>, title: &str) -> Result<()> {
        std::fs::write(dir.join("predicted.csv"), predicted_csv(&self.predicted))?;
        if let Some(r) = &self.report {
            std::fs::write(dir.join("comparison.csv"), r.csv())?;
        }
        std::fs::write(dir.join("report.json"), serde_json::to_string_pretty(self)?)?;
        for (name, svg) in plots(&self.predicted, data, title) {
            std::fs::write(dir.join(name), svg)?;
        }
        Ok(())
    }
}

/// The DEM wheel pass on cached settled beds, as a rig's [`Simulator`].
pub struct DemRig<'a> {
    cache: &'a Path,
    beds: Mutex<HashMap<String, Arc<World>>>,
    /// A bar over the passes planned, when there is one ([`DemRig::with_passes`]).
    passes: Option<indicatif::ProgressBar>,
    /// Passes run, and passes served from the pass cache.
    counts: [AtomicUsize; 2],
}

impl<'a> DemRig<'a> {
    /// Beds from (and to) `cache`.
    pub fn new(cache: &'a Path) -> DemRig<'a> {
        DemRig {
            cache,
            beds: Mutex::new(HashMap::new()),
            passes: None,
            counts: [AtomicUsize::new(0), AtomicUsize::new(0)],
        }
    }

    /// With a progress bar over `planned` passes (time left from the passes done); a bed's
    /// settling then shows as the bar's message rather than a bar of its own.
    pub fn with_passes(mut self, planned: u64) -> DemRig<'a> {
        self.passes = Some(progress::bar(planned, "passes"));
        self
    }

    /// Passes run so far, and passes served from the pass cache ([`pass_cache`]): a wall time
    /// means little without them.
    pub fn counts(&self) -> (usize, usize) {
        (
            self.counts[0].load(Ordering::Relaxed),
            self.counts[1].load(Ordering::Relaxed),
        )
    }

    /// Clears the bar of passes, if any.
    pub fn finish(&self) {
        if let Some(pb) = &self.passes {
            pb.finish_and_clear();
        }
    }

    fn bed(&self, sc: &Scenario) -> Result<Arc<World>, String> {
        let spec = sc.bed_spec();
        let key = serde_json::to_string(&spec).expect("a bed spec serialises");
        // one settling at a time: the passes that need a bed wait for it rather than settle it
        // again each
        let mut beds = self
            .beds
            .lock()
            .map_err(|_| "bed map poisoned".to_string())?;
        if let Some(w) = beds.get(&key) {
            return Ok(w.clone());
        }
        let world = match &self.passes {
            None => progress::settling(|p| bedfile::cached_with(&spec, self.cache, p)),
            Some(pb) => {
                pb.set_message("settling a bed");
                let world = bedfile::cached_with(&spec, self.cache, &mut |_| {});
                pb.set_message("passes");
                world
            }
        }
        .map_err(|e| format!("{e:#}"))?;
        let world = Arc::new(world);
        beds.insert(key, world.clone());
        Ok(world)
    }
}

impl Simulator for DemRig<'_> {
    /// A pass kept in the cache's `passes/` ([`pass_cache`]) is served from there; any other is
    /// run and kept.
    fn simulate(&self, sc: &Scenario) -> Result<Outcome, String> {
        let outcome = match pass_cache::load(self.cache, sc) {
            Some(kept) => {
                self.counts[1].fetch_add(1, Ordering::Relaxed);
                Ok(kept)
            }
            None => self.run_pass(sc).inspect(|o| {
                self.counts[0].fetch_add(1, Ordering::Relaxed);
                if let Err(e) = pass_cache::save(self.cache, sc, o) {
                    tracing::warn!("the pass was not kept in the cache: {e:#}");
                }
            }),
        };
        if let Some(pb) = &self.passes {
            pb.inc(1);
        }
        outcome
    }
}

impl DemRig<'_> {
    /// One DEM pass of `sc` on its settled bed.
    fn run_pass(&self, sc: &Scenario) -> Result<Outcome, String> {
        let bed = self.bed(sc)?;
        let out = run::run(sc, &bed, &mut |_| true).map_err(|e| e.to_string())?;
        let r = &out.result;
        if !r.pull_held {
            return Ok(Outcome::Unsound(format!(
                "the wheel could not hold {:.3} N (slice)",
                r.wheel.pull_n
            )));
        }
        if let Some(flags) = &r.unsound {
            let why: Vec<String> = flags.iter().map(|f| f.message()).collect();
            return Ok(Outcome::Unsound(why.join("; ")));
        }
        Ok(Outcome::Sound(PassFigures {
            drawbar_pull_n: r.wheel.pull_n,
            torque_nm: r.wheel.drive_torque_nm,
            sinkage_m: r.sinkage_m,
            slip: r.slip,
        }))
    }
}

/// Which wheels a data set has, for the bench's lines.
pub fn wheels(data: &MeasuredSet) -> Vec<&'static str> {
    [WheelKind::Smooth, WheelKind::Lugged]
        .into_iter()
        .filter(|w| data.has(*w))
        .map(|w| w.name())
        .collect()
}
