//! Fresnel reflectance of a dielectric boundary and the Fresnel-moment fits the dipoles use.
//!
//! `fresnel_r` is the exact unpolarised reflectance (METHOD.md section 2); `two_c1`, `three_c2`,
//! `c_phi` and `c_e` are the polynomial fits published with the directional dipole
//! (Frisvad et al. 2014; METHOD.md section 3). The WGSL twin is `shaders/wgsl/inc/fresnel.wgsl`.

/// Exact unpolarised Fresnel reflectance for light arriving from the outside (index 1) at a
/// boundary with relative index `eta` (inside / outside), `cos_theta` measured on the outside.
///
/// `eta < 1` can totally reflect (returns 1). `cos_theta` is clamped to [0, 1] so a direction
/// just below the horizon (interpolated normals) counts as grazing rather than producing NaN.
pub fn fresnel_r(cos_theta: f32, eta: f32) -> f32 {
    let c = cos_theta.clamp(0.0, 1.0);
    let sin2_t = (1.0 - c * c) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (c - eta * cos_t) / (c + eta * cos_t);
    let rp = (eta * c - cos_t) / (eta * c + cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// Fresnel transmittance `1 - fresnel_r`.
pub fn fresnel_t(cos_theta: f32, eta: f32) -> f32 {
    1.0 - fresnel_r(cos_theta, eta)
}

/// `2 C1(n)`: the first Fresnel moment fit (Frisvad et al. 2014; METHOD.md section 3).
///
/// Evaluated in f64: the fits' large alternating coefficients cancel to a small result (3 C2
/// loses four digits in f32). The GPU never evaluates them; it reads the results from
/// [`super::MaterialRaw`].
pub fn two_c1(n: f32) -> f32 {
    let n = n as f64;
    let v = if n < 1.0 {
        0.919317 - 3.4793 * n + 6.75335 * n.powi(2) - 7.80989 * n.powi(3) + 4.98554 * n.powi(4)
            - 1.36881 * n.powi(5)
    } else {
        -9.23372 + 22.2272 * n - 20.9292 * n.powi(2) + 10.2291 * n.powi(3) - 2.54396 * n.powi(4)
            + 0.254913 * n.powi(5)
    };
    v as f32
}

/// `3 C2(n)`: the second Fresnel moment fit (Frisvad et al. 2014; METHOD.md section 3),
/// evaluated in f64 like [`two_c1`].
pub fn three_c2(n: f32) -> f32 {
    let n = n as f64;
    let v = if n < 1.0 {
        0.828421 - 2.62051 * n + 3.36231 * n.powi(2) - 1.95284 * n.powi(3)
            + 0.236494 * n.powi(4)
            + 0.145787 * n.powi(5)
    } else {
        -1641.1 + 135.926 / n.powi(3) - 656.175 / n.powi(2) + 1376.53 / n + 1213.67 * n
            - 568.556 * n.powi(2)
            + 164.798 * n.powi(3)
            - 27.0181 * n.powi(4)
            + 1.91826 * n.powi(5)
    };
    v as f32
}

/// `C_phi(n) = (1 - 2 C1(n)) / 4`.
pub fn c_phi(n: f32) -> f32 {
    0.25 * (1.0 - two_c1(n))
}

/// `C_E(n) = (1 - 3 C2(n)) / 2`.
pub fn c_e(n: f32) -> f32 {
    0.5 * (1.0 - three_c2(n))
}

/// `Integral over the outside hemisphere of T(eta, w) cos(theta) dw`, computed exactly by
/// quadrature (not from the fits): the factor that turns a direction-independent `S_d` into
/// radiant exitance per unit incident flux. Used by the Monte Carlo comparison.
pub fn hemispherical_transmittance(eta: f32) -> f64 {
    // 2 pi Integral_0^1 T(mu) mu dmu, midpoint rule on a fine grid (T is smooth except at
    // grazing angles, where mu -> 0 weights it away).
    let n = 20_000;
    let h = 1.0 / n as f64;
    let sum: f64 = (0..n)
        .map(|k| {
            let mu = (k as f64 + 0.5) * h;
            fresnel_t(mu as f32, eta) as f64 * mu
        })
        .sum();
    2.0 * std::f64::consts::PI * sum * h
}
