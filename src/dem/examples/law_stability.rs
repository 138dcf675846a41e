//! Can a contact law hold a loaded bed at rest? Settles the quick-standard bed under the
//! conventional law, switches to each law, kicks one surface disc down at 0.1 m/s, and prints the
//! bed's kinetic energy 0.5 s and 2 s after the kick (J). A law that holds a bed comes back to the
//! settled level (~1e-9 J); one that cannot keeps the whole bed rattling.
//!
//! cargo run --release -p lugdem-dem --example law_stability
use lugdem_dem::{presets, ContactLaw, World};

fn main() {
    let spec = presets::bed("quick-standard").expect("preset");
    let mut p = spec.world;
    p.contact.law = ContactLaw::Conventional;
    let mut settled = World::new(p, &spec.loose_fill().expect("fill")).expect("world");
    settled.run(15_000).expect("settle");
    println!(
        "settled (conventional): KE = {:.2e} J",
        settled.kinetic_energy_j()
    );
    for law in [
        ContactLaw::Conventional,
        ContactLaw::Modified,
        ContactLaw::ModifiedContinuous,
    ] {
        let mut w = settled.clone();
        w.set_contact(lugdem_dem::ContactParams {
            law,
            ..spec.world.contact
        })
        .expect("contact");
        w.run(2000).expect("run");
        let before = w.kinetic_energy_j();
        let top = (0..w.discs().len())
            .filter(|&s| (w.discs()[s].x - 0.25).abs() < 0.01)
            .max_by(|&a, &b| w.discs()[a].y.total_cmp(&w.discs()[b].y))
            .expect("a surface disc");
        w.discs_mut()[top].vy = -0.1;
        w.run(5000).expect("run");
        let half = w.kinetic_energy_j();
        w.run(15_000).expect("run");
        println!(
            "{law:?}: before kick {before:.2e} J, 0.5 s after {half:.2e} J, 2 s after {:.2e} J",
            w.kinetic_energy_j()
        );
    }
}
