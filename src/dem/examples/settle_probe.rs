//! Prints kinetic energy while a preset bed settles (a diagnostic, not a test).
use lugdem_dem::{presets, ContactLaw, World};

fn main() {
    let name = std::env::args().nth(1).unwrap_or("quick-standard".into());
    let law = std::env::args().nth(2).unwrap_or("modified".into());
    let spec = presets::bed(&name).unwrap();
    let mut p = spec.world;
    p.contact.law = if law == "conventional" {
        ContactLaw::Conventional
    } else {
        ContactLaw::ModifiedContinuous
    };
    let mut w = World::new(p, &spec.loose_fill().unwrap()).unwrap();
    let t0 = std::time::Instant::now();
    for k in 0..30 {
        w.run(1000).unwrap();
        let s = w.contact_stats();
        let top = w.discs().iter().map(|d| d.y).fold(0.0, f64::max);
        let ke_max = w
            .discs()
            .iter()
            .map(|d| d.kinetic_energy_j())
            .fold(0.0, f64::max);
        println!(
            "t={:.1} KE={:.3e} KEmax={:.3e} top={:.4} coord={:.2} maxov={:.3} rebuilds={} pairs={}",
            (k + 1) as f64 * 0.1,
            w.kinetic_energy_j(),
            ke_max,
            top,
            s.coordination,
            s.max_overlap_fraction,
            w.rebuilds(),
            w.neighbour_pairs()
        );
    }
    eprintln!("{:?}", t0.elapsed());
}
