//! Tests of the dipoles against independent truth (closed forms, energy bounds, Monte Carlo)
//! and against the regression values of METHOD.md section 4.

use super::*;
use lucent_formats::material::{Medium, preset};

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

fn assert_rel(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        rel(got, want) <= tol,
        "{what}: got {got:e}, expected {want:e} (relative error {:e} > {tol:e})",
        rel(got, want)
    );
}

#[test]
fn fresnel_constants_match_method_values() {
    let tol = 1e-5;
    assert_rel("C_phi(1.3)", c_phi(1.3) as f64, 0.138676, tol);
    assert_rel("C_phi(1/1.3)", c_phi(1.0 / 1.3) as f64, 0.234721, tol);
    assert_rel("C_E(1.3)", c_e(1.3) as f64, 0.351276, tol);
    assert_rel("F_dr(1.3)", standard_fdr(1.3) as f64, 0.444763, tol);
    assert_rel("C_phi(1.5)", c_phi(1.5) as f64, 0.100865, tol);
    assert_rel("C_phi(1/1.5)", c_phi(1.0 / 1.5) as f64, 0.227056, tol);
    assert_rel("C_E(1.5)", c_e(1.5) as f64, 0.268695, tol);
    let m13 = MaterialRaw::new(&preset("potato").expect("preset").medium);
    assert_rel("A(1.3)", m13.fresnel[3] as f64, 2.338986, tol);
    let f = standard_fdr(1.3);
    assert_rel("A_std(1.3)", ((1.0 + f) / (1.0 - f)) as f64, 2.602064, tol);
    let m15 = MaterialRaw::new(&preset("marble").expect("preset").medium);
    assert_rel("A(1.5)", m15.fresnel[3] as f64, 3.625171, tol);
}

#[test]
fn fresnel_reflectance_limits() {
    // Normal incidence: ((eta - 1) / (eta + 1))^2, independent of the formula's branches.
    let r0 = ((1.5f32 - 1.0) / (1.5 + 1.0)).powi(2);
    assert!((fresnel_r(1.0, 1.5) - r0).abs() < 1e-6);
    assert!((fresnel_r(0.0, 1.5) - 1.0).abs() < 1e-6);
    // Total internal reflection from inside glass beyond the critical angle asin(1/1.5).
    assert_eq!(fresnel_r(0.5, 1.0 / 1.5), 1.0);
    assert!((fresnel_t(0.7, 1.3) + fresnel_r(0.7, 1.3) - 1.0).abs() < 1e-7);
    // The hemispherical diffuse reflectance fits agree with exact quadrature: the external one
    // is 2 C1(1 / eta) (METHOD.md section 3 uses this in the normalisation 4 C_phi(1 / eta)).
    let exact = 1.0 - hemispherical_transmittance(1.3) / std::f64::consts::PI;
    assert!((exact - two_c1(1.0 / 1.3) as f64).abs() < 2e-3, "{exact}");
}

/// The potato table of METHOD.md section 4 (red channel).
#[test]
fn potato_table_matches_method_values() {
    let m = MaterialRaw::new(&preset("potato").expect("preset").medium);
    let n = Vec3::Z;
    let s45 = std::f32::consts::FRAC_1_SQRT_2;
    let oblique = Vec3::new(-s45, 0.0, s45);
    let rows: [(f32, f64, f64, Option<f64>); 6] = [
        (0.5, 2.237964e-2, 3.152060e-2, Some(1.044728e-2)),
        (-0.5, 2.237964e-2, 2.172302e-2, None),
        (1.0, 9.567225e-3, 1.309840e-2, Some(7.100218e-3)),
        (-1.0, 9.567225e-3, 7.457789e-3, None),
        (2.0, 3.558839e-3, 4.680144e-3, Some(2.865524e-3)),
        (-2.0, 3.558839e-3, 2.437222e-3, None),
    ];
    for (x, normal, at45, standard) in rows {
        let xo = Vec3::new(x, 0.0, 0.0);
        let got = sd_directional(&m, Vec3::ZERO, n, n, xo, n).x as f64;
        assert_rel(&format!("normal incidence x = {x}"), got, normal, 1e-5);
        let got = sd_directional(&m, Vec3::ZERO, n, oblique, xo, n).x as f64;
        assert_rel(&format!("45 deg x = {x}"), got, at45, 1e-5);
        if let Some(s) = standard {
            let got = sd_standard(&m, Vec3::ZERO, xo).x as f64;
            assert_rel(&format!("standard x = {x}"), got, s, 1e-5);
        }
    }
}

#[test]
fn standard_dipole_plane_integral_matches_closed_form() {
    for name in ["potato", "marble", "ketchup", "skin1", "apple", "wholemilk"] {
        let m = MaterialRaw::new(&preset(name).expect("preset").medium);
        for c in 0..3 {
            let f = |r: f32| {
                std::f64::consts::PI * sd_standard(&m, Vec3::ZERO, Vec3::new(r, 0.0, 0.0))[c] as f64
            };
            let (lo, hi) = energy::integration_range(&m, c);
            let numeric = energy::plane_integral(&f, lo, hi);
            let closed = standard_r_total(m.alpha_p[c] as f64, m.eta() as f64);
            assert_rel(
                &format!("{name} channel {c} R_total"),
                numeric,
                closed,
                1e-3,
            );
        }
    }
}

/// Energy: at normal incidence the exitant fraction cannot exceed 1. The published model does
/// overshoot as the reduced albedo approaches 1 (1.24 for spectralon at eta = 1.3, the same with
/// Frisvad's sample code; see docs/BSSRDF.md), so the bound is checked where alpha' <= 0.995,
/// which covers most preset channels.
#[test]
fn directional_dipole_conserves_energy_at_normal_incidence() {
    let mut checked = 0;
    for p in lucent_formats::material::PRESETS {
        let m = MaterialRaw::new(&p.medium);
        let fractions = energy::model_exitant_fraction(BssrdfModel::Directional, &m);
        for (c, &albedo) in fractions.iter().enumerate() {
            eprintln!(
                "{:<11} channel {c}: alpha' = {:.5}, exitant fraction {albedo:.4}",
                p.name, m.alpha_p[c]
            );
            assert!(
                albedo.is_finite() && albedo >= 0.0,
                "{} channel {c}: {albedo}",
                p.name
            );
            if m.alpha_p[c] <= 0.995 {
                checked += 1;
                assert!(albedo <= 1.0 + 2e-3, "{} channel {c}: {albedo}", p.name);
            }
        }
    }
    assert!(checked >= 30, "only {checked} channels were checked");
    // As absorption vanishes the exitant fraction must grow towards (at least) everything that
    // entered.
    let mut previous = 0.0;
    for ratio in [1e-1, 1e-2, 1e-3, 1e-4] {
        let medium = Medium {
            sigma_a: [ratio; 3],
            sigma_s: [1.0; 3],
            g: [0.0; 3],
            eta: 1.3,
        };
        let albedo =
            energy::model_exitant_fraction(BssrdfModel::Directional, &MaterialRaw::new(&medium))[0];
        eprintln!("sigma_a / sigma_s = {ratio}: exitant fraction {albedo:.4}");
        assert!(
            albedo > previous,
            "must grow as absorption falls: {albedo} after {previous}"
        );
        previous = albedo;
    }
    assert!(
        previous >= 0.98,
        "exitant fraction as sigma_a -> 0: {previous}"
    );
}

/// The Monte Carlo photon counts per channel of the test comparison (the docs use more).
const MC_PHOTONS: u64 = 100_000;

/// The Monte Carlo random walk against an exact result: a collimated beam at normal incidence on
/// an index-matched half-space of isotropic scatterers reflects `1 - H(1) sqrt(1 - a)` of its flux.
/// One channel of a medium, for simulations of the light it returns in all.
struct HalfSpace {
    sigma_a: f64,
    sigma_s: f64,
    g: f64,
    eta: f64,
}

impl HalfSpace {
    /// A beam at normal incidence scored over the whole plane (one bin, one sector).
    fn total_exitance(&self, photons: u64, seed: u64) -> montecarlo::McSetup {
        montecarlo::McSetup {
            sigma_a: self.sigma_a,
            sigma_s: self.sigma_s,
            g: self.g,
            eta: self.eta,
            incidence_deg: 0.0,
            photons,
            seed,
            edges: vec![0.0, 1e9],
            sector: std::f64::consts::PI,
        }
    }
}

/// A medium that does not absorb, behind a boundary that reflects light back in: every photon
/// leaves in the end, and the simulation ends in bounded time (no photon walks more than
/// `MAX_PHOTON_EVENTS` events), losing at most a trace of the light.
#[test]
fn a_medium_without_absorption_returns_its_light_in_bounded_time() {
    let medium = HalfSpace {
        sigma_a: 0.0,
        sigma_s: 1.0,
        g: 0.9,
        eta: 1.5,
    };
    let r = montecarlo::simulate(&medium.total_exitance(2_000, 5));
    assert!(
        r.events <= r.photons * u64::from(montecarlo::MAX_PHOTON_EVENTS),
        "{} events for {} photons",
        r.events,
        r.photons
    );
    assert!(
        r.total_exitant > 0.97 && r.total_exitant < 1.0 + 4.0 * r.total_exitant_err + 1e-9,
        "{} +- {} of the light comes back",
        r.total_exitant,
        r.total_exitant_err
    );
}

#[test]
fn monte_carlo_matches_chandrasekhar_reflectance() {
    let a = 0.9;
    let exact = 1.0 - energy::chandrasekhar_h(a, 1.0) * (1.0 - a).sqrt();
    let medium = HalfSpace {
        sigma_a: 1.0 - a,
        sigma_s: a,
        g: 0.0,
        eta: 1.0,
    };
    let r = montecarlo::simulate(&medium.total_exitance(40_000, 3));
    eprintln!(
        "albedo {a}: MC reflectance {}, exact {exact}",
        r.total_exitant
    );
    assert!(
        (r.total_exitant - exact).abs() < 0.01,
        "MC {} vs exact {exact}",
        r.total_exitant
    );
}

/// The paper's main result (Frisvad et al. 2014): at oblique incidence the directional dipole
/// matches the true BSSRDF better than the standard dipole. Truth: the photon simulation of
/// `montecarlo` (60 degrees, fixed seed), binned over 0.5 to 5 scattering ranges `1 / sigma_tr`
/// on both sides of the point of incidence; each model is averaged over the same bins; the RMS
/// relative error is pooled over the three colour channels.
#[test]
fn directional_dipole_beats_standard_against_monte_carlo() {
    for name in ["potato", "marble"] {
        let cmp = montecarlo::compare_preset(name, 60.0, MC_PHOTONS, 11)
            .expect("a preset with absorption in every channel");
        eprintln!(
            "{name}: RMS relative error directional {:.4}, standard {:.4} ({} photons per channel)",
            cmp.rms_directional, cmp.rms_standard, MC_PHOTONS
        );
        assert!(cmp.rms_directional.is_finite() && cmp.rms_standard.is_finite());
        assert!(
            cmp.rms_directional < cmp.rms_standard,
            "{name}: directional {} is not better than standard {}",
            cmp.rms_directional,
            cmp.rms_standard
        );
    }
}

/// The shipped tabulated model's plane integral (`energy::model_exitant_fraction`) is the total diffuse
/// reflectance of an independent simulation (another seed, no bins), at albedos on and between
/// the table's nodes (from ketchup's blue, 0.02, to whole milk's red, 0.9996), index-matched and
/// at each preset's own eta (marble's 1.5, the others' 1.3).
#[test]
fn plane_integral_is_the_simulated_total_diffuse_reflectance() {
    use energy::{model_exitant_fraction, monte_carlo_exitant_fraction};
    use lucent_formats::scene::BssrdfModel;
    let mut cases: Vec<(String, Medium)> = Vec::new();
    for name in ["potato", "ketchup", "skin1", "marble", "wholemilk"] {
        let medium = preset(name).expect("a preset").medium;
        cases.push((format!("{name}, eta {}", medium.eta), medium));
        cases.push((format!("{name}, eta 1"), Medium { eta: 1.0, ..medium }));
    }
    // Below the lowest albedo node (1e-4) the table reads the single-scattering limit.
    let clear = Medium {
        sigma_a: [1.0; 3],
        sigma_s: [5e-5, 2e-4, 0.0],
        g: [0.0; 3],
        eta: 1.3,
    };
    cases.push(("alpha' 5e-5 / 2e-4 / 0, eta 1.3".into(), clear));
    for (name, medium) in cases {
        let got = model_exitant_fraction(BssrdfModel::Tabulated, &MaterialRaw::new(&medium));
        let want = monte_carlo_exitant_fraction(&medium, 20_000, 7);
        for c in 0..3 {
            let (want, err) = want[c];
            eprintln!(
                "{name} channel {c}: table {:.4e}, simulation {want:.4e} +- {err:.1e}",
                got[c]
            );
            assert!(
                (got[c] - want).abs() <= 4.0 * err + 0.02 * want,
                "{name} channel {c}: table {}, simulation {want} +- {err}",
                got[c]
            );
        }
    }
}
