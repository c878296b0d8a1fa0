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

/// `Integral over the plane of f(r) dA = Integral 2 pi r f(r) dr`, with the substitution
/// `r = e^t` (the integrands are peaked within a mean free path and decay over `1/sigma_tr`),
/// composite Simpson in f64 from `r_lo` to `r_hi`, plus the disk inside `r_lo`.
fn plane_integral(f: &dyn Fn(f32) -> f64, r_lo: f64, r_hi: f64) -> f64 {
    let n = 40_000;
    let (t0, t1) = (r_lo.ln(), r_hi.ln());
    let h = (t1 - t0) / n as f64;
    let g = |t: f64| {
        let r = t.exp();
        2.0 * std::f64::consts::PI * r * r * f(r as f32)
    };
    let mut sum = g(t0) + g(t1);
    for k in 1..n {
        sum += g(t0 + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0 + std::f64::consts::PI * r_lo * r_lo * f(0.0)
}

/// Integration range for channel `c`: far enough that exp(-sigma_tr r) or the dipole's
/// 1/r^3 far field has died out.
fn range(m: &MaterialRaw, c: usize) -> (f64, f64) {
    let mfp = 1.0 / (3.0 * m.d[c] as f64);
    let r_hi = (60.0 / m.sigma_tr[c] as f64).min(1e5 * mfp);
    (1e-6 * mfp, r_hi)
}

#[test]
fn standard_dipole_plane_integral_matches_closed_form() {
    for name in ["potato", "marble", "ketchup", "skin1", "apple", "wholemilk"] {
        let m = MaterialRaw::new(&preset(name).expect("preset").medium);
        for c in 0..3 {
            let f = |r: f32| {
                std::f64::consts::PI * sd_standard(&m, Vec3::ZERO, Vec3::new(r, 0.0, 0.0))[c] as f64
            };
            let (lo, hi) = range(&m, c);
            let numeric = plane_integral(&f, lo, hi);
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

/// Exitant fraction at normal incidence, `4 pi C_phi(1/eta) * Integral S_d dA` (the directional
/// dipole's normalisation makes this the diffuse albedo excluding entry Fresnel).
fn directional_albedo(m: &MaterialRaw, c: usize) -> f64 {
    let n = Vec3::Z;
    let f = |r: f32| sd_directional(m, Vec3::ZERO, n, n, Vec3::new(r, 0.0, 0.0), n)[c] as f64;
    let (lo, hi) = range(m, c);
    4.0 * std::f64::consts::PI * c_phi(1.0 / m.eta()) as f64 * plane_integral(&f, lo, hi)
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
        for c in 0..3 {
            let albedo = directional_albedo(&m, c);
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
        let albedo = directional_albedo(&MaterialRaw::new(&medium), 0);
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

/// Chandrasekhar's H-function for isotropic scattering of albedo `a`, by iterating
/// `1 / H(mu) = sqrt(1 - a) + (a / 2) Integral_0^1 mu' H(mu') / (mu + mu') dmu'` on a midpoint
/// grid (Chandrasekhar, Radiative Transfer, 1950, ch. V).
fn chandrasekhar_h(a: f64, mu: f64) -> f64 {
    let n = 2000;
    let nodes: Vec<f64> = (0..n).map(|k| (k as f64 + 0.5) / n as f64).collect();
    let mut h = vec![1.0; n];
    let integral = |h: &[f64], m: f64| -> f64 {
        nodes
            .iter()
            .zip(h)
            .map(|(&x, &hx)| x * hx / (m + x))
            .sum::<f64>()
            / n as f64
    };
    for _ in 0..200 {
        let next: Vec<f64> = nodes
            .iter()
            .map(|&m| 1.0 / ((1.0 - a).sqrt() + 0.5 * a * integral(&h, m)))
            .collect();
        h = next;
    }
    1.0 / ((1.0 - a).sqrt() + 0.5 * a * integral(&h, mu))
}

/// The Monte Carlo random walk against an exact result: a collimated beam at normal incidence on
/// an index-matched half-space of isotropic scatterers reflects `1 - H(1) sqrt(1 - a)` of its flux.
#[test]
fn monte_carlo_matches_chandrasekhar_reflectance() {
    let a = 0.9;
    let exact = 1.0 - chandrasekhar_h(a, 1.0) * (1.0 - a).sqrt();
    let setup = montecarlo::McSetup {
        sigma_a: 1.0 - a,
        sigma_s: a,
        g: 0.0,
        eta: 1.0,
        incidence_deg: 0.0,
        photons: 40_000,
        seed: 3,
        edges: vec![0.0, 1e9],
        sector: std::f64::consts::PI,
    };
    let r = montecarlo::simulate(&setup);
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
