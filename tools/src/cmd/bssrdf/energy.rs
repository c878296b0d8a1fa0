//! The energy audit of `lucent bssrdf --energy` and `lucent check`: each model's total diffuse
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

/// The channels' names, in order.
const CHANNELS: [&str; 3] = ["R", "G", "B"];

/// The model as a sentence names it.
pub fn model_label(model: BssrdfModel) -> String {
    match model {
        BssrdfModel::Directional | BssrdfModel::Standard => format!("{} dipole", model.name()),
        BssrdfModel::Tabulated => "tabulated model".into(),
    }
}

/// A warning when `model` returns more than 25 % more or less light than the photon
/// simulation of `medium` in any channel, naming the closest model (none for a medium the
/// tabulated model does not cover: loading the scene refuses that).
///
/// A channel without scattering (sigma_s = 0) returns no light in the simulation, so a model
/// that returns some is not a ratio off but wrong in kind: the warning says so in those terms.
pub fn energy_warning(medium: &Medium, model: BssrdfModel) -> Option<String> {
    let audit = Audit::new(medium, CHECK_PHOTONS, 1);
    if audit.worst_error(model)? <= WARN_RELATIVE_ERROR {
        return None;
    }
    let returned = audit.model(model)?;
    let clear: Vec<&str> = CHANNELS
        .iter()
        .zip(medium.sigma_s)
        .zip(returned)
        .filter(|((_, s), r)| *s <= 0.0 && *r > 0.0)
        .map(|((c, _), _)| *c)
        .collect();
    if !clear.is_empty() {
        return Some(format!(
            "sigma_s = 0 in {}: the medium does not scatter there, so no light comes back from \
             under its surface (the photon simulation returns none), yet the {} returns {:.3} / \
             {:.3} / {:.3} of the entered light (R / G / B); a diffusion model needs a scattering \
             medium (give the material sigma_s > 0, or make it Opaque)",
            clear.join(", "),
            model_label(model),
            returned[0],
            returned[1],
            returned[2]
        ));
    }
    let ratio = audit.ratio(model)?;
    let closest = audit.closest();
    Some(format!(
        "the {} returns {} / {} / {} times the light the photon simulation of this \
         medium returns (R / G / B, total diffuse reflectance at normal incidence), more than {:.0} % \
         off; the closest model is {} (worst channel {:+.0} %); see `lucent bssrdf --energy`",
        model_label(model),
        show_ratio(ratio[0], 2),
        show_ratio(ratio[1], 2),
        show_ratio(ratio[2], 2),
        100.0 * WARN_RELATIVE_ERROR,
        closest.name(),
        100.0 * signed_worst(&audit, closest).unwrap_or(0.0)
    ))
}

/// The signed relative error of `model`'s worst channel (None where it does not cover the
/// medium).
fn signed_worst(audit: &Audit, model: BssrdfModel) -> Option<f64> {
    audit
        .ratio(model)?
        .iter()
        .map(|r| r - 1.0)
        .max_by(|a, b| a.abs().total_cmp(&b.abs()))
}

/// `digits` decimals, or `-` where the model does not cover the medium.
fn value_or_dash(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.digits$}"))
}

/// A model / simulation ratio with `digits` decimals; the ratio of a channel where the
/// simulation returns no light (no scattering) is infinite and said in words.
fn show_ratio(r: f64, digits: usize) -> String {
    if r.is_finite() {
        format!("{r:.digits$}")
    } else {
        "some light / none".into()
    }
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
        "| channel | directional | standard | tabulated | Monte Carlo | directional / MC | \
         standard / MC | tabulated / MC |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let ratios = BssrdfModel::ALL.map(|m| audit.ratio(m));
    for (c, label) in CHANNELS.iter().enumerate() {
        let (mc, err) = audit.monte_carlo[c];
        let fraction = |m: BssrdfModel| value_or_dash(audit.model(m).map(|v| v[c]), 4);
        let ratio = |k: usize| ratios[k].map_or("-".into(), |v| show_ratio(v[c], 3));
        println!(
            "| {label} | {} | {} | {} | {mc:.4} +- {err:.4} | {} | {} | {} |",
            fraction(BssrdfModel::Directional),
            fraction(BssrdfModel::Standard),
            fraction(BssrdfModel::Tabulated),
            ratio(0),
            ratio(1),
            ratio(2)
        );
    }
    println!();
    let closest = audit.closest();
    println!(
        "closest model: {} (worst channel {:+.1} %)",
        closest.name(),
        100.0 * signed_worst(&audit, closest).unwrap_or(0.0)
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
    println!(
        "| preset | eta | Monte Carlo | directional | ratio | standard | ratio | tabulated | ratio \
         | closest |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let rgb = |v: Option<[f64; 3]>, digits: usize| {
        v.map_or("-".into(), |v| {
            format!("{:.digits$} / {:.digits$} / {:.digits$}", v[0], v[1], v[2])
        })
    };
    for p in lucent_formats::material::PRESETS {
        let audit = Audit::new(&p.medium, photons, seed);
        let closest = audit.closest();
        let columns: Vec<String> = BssrdfModel::ALL
            .iter()
            .map(|&m| format!("{} | {}", rgb(audit.model(m), 3), rgb(audit.ratio(m), 2)))
            .collect();
        println!(
            "| {} | {} | {} | {} | {} ({:+.0} %) |",
            p.name,
            p.medium.eta,
            rgb(Some(audit.monte_carlo.map(|m| m.0)), 3),
            columns.join(" | "),
            closest.name(),
            100.0 * signed_worst(&audit, closest).unwrap_or(0.0)
        );
    }
    eprintln!("{:.1} s", start.elapsed().as_secs_f64());
    Ok(())
}
