//! The diagnosis page's "Next test to run" section: the sentence, then the table of the best rows
//! (point, observable, both models' predictions with their 95 % intervals, σ_meas, z and the
//! tests that resolve the difference), or why there are none.

use std::fmt::Write as _;

use crate::diagnosis::diagnose::verdict::sig;
use crate::diagnosis::report_schema::{NextTests, Prediction};

use super::diagnosis::esc;

/// The section's HTML.
pub fn section(n: &NextTests) -> String {
    let mut h = String::from("<h2>The next test to run</h2>");
    if n.rows.is_empty() {
        let why = if n.note.is_empty() {
            "none in this report"
        } else {
            n.note.as_str()
        };
        let _ = write!(h, "<p>No next test: {}.</p>", esc(why));
        return h;
    }
    let (a, b) = (
        n.candidates.first().map_or("A", String::as_str),
        n.candidates.get(1).map_or("B", String::as_str),
    );
    let _ = write!(
        h,
        "<p class=\"verdict\">{}</p><p>Where {} and {} differ most relative to the noise, among \
         {} operating points the data lack (each model on {} bed seeds): z = |μ_A − μ_B| / \
         sqrt(σ_meas² + σ_bed² + s_A²/n_A + s_B²/n_B); tests: those that resolve the difference \
         at 95 % with 80 % power.</p>",
        esc(&n.summary),
        esc(a),
        esc(b),
        n.points,
        n.seeds
    );
    let _ = write!(
        h,
        "<table><tr><th>mode</th><th>control</th><th>vertical load (N)</th><th>lug</th>\
         <th>observable</th><th>{} (95 % interval)</th><th>{} (95 % interval)</th>\
         <th>σ_meas</th><th>σ_bed</th><th>z</th><th>tests</th></tr>",
        esc(a),
        esc(b)
    );
    let p = |x: &Prediction| format!("{} ({} … {})", sig(x.mean), sig(x.lower), sig(x.upper));
    for r in &n.rows {
        let control = match (r.pull_n, r.slip) {
            (Some(pull), _) => format!("pull {pull} N"),
            (_, Some(slip)) => format!("slip {slip}"),
            _ => String::new(),
        };
        let at = r.at.map_or(String::new(), |x| format!(" at {x}"));
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}{}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{:.1}</td><td>{}</td></tr>",
            esc(&r.mode),
            control,
            r.vertical_load_n,
            esc(&r.lug),
            esc(&r.observable),
            at,
            p(&r.a),
            p(&r.b),
            sig(r.sigma_meas),
            sig(r.sigma_bed),
            r.z,
            r.repeats.map_or("–".to_string(), |k| k.to_string())
        );
    }
    h.push_str("</table>");
    if !n.note.is_empty() {
        let _ = write!(h, "<p>{}</p>", esc(&n.note));
    }
    h
}
