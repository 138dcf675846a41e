//! How far a settled bed creeps on its own: steps a saved bed with no body for `seconds` and
//! prints, every 0.5 s, the mean height of its surface (the mean over 1 cm columns of the top of
//! each column's highest disc, the walls' 5 cm left out), its drop since the start, and the
//! discs' mean and largest speed. A wheel pass measures sinkage against the bed's first surface,
//! so a surface that sinks by itself during the pass adds to the sinkage; a bed frozen by the
//! sleeping soil's far field does not ([the speed guide](../../../static/docs/speed.md)).
//!
//!     cargo run --release -- bed seed-linear --out /tmp/sl.bed
//!     cargo run --release -p lugdem-dem --example creep_probe -- /tmp/sl.bed [seconds]

fn surface_m(w: &lugdem_dem::World) -> f64 {
    let width = w.params().bin.width_m;
    let columns = (width / 0.01).floor() as usize;
    let mut top = vec![f64::NEG_INFINITY; columns];
    for d in w.discs() {
        let c = ((d.x / 0.01) as usize).min(columns - 1);
        top[c] = top[c].max(d.y + d.r);
    }
    let inner: Vec<f64> = top
        .iter()
        .enumerate()
        .filter(|&(c, t)| {
            let x = (c as f64 + 0.5) * 0.01;
            x > 0.05 && x < width - 0.05 && t.is_finite()
        })
        .map(|(_, &t)| t)
        .collect();
    inner.iter().sum::<f64>() / inner.len() as f64
}

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("bed file");
    let seconds: f64 = args
        .next()
        .map(|s| s.parse().expect("seconds"))
        .unwrap_or(4.0);
    let mut w = lugdem_dem::snapshot::load(&std::fs::read(path).expect("read")).expect("bed");
    let dt = w.params().time_step_s;
    let per_half = (0.5 / dt).round() as u64;
    let start = surface_m(&w);
    let mut t = 0.0;
    while t < seconds - 1e-9 {
        lugdem_dem::on_pool(|| w.run(per_half)).expect("run");
        t += 0.5;
        let speeds: Vec<f64> = w.discs().iter().map(|d| d.vx.hypot(d.vy)).collect();
        let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
        let max = speeds.iter().cloned().fold(0.0, f64::max);
        let s = surface_m(&w);
        println!(
            "t {t:.1} s  surface {:.3} mm  drop {:.3} mm  mean speed {:.2e} m/s  max {:.2e} m/s",
            s * 1e3,
            (start - s) * 1e3,
            mean,
            max
        );
    }
}
