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
