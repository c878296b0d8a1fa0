//! `docs/MATERIALS.md` against `formats/src/material.rs`: every preset, with the coefficients
//! the code holds and the derived values rounded as the tables print them.

use super::read;
use lucent_formats::material::PRESETS;
use lucent_tests::workspace_root;
use std::collections::BTreeSet;

/// The numbers of a table cell (`0.68, 0.70, 0.55`; `inf` for an unbounded range).
fn numbers(cell: &str) -> Vec<f64> {
    cell.split(',')
        .map(|s| {
            let s = s.trim();
            if s == "inf" {
                f64::INFINITY
            } else {
                s.parse()
                    .unwrap_or_else(|_| panic!("\"{s}\" is not a number"))
            }
        })
        .collect()
}

/// `a` equals `b` to the `digits` significant digits `a` was rounded to.
fn same_rounded(a: f64, b: f64, digits: i32) -> bool {
    if a.is_infinite() || b.is_infinite() || a == 0.0 || b == 0.0 {
        return a == b || (a.abs() < 1e-12 && b.abs() < 1e-12);
    }
    (a - b).abs() <= 0.5 * 10f64.powi(b.abs().log10().floor() as i32 - digits + 1) * 1.0001
}

#[test]
fn materials_md_holds_every_preset_with_the_codes_coefficients() {
    let path = workspace_root().join("docs/MATERIALS.md");
    let md = read(&path);
    let mut header: Vec<String> = Vec::new();
    let mut found = BTreeSet::new();
    let mut errors = Vec::new();
    for line in md.lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<String> = line
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().trim_matches('`').to_string())
            .collect();
        if cells[0] == "name" {
            header = cells;
            continue;
        }
        let Some(p) = PRESETS.iter().find(|p| p.name == cells[0]) else {
            continue;
        };
        found.insert(p.name);
        let m = p.medium;
        let sp = m.sigma_s_prime();
        let tr = m.sigma_tr();
        for (h, cell) in header.iter().zip(&cells).skip(1) {
            // Coefficients are written as the code holds them; derived values to 3 digits.
            let (want, digits): (Vec<f64>, i32) = match h.as_str() {
                "sigma_a" => (m.sigma_a.map(f64::from).to_vec(), 6),
                "sigma_s" => (m.sigma_s.map(f64::from).to_vec(), 6),
                "sigma_s'" => (sp.map(f64::from).to_vec(), 6),
                "g" => (m.g.map(f64::from).to_vec(), 6),
                "eta" => (vec![f64::from(m.eta)], 6),
                "sigma_tr" => (tr.map(f64::from).to_vec(), 3),
                "range (mm)" => (tr.map(|t| 1.0 / f64::from(t)).to_vec(), 3),
                other => panic!("docs/MATERIALS.md: unknown column \"{other}\""),
            };
            let got = numbers(cell);
            let ok = got.len() == want.len()
                && got
                    .iter()
                    .zip(&want)
                    .all(|(g, w)| same_rounded(*g, *w, digits));
            if !ok {
                errors.push(format!("{} {h}: doc {got:?}, code {want:?}", p.name));
            }
        }
    }
    let absent: Vec<&str> = PRESETS
        .iter()
        .map(|p| p.name)
        .filter(|n| !found.contains(n))
        .collect();
    assert!(
        absent.is_empty(),
        "docs/MATERIALS.md lacks presets {absent:?}"
    );
    assert!(
        errors.is_empty(),
        "docs/MATERIALS.md differs from formats/src/material.rs:\n{}",
        errors.join("\n")
    );
}
