//! The energy audit of `lucent bssrdf --energy` and `lucent check`: each dipole's total diffuse
//! reflectance at normal incidence beside the photon simulation's (docs/BSSRDF.md).

use lucent_engine::bssrdf::energy::Audit;
use lucent_formats::material::Medium;
use lucent_formats::scene::BssrdfModel;
use std::time::Instant;

/// Photons per channel of the audit `lucent check` runs: enough for a standard error of about
/// 1 % of the exitant fraction, far below the 25 % it warns at.
pub const CHECK_PHOTONS: u64 = 2048;

/// How far a model may be off the simulation in any channel before `lucent check` warns.
pub const WARN_RELATIVE_ERROR: f64 = 0.25;

fn model_name(model: BssrdfModel) -> &'static str {
    match model {
        BssrdfModel::Directional => "directional",
        BssrdfModel::Standard => "standard",
    }
}

/// A warning when `model` returns more than 25 % more or less light than the photon
/// simulation of `medium` in any channel, naming the closest model.
pub fn energy_warning(medium: &Medium, model: BssrdfModel) -> Option<String> {
    let audit = Audit::new(medium, CHECK_PHOTONS, 1);
    if audit.worst_error(model) <= WARN_RELATIVE_ERROR {
        return None;
    }
    let ratio = audit.ratio(model);
    let closest = audit.closest();
    Some(format!(
        "the {} dipole returns {:.2} / {:.2} / {:.2} times the light the photon simulation of this \
         medium returns (R / G / B, total diffuse reflectance at normal incidence), more than {:.0} % \
         off; the closest model is {} (worst channel {:+.0} %); see `lucent bssrdf --energy`",
        model_name(model),
        ratio[0],
        ratio[1],
        ratio[2],
        100.0 * WARN_RELATIVE_ERROR,
        model_name(closest),
        100.0 * signed_worst(&audit, closest)
    ))
}

/// The signed relative error of `model`'s worst channel.
fn signed_worst(audit: &Audit, model: BssrdfModel) -> f64 {
    audit
        .ratio(model)
        .iter()
        .map(|r| r - 1.0)
        .max_by(|a, b| a.abs().total_cmp(&b.abs()))
        .expect("three channels")
}

/// The audit of one medium, one row per channel.
pub fn one(name: &str, medium: &Medium, photons: u64, seed: u64) -> anyhow::Result<()> {
    let start = Instant::now();
    let audit = Audit::new(medium, photons, seed);
    println!(
        "### {name}: total diffuse reflectance at normal incidence, eta = {} ({photons} photons \
         per channel, seed {seed}, {:.1} s)",
        medium.eta,
        start.elapsed().as_secs_f64()
    );
    println!();
    println!(
        "| channel | directional | standard | Monte Carlo | directional / MC | standard / MC |"
    );
    println!("|---|---|---|---|---|---|");
    let (dr, sr) = (
        audit.ratio(BssrdfModel::Directional),
        audit.ratio(BssrdfModel::Standard),
    );
    for (c, label) in ["R", "G", "B"].iter().enumerate() {
        let (mc, err) = audit.monte_carlo[c];
        println!(
            "| {label} | {:.4} | {:.4} | {mc:.4} +- {err:.4} | {:.3} | {:.3} |",
            audit.directional[c], audit.standard[c], dr[c], sr[c]
        );
    }
    println!();
    let closest = audit.closest();
    println!(
        "closest model: {} (worst channel {:+.1} %)",
        model_name(closest),
        100.0 * signed_worst(&audit, closest)
    );
    Ok(())
}

/// The audit of every preset, one row each.
pub fn all_presets(photons: u64, seed: u64) -> anyhow::Result<()> {
    let start = Instant::now();
    println!(
        "Total diffuse reflectance at normal incidence (R / G / B), {photons} photons per channel, \
         seed {seed}; ratios are model / Monte Carlo."
    );
    println!();
    println!("| preset | eta | Monte Carlo | directional | ratio | standard | ratio | closest |");
    println!("|---|---|---|---|---|---|---|---|");
    let rgb = |v: [f64; 3], digits: usize| {
        format!("{:.digits$} / {:.digits$} / {:.digits$}", v[0], v[1], v[2])
    };
    for p in lucent_formats::material::PRESETS {
        let audit = Audit::new(&p.medium, photons, seed);
        let closest = audit.closest();
        println!(
            "| {} | {} | {} | {} | {} | {} | {} | {} ({:+.0} %) |",
            p.name,
            p.medium.eta,
            rgb(audit.monte_carlo.map(|m| m.0), 3),
            rgb(audit.directional, 3),
            rgb(audit.ratio(BssrdfModel::Directional), 2),
            rgb(audit.standard, 3),
            rgb(audit.ratio(BssrdfModel::Standard), 2),
            model_name(closest),
            100.0 * signed_worst(&audit, closest)
        );
    }
    eprintln!("{:.1} s", start.elapsed().as_secs_f64());
    Ok(())
}
