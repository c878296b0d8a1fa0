//! The colour a medium shows: its diffuse albedo, the share of the light falling on a flat
//! half-space from all directions alike (cosine-weighted) that leaves it again through the
//! boundary after scattering inside (the surface's own reflection not counted), as the photon
//! simulation of the tabulated model ([`super::tabulated`]) finds it at every node of its table.
//!
//! `lucent_formats::look` inverts this curve to resolve the look form of a material (a colour and
//! a mean free path) into coefficients; it carries the curve as constants, so that scene files
//! resolve without the engine. [`curve`] computes it from a table, and a test here checks the
//! constants against the shipped table.
//!
//! Why cosine-weighted incidence: a ball under a directional light receives its light at
//! incidences distributed as `cos theta sin theta d theta`, as a plane under a uniform sky does,
//! so a ball of a medium whose diffuse albedo is C returns the share C of what it receives, as a
//! Lambertian ball of albedo C does.

use super::fresnel::{fresnel_t, hemispherical_transmittance};
use super::tabulated::{Node, Table, slice_plane_integral};

/// The diffuse albedo at every (eta, s) node of a table (`s = sqrt(1 - alpha')`), indexed
/// `[eta][s]`, of isotropic scattering (`g = 0`: the look form's media).
#[derive(Debug, Clone, PartialEq)]
pub struct AlbedoCurve {
    pub etas: Vec<f32>,
    pub s: Vec<f32>,
    pub albedo: Vec<Vec<f64>>,
}

/// Steps of the quadrature over the cosine of incidence.
const COS_STEPS: usize = 2000;

/// The diffuse albedo curve of `table`: at each node, the exitant fraction per entered photon
/// `E(cos theta_i)` (`H(eta)` times the plane integral of the slice, which the table's build
/// scaled to the simulated fraction), read linearly between the cosine nodes (constant outside
/// them), weighted by the Fresnel transmittance into the medium and integrated as
/// `Integral 2 mu T(eta, mu) E(mu) dmu` over `mu` in `[0, 1]`.
pub fn curve(table: &Table) -> AlbedoCurve {
    let albedo = (0..table.etas.len())
        .map(|e| {
            let eta = table.etas[e];
            let h = hemispherical_transmittance(eta);
            (0..table.s.len())
                .map(|a| {
                    let s = table.s[a];
                    let alpha = 1.0 - (s as f64).powi(2);
                    let exitant: Vec<f64> = (0..table.cos_i.len())
                        .map(|cos_i| {
                            let node = Node {
                                eta: e,
                                g: 0,
                                s: a,
                                cos_i,
                            };
                            h * alpha * slice_plane_integral(table, s, table.slice(node))
                        })
                        .collect();
                    let du = 1.0 / COS_STEPS as f64;
                    (0..COS_STEPS)
                        .map(|k| {
                            let mu = (k as f64 + 0.5) * du;
                            2.0 * mu
                                * fresnel_t(mu as f32, eta) as f64
                                * linear(&table.cos_i, &exitant, mu)
                                * du
                        })
                        .sum()
                })
                .collect()
        })
        .collect();
    AlbedoCurve {
        etas: table.etas.clone(),
        s: table.s.clone(),
        albedo,
    }
}

/// `values` at `x`, read linearly between `nodes` (increasing) and constant outside them.
fn linear(nodes: &[f32], values: &[f64], x: f64) -> f64 {
    let n = nodes.len();
    if x <= nodes[0] as f64 {
        return values[0];
    }
    if x >= nodes[n - 1] as f64 {
        return values[n - 1];
    }
    let k = nodes.partition_point(|&v| (v as f64) <= x) - 1;
    let t = (x - nodes[k] as f64) / (nodes[k + 1] - nodes[k]) as f64;
    values[k] + t * (values[k + 1] - values[k])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bssrdf::energy::ChandrasekharH;
    use crate::bssrdf::tabulated::shipped;
    use lucent_formats::look;

    fn shipped_curve() -> AlbedoCurve {
        curve(shipped().expect("the shipped table decodes"))
    }

    /// The constants `lucent_formats::look` resolves materials with are this curve of the
    /// shipped table; on a mismatch the message is the code to put there.
    #[test]
    fn the_formats_curve_is_the_shipped_tables() {
        let c = shipped_curve();
        let matches = c.etas == look::CURVE_ETAS
            && c.s == look::CURVE_S
            && c.albedo
                .iter()
                .zip(look::CURVE_ALBEDO.iter())
                .all(|(row, expect)| {
                    row.iter()
                        .zip(expect.iter())
                        .all(|(a, b)| (a - *b as f64).abs() < 1e-5)
                });
        let rows: Vec<String> = c
            .albedo
            .iter()
            .map(|row| {
                let v: Vec<String> = row.iter().map(|a| format!("{a:.6}")).collect();
                format!("    [{}],", v.join(", "))
            })
            .collect();
        assert!(
            matches,
            "lucent_formats::look's curve differs from the shipped table's; replace it with\n\
             pub const CURVE_ETAS: [f32; {}] = {:?};\n\
             pub const CURVE_S: [f32; {}] = {:?};\n\
             pub const CURVE_ALBEDO: [[f32; {}]; {}] = [\n{}\n];",
            c.etas.len(),
            c.etas,
            c.s.len(),
            c.s,
            c.s.len(),
            c.etas.len(),
            rows.join("\n")
        );
    }

    /// Index-matched isotropic scattering has an exact diffuse albedo: the plane albedo at
    /// incidence `mu0` is `1 - sqrt(1 - a) H(a, mu0)` with Chandrasekhar's H function (Radiative
    /// Transfer, 1950, ch. VI), so the cosine-weighted mean is
    /// `1 - 2 sqrt(1 - a) Integral H(a, mu) mu dmu`. The curve's eta = 1 nodes (photon simulation)
    /// agree with it at every albedo node where the H iteration converges (a <= 0.9).
    #[test]
    fn index_matched_albedo_agrees_with_chandrasekhar() {
        let c = shipped_curve();
        assert_eq!(c.etas[0], 1.0);
        let mut checked = 0;
        for (a, &s) in c.s.iter().enumerate() {
            let alpha = 1.0 - (s as f64).powi(2);
            if alpha > 0.9 {
                continue;
            }
            let h = ChandrasekharH::new(alpha);
            let n = 400;
            let moment: f64 = (0..n)
                .map(|k| {
                    let mu = (k as f64 + 0.5) / n as f64;
                    h.at(mu) * mu / n as f64
                })
                .sum();
            let exact = 1.0 - 2.0 * (1.0 - alpha).sqrt() * moment;
            let got = c.albedo[0][a];
            assert!(
                (got - exact).abs() < 0.002 + 0.02 * exact,
                "alpha' {alpha}: simulated diffuse albedo {got:.5}, exact {exact:.5}"
            );
            checked += 1;
        }
        assert!(checked >= 8, "{checked} albedo nodes checked");
    }
}
