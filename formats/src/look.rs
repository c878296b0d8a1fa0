//! Materials by how they look: a colour and a mean free path, resolved into scattering
//! coefficients so that the colour set is the colour rendered.
//!
//! The colour is the medium's diffuse albedo: the share of the light falling on a flat block of
//! it from all directions alike (cosine-weighted) that comes back out after scattering inside,
//! the surface's own (white) reflection not counted. A Lambertian surface of albedo C returns
//! the share C of the light it receives; a ball of a medium of diffuse albedo C under a
//! directional light does too, because a ball receives its light at the same distribution of
//! incidences (`cos theta sin theta d theta`) as a plane under a uniform sky.
//!
//! The diffuse albedo of a half-space as a function of its relative index eta and reduced
//! albedo `alpha' = sigma_s' / (sigma_a + sigma_s')` is [`CURVE_ALBEDO`]: the photon simulation
//! of the renderer's tabulated model at each node of its table (`lucent_engine::bssrdf::albedo`
//! computes it, and checks these constants against the table the engine ships). [`reduced_albedo`]
//! inverts it by bisection; the similarity relation `alpha' = alpha (1 - g) / (1 - alpha g)`
//! gives the single-scatter albedo of a medium of asymmetry g. The extinction comes from the
//! mean free path: `sigma_t = 1 / distance`, as glTF's KHR_materials_volume gives it (an
//! `attenuationColor` of 1/e over `attenuationDistance`).
//!
//! [`kulla_conty`] is the closed-form mapping the glTF extension KHR_materials_volume_scatter
//! suggests (Kulla and Conty 2017, fitted to index-matched random walks), kept to compare with.

use crate::material::{Medium, Rgb};

/// Relative indices of the curve's rows.
pub const CURVE_ETAS: [f32; 6] = [1.0, 1.15, 1.3, 1.4, 1.5, 1.6];
/// Albedo nodes `s = sqrt(1 - alpha')` of the curve's columns, increasing.
pub const CURVE_S: [f32; 24] = [
    0.005, 0.007, 0.01, 0.014, 0.02, 0.03, 0.045, 0.065, 0.09, 0.12, 0.16, 0.2, 0.26, 0.33, 0.41,
    0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.995, 0.999, 0.99995,
];
/// Diffuse albedo at each (eta, s) node.
pub const CURVE_ALBEDO: [[f32; 24]; 6] = [
    [
        0.988860, 0.984169, 0.976753, 0.968291, 0.954335, 0.933174, 0.901883, 0.861326, 0.810644,
        0.758594, 0.691882, 0.631416, 0.548247, 0.461525, 0.378334, 0.295923, 0.218282, 0.150756,
        0.094755, 0.043888, 0.021270, 0.002078, 0.000414, 0.000020,
    ],
    [
        0.949709, 0.943519, 0.935400, 0.922892, 0.905090, 0.878684, 0.838578, 0.787008, 0.728159,
        0.664333, 0.587562, 0.517093, 0.432952, 0.348822, 0.272269, 0.200728, 0.142522, 0.092983,
        0.056107, 0.025177, 0.011968, 0.001145, 0.000230, 0.000011,
    ],
    [
        0.919665, 0.912167, 0.901482, 0.886477, 0.865297, 0.831157, 0.783121, 0.722546, 0.656612,
        0.584439, 0.501065, 0.434263, 0.351276, 0.276121, 0.207007, 0.151626, 0.102724, 0.067310,
        0.038786, 0.017566, 0.008271, 0.000778, 0.000157, 0.000008,
    ],
    [
        0.900774, 0.892232, 0.878510, 0.862080, 0.837996, 0.797848, 0.745142, 0.682734, 0.610900,
        0.534007, 0.453631, 0.384980, 0.308944, 0.235175, 0.175529, 0.125487, 0.085288, 0.054732,
        0.031937, 0.014119, 0.006699, 0.000627, 0.000130, 0.000006,
    ],
    [
        0.882858, 0.873103, 0.858391, 0.840451, 0.811965, 0.770509, 0.710749, 0.641756, 0.565540,
        0.492107, 0.411814, 0.343120, 0.271019, 0.203433, 0.149938, 0.107534, 0.071712, 0.046106,
        0.026694, 0.011716, 0.005475, 0.000522, 0.000101, 0.000005,
    ],
    [
        0.865272, 0.854021, 0.836437, 0.816618, 0.786384, 0.739413, 0.674891, 0.600891, 0.526159,
        0.451934, 0.369677, 0.308315, 0.237796, 0.176952, 0.130040, 0.090218, 0.061634, 0.038566,
        0.022399, 0.009840, 0.004596, 0.000444, 0.000086, 0.000004,
    ],
];

/// Where `x` falls between two of the increasing `nodes`: the lower node and the upper's weight
/// (clamped to the ends).
fn bracket(nodes: &[f32], x: f32) -> (usize, f32) {
    let n = nodes.len();
    if x <= nodes[0] {
        return (0, 0.0);
    }
    if x >= nodes[n - 1] {
        return (n - 2, 1.0);
    }
    let k = nodes.partition_point(|&v| v <= x) - 1;
    (k, (x - nodes[k]) / (nodes[k + 1] - nodes[k]))
}

/// The curve at relative index `eta` (linear between rows, clamped to them) and `s`.
fn albedo_at(eta: f32, s: f32) -> f32 {
    let (e, te) = bracket(&CURVE_ETAS, eta);
    let (a, ta) = bracket(&CURVE_S, s);
    let row = |e: usize| CURVE_ALBEDO[e][a] * (1.0 - ta) + CURVE_ALBEDO[e][a + 1] * ta;
    row(e) * (1.0 - te) + row(e + 1) * te
}

/// The diffuse albedo of a half-space of reduced albedo `alpha'` and relative index `eta`.
pub fn diffuse_albedo(reduced_albedo: f32, eta: f32) -> f32 {
    albedo_at(eta, (1.0 - reduced_albedo.clamp(0.0, 1.0)).sqrt())
}

/// The brightest colour a medium of relative index `eta` shows within the curve (its highest
/// albedo node).
pub fn max_colour(eta: f32) -> f32 {
    albedo_at(eta, CURVE_S[0])
}

/// The reduced albedo whose diffuse albedo at `eta` is `colour` (in [0, [`max_colour`]]):
/// bisection in `s`, where the curve falls monotonically.
pub fn reduced_albedo(colour: f32, eta: f32) -> f32 {
    let (mut lo, mut hi) = (CURVE_S[0], 1.0f32);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if albedo_at(eta, mid) > colour {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let s = 0.5 * (lo + hi);
    1.0 - s * s
}

/// The single-scatter albedo `sigma_s / sigma_t` of a medium of asymmetry `g` whose reduced
/// albedo is `reduced` (the similarity relation, inverted).
pub fn single_scatter_albedo(reduced: f32, g: f32) -> f32 {
    reduced / (1.0 - g + reduced * g)
}

/// KHR_materials_volume_scatter's mapping from the multi-scatter albedo (the colour) to the
/// single-scatter albedo (Kulla and Conty 2017).
pub fn kulla_conty(colour: f32) -> f32 {
    let c = colour.clamp(0.0, 1.0) as f64;
    let t = 4.09712 + 4.20863 * c - (9.59217 + 41.6808 * c + 17.7126 * c * c).sqrt();
    (1.0 - t * t) as f32
}

/// A look that cannot be resolved: the channel and why.
#[derive(Debug, Clone, PartialEq)]
pub enum LookError {
    /// A colour channel outside `(0, max]`.
    Colour {
        channel: usize,
        value: f32,
        max: f32,
    },
    /// A mean free path that is not a finite length above 0.
    Distance { channel: usize, value: f32 },
}

/// The medium that shows `colour` (per channel, in (0, [`max_colour`]]) with mean free path
/// `distance` (per channel, mm), asymmetry `g` and relative index `eta`.
pub fn look_medium(colour: Rgb, distance: Rgb, g: f32, eta: f32) -> Result<Medium, LookError> {
    let max = max_colour(eta);
    let mut sigma_a = [0.0; 3];
    let mut sigma_s = [0.0; 3];
    for c in 0..3 {
        let v = colour[c];
        if !(v > 0.0 && v <= max) {
            return Err(LookError::Colour {
                channel: c,
                value: v,
                max,
            });
        }
        let d = distance[c];
        if !(d.is_finite() && d > 0.0) {
            return Err(LookError::Distance {
                channel: c,
                value: d,
            });
        }
        let albedo = single_scatter_albedo(reduced_albedo(v, eta), g);
        sigma_s[c] = albedo / d;
        sigma_a[c] = (1.0 - albedo) / d;
    }
    Ok(Medium {
        sigma_a,
        sigma_s,
        g: [g; 3],
        eta,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_curve_rises_with_the_albedo_and_falls_with_the_index() {
        for row in &CURVE_ALBEDO {
            assert!(row.windows(2).all(|w| w[0] > w[1]), "{row:?}");
        }
        for a in 0..CURVE_S.len() {
            assert!(
                CURVE_ALBEDO.windows(2).all(|w| w[0][a] >= w[1][a]),
                "column {a}"
            );
        }
    }

    #[test]
    fn reduced_albedo_inverts_the_curve() {
        for eta in [1.0, 1.33, 1.5] {
            for colour in [0.02, 0.1, 0.35, 0.5, 0.8, 0.9] {
                if colour > max_colour(eta) {
                    continue;
                }
                let back = diffuse_albedo(reduced_albedo(colour, eta), eta);
                assert!((back - colour).abs() < 1e-4, "{eta} {colour}: {back}");
            }
        }
    }

    #[test]
    fn a_look_keeps_its_extinction_and_splits_it_by_the_albedo() {
        let m = look_medium([0.8, 0.5, 0.35], [1.0, 2.0, 4.0], 0.5, 1.4).unwrap();
        for c in 0..3 {
            let t = m.sigma_a[c] + m.sigma_s[c];
            assert!((t - 1.0 / [1.0, 2.0, 4.0][c]).abs() < 1e-6);
        }
        // Brighter colours need more scattering; forward scattering needs more still.
        assert!(m.sigma_s[0] / 1.0 > m.sigma_s[1] * 2.0);
        let isotropic = look_medium([0.8; 3], [1.0; 3], 0.0, 1.4).unwrap();
        let forward = look_medium([0.8; 3], [1.0; 3], 0.5, 1.4).unwrap();
        assert!(forward.sigma_s[0] > isotropic.sigma_s[0]);
        let reduced = |m: &Medium| m.sigma_s_prime()[0] / (m.sigma_a[0] + m.sigma_s_prime()[0]);
        assert!((reduced(&forward) - reduced(&isotropic)).abs() < 1e-5);
        assert!(matches!(
            look_medium([1.0, 0.5, 0.5], [1.0; 3], 0.0, 1.4),
            Err(LookError::Colour { channel: 0, .. })
        ));
        assert!(matches!(
            look_medium([0.5; 3], [1.0, 0.0, 1.0], 0.0, 1.4),
            Err(LookError::Distance { channel: 1, .. })
        ));
    }

    /// Kulla and Conty fitted their mapping to random walks in index-matched media: at eta = 1
    /// it and this curve (the renderer's own photon simulation) are independent estimates of
    /// one thing, and the colours they show agree within 3.5 % (1.1 % from 0.35 up). With a
    /// boundary of eta 1.4 light reflected back inside is absorbed on its longer way, and the
    /// fit's albedo shows 18 to 65 % darker than the colour set: why materials resolve through
    /// this curve.
    #[test]
    fn kulla_contys_fit_agrees_where_it_was_fitted_and_is_dark_behind_a_boundary() {
        for c in [0.1f32, 0.2, 0.35, 0.5, 0.65, 0.8, 0.9] {
            let shown = diffuse_albedo(kulla_conty(c), 1.0);
            let tolerance = if c >= 0.35 { 0.011 } else { 0.035 };
            assert!(
                (shown / c - 1.0).abs() < tolerance,
                "colour {c}: the fit shows {shown}"
            );
            let behind = diffuse_albedo(kulla_conty(c), 1.4);
            assert!(
                behind < 0.83 * c && behind > 0.3 * c,
                "colour {c} at 1.4: {behind}"
            );
        }
    }

    #[test]
    fn kulla_conty_maps_black_and_white_to_themselves() {
        assert!(kulla_conty(0.0).abs() < 1e-3);
        assert!((kulla_conty(1.0) - 1.0).abs() < 1e-3);
        assert!(kulla_conty(0.5) > 0.5);
    }
}
