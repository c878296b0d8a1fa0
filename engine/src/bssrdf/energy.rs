//! The energy a half-space returns: each model's total diffuse reflectance beside the photon
//! simulation's, and Chandrasekhar's exact result for index-matched isotropic scattering.
//!
//! At normal incidence a model returns the fraction `H Integral S_d dA` of the light that entered
//! (METHOD.md section 3: `S = T(eta, w_i) S_d T(eta, w_o)`, so integrating over the outgoing
//! hemisphere gives `S_d` times `H = Integral T(eta, w_o) cos dw_o`). The directional dipole
//! normalises with `H ~ 4 pi C_phi(1 / eta)` (the fit agrees with exact quadrature to 2e-3), and
//! the same factor is used for every model here (the numbers docs/BSSRDF.md quotes). The photon
//! simulation ([`super::montecarlo`]) scores the same quantity: everything that leaves, per
//! entered photon.

use super::{MaterialRaw, c_phi, montecarlo};
use glam::Vec3;
use lucent_formats::material::Medium;
use lucent_formats::scene::BssrdfModel;

/// `Integral over the plane of f(r) dA = Integral 2 pi r f(r) dr` for a radial profile, with the
/// substitution `r = e^t` (profiles peak within a mean free path and decay over `1 / sigma_tr`),
/// composite Simpson in f64 from `r_lo` to `r_hi`, plus the disk inside `r_lo`.
pub fn plane_integral(f: &dyn Fn(f32) -> f64, r_lo: f64, r_hi: f64) -> f64 {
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

/// Integration range of channel `c` of `m`: from far inside a mean free path to where
/// `exp(-sigma_tr r)` or the dipole's `1 / r^3` far field has died out.
pub fn integration_range(m: &MaterialRaw, c: usize) -> (f64, f64) {
    let mfp = 1.0 / (3.0 * m.d[c] as f64);
    let r_hi = (60.0 / m.sigma_tr[c] as f64).min(1e5 * mfp);
    (1e-6 * mfp, r_hi)
}

/// The fraction of the light entering at normal incidence that `model` lets out again, per
/// channel: `4 pi C_phi(1 / eta) Integral S_d dA` (entry Fresnel factor excluded).
pub fn model_exitant_fraction(model: BssrdfModel, m: &MaterialRaw) -> [f64; 3] {
    let n = Vec3::Z;
    let norm = 4.0 * std::f64::consts::PI * c_phi(1.0 / m.eta()) as f64;
    let material = super::MaterialSd::new(model, *m);
    std::array::from_fn(|c| {
        let f = |r: f32| {
            let xo = Vec3::new(r, 0.0, 0.0);
            material.sd(Vec3::ZERO, n, n, xo, n)[c] as f64
        };
        let (lo, hi) = integration_range(m, c);
        norm * plane_integral(&f, lo, hi)
    })
}

/// The photon simulation's exitant fraction at normal incidence, per channel, with its standard
/// error: everything that leaves the half-space per entered photon. A channel without absorption
/// returns exactly everything (each photon leaves eventually), which the simulation would need
/// unboundedly long walks to show, so it is given as 1 with no error.
pub fn monte_carlo_exitant_fraction(medium: &Medium, photons: u64, seed: u64) -> [(f64, f64); 3] {
    std::array::from_fn(|c| {
        if medium.sigma_a[c] <= 0.0 {
            return (1.0, 0.0);
        }
        let setup = montecarlo::McSetup {
            sigma_a: medium.sigma_a[c] as f64,
            sigma_s: medium.sigma_s[c] as f64,
            g: medium.g[c] as f64,
            eta: medium.eta as f64,
            incidence_deg: 0.0,
            photons,
            seed: seed.wrapping_add(c as u64 * 1_000_003),
            edges: vec![0.0, 1e30],
            sector: std::f64::consts::PI,
        };
        let r = montecarlo::simulate(&setup);
        (r.total_exitant, r.total_exitant_err)
    })
}

/// One material's energy audit: each model's exitant fraction beside the simulation's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Audit {
    pub directional: [f64; 3],
    pub standard: [f64; 3],
    /// None where the shipped table does not cover the medium.
    pub tabulated: Option<[f64; 3]>,
    /// Monte Carlo mean and standard error per channel.
    pub monte_carlo: [(f64, f64); 3],
}

impl Audit {
    /// Runs the models' integrals and the simulation (`photons` per channel) for `medium`.
    pub fn new(medium: &Medium, photons: u64, seed: u64) -> Audit {
        let m = MaterialRaw::new(medium);
        Audit {
            directional: model_exitant_fraction(BssrdfModel::Directional, &m),
            standard: model_exitant_fraction(BssrdfModel::Standard, &m),
            tabulated: super::tabulated::check_medium(medium)
                .ok()
                .map(|()| model_exitant_fraction(BssrdfModel::Tabulated, &m)),
            monte_carlo: monte_carlo_exitant_fraction(medium, photons, seed),
        }
    }

    /// The model's exitant fractions (None: the tabulated model does not cover the medium).
    pub fn model(&self, model: BssrdfModel) -> Option<[f64; 3]> {
        match model {
            BssrdfModel::Directional => Some(self.directional),
            BssrdfModel::Standard => Some(self.standard),
            BssrdfModel::Tabulated => self.tabulated,
        }
    }

    /// Per channel, the model's fraction divided by the simulation's. A channel that does not
    /// scatter at all (merlot's green and blue) returns nothing in the simulation: the ratio is
    /// 1 if the model agrees and infinite if it returns light.
    pub fn ratio(&self, model: BssrdfModel) -> Option<[f64; 3]> {
        let m = self.model(model)?;
        Some(std::array::from_fn(|c| {
            match (m[c], self.monte_carlo[c].0) {
                (0.0, 0.0) => 1.0,
                (_, 0.0) => f64::INFINITY,
                (m, mc) => m / mc,
            }
        }))
    }

    /// The largest relative deviation from the simulation over the channels, `max |ratio - 1|`
    /// (None where the model does not cover the medium).
    pub fn worst_error(&self, model: BssrdfModel) -> Option<f64> {
        let ratio = self.ratio(model)?;
        Some(ratio.iter().map(|r| (r - 1.0).abs()).fold(0.0, f64::max))
    }

    /// Among the models that cover the medium, the one whose worst channel is closest to the
    /// simulation.
    pub fn closest(&self) -> BssrdfModel {
        BssrdfModel::ALL
            .into_iter()
            .filter_map(|m| Some((m, self.worst_error(m)?)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(BssrdfModel::Directional, |(m, _)| m)
    }
}

/// Chandrasekhar's H-function for isotropic scattering of single-scattering albedo `a`, by
/// iterating `1 / H(mu) = sqrt(1 - a) + (a / 2) Integral_0^1 mu' H(mu') / (mu + mu') dmu'` on a
/// midpoint grid (Chandrasekhar, Radiative Transfer, 1950, ch. V). 500 nodes and 200 iterations
/// agree with 2000 nodes to 1e-5 for `a <= 0.9`.
pub fn chandrasekhar_h(a: f64, mu: f64) -> f64 {
    ChandrasekharH::new(a).at(mu)
}

/// Chandrasekhar's H-function of one albedo, iterated once on its grid ([`chandrasekhar_h`])
/// and then read anywhere.
pub struct ChandrasekharH {
    a: f64,
    nodes: Vec<f64>,
    h: Vec<f64>,
}

impl ChandrasekharH {
    pub fn new(a: f64) -> ChandrasekharH {
        let n = 500;
        let nodes: Vec<f64> = (0..n).map(|k| (k as f64 + 0.5) / n as f64).collect();
        let mut f = ChandrasekharH {
            a,
            h: vec![1.0; n],
            nodes,
        };
        for _ in 0..200 {
            f.h = f.nodes.iter().map(|&m| f.at(m)).collect();
        }
        f
    }

    /// `H(mu)` from the grid's values: one more step of the iteration at `mu`.
    pub fn at(&self, mu: f64) -> f64 {
        let integral = self
            .nodes
            .iter()
            .zip(&self.h)
            .map(|(&x, &hx)| x * hx / (mu + x))
            .sum::<f64>()
            / self.nodes.len() as f64;
        1.0 / ((1.0 - self.a).sqrt() + 0.5 * self.a * integral)
    }
}

/// Radiance reflected by an index-matched half-space of isotropic scatterers (albedo `a`) lit by
/// a collimated beam of irradiance `e` from the direction cosine `mu0`, seen from the direction
/// cosine `mu`: `L = e (a / 4 pi) mu0 H(mu) H(mu0) / (mu + mu0)` (Chandrasekhar 1950, ch. IV,
/// the diffuse reflection of a semi-infinite atmosphere; single and multiple scattering).
pub fn chandrasekhar_radiance(a: f64, e: f64, mu0: f64, mu: f64) -> f64 {
    e * a / (4.0 * std::f64::consts::PI) * mu0 * chandrasekhar_h(a, mu) * chandrasekhar_h(a, mu0)
        / (mu + mu0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use lucent_formats::material::preset;

    /// The standard dipole's plane integral is its closed form (Jensen et al. 2001) times the
    /// common factor `4 pi C_phi(1 / eta) / pi` (R_d = pi S_d).
    #[test]
    fn standard_exitant_fraction_is_the_closed_form() {
        let m = MaterialRaw::new(&preset("skin1").expect("a preset").medium);
        let got = model_exitant_fraction(BssrdfModel::Standard, &m);
        for (c, got) in got.iter().enumerate() {
            let want = super::super::standard_r_total(m.alpha_p[c] as f64, m.eta() as f64)
                * 4.0
                * c_phi(1.0 / m.eta()) as f64;
            assert!(
                (got / want - 1.0).abs() < 1e-3,
                "channel {c}: {got} vs {want}"
            );
        }
    }

    /// Forward-scattering media (Narasimhan et al. 2006, g 0.55 to 0.98), where the table's `g`
    /// axis matters: the simulation runs the medium's own coefficients and phase function (not the
    /// reduced ones the table is indexed by), and the tabulated model returns what it returns
    /// within 4 % (plus four standard errors) in every channel, between its `g` nodes (coffee's
    /// 0.907 lies between 0.875 and 0.9375). Read through the similarity relation alone (a
    /// `g = 0` table) coffee came out 2.6 times too bright.
    #[test]
    fn forward_scattering_media_return_the_simulated_energy() {
        for name in ["coffee", "soymilk", "grapefruit", "beer"] {
            let medium = preset(name).expect("a preset").medium;
            for eta in [medium.eta, 1.0] {
                let audit = Audit::new(&Medium { eta, ..medium }, 20_000, 7);
                let tabulated = audit.tabulated.expect("inside the table");
                for (c, (&got, &(mc, err))) in tabulated.iter().zip(&audit.monte_carlo).enumerate()
                {
                    eprintln!(
                        "{name} eta {eta} channel {c}: tabulated {got:.5} vs {mc:.5} +- {err:.5}"
                    );
                    assert!(
                        (got - mc).abs() <= 0.04 * mc + 4.0 * err,
                        "{name} at eta {eta}, channel {c}: tabulated {got} vs simulated {mc} +- {err}"
                    );
                }
            }
        }
    }

    /// Ketchup's green and blue barely scatter: the directional dipole returns far more light
    /// than the simulation, the standard dipole is within 25 %, and the tabulated model (the
    /// simulation's own table) is named closest; a medium without absorption returns everything.
    #[test]
    fn ketchup_audit_names_the_tabulated_model_closest() {
        let audit = Audit::new(&preset("ketchup").expect("a preset").medium, 4096, 2);
        let directional = audit.ratio(BssrdfModel::Directional).expect("every medium");
        assert!(
            directional[1] > 10.0 && directional[2] > 10.0,
            "{directional:?}"
        );
        let standard = audit
            .worst_error(BssrdfModel::Standard)
            .expect("every medium");
        assert!(standard < 0.25, "{audit:?}");
        assert_eq!(audit.closest(), BssrdfModel::Tabulated);
        for (mc, err) in audit.monte_carlo {
            assert!(mc > 0.0 && err > 0.0 && err < 0.05 * mc, "{mc} +- {err}");
        }
        let spectralon = Audit::new(&preset("spectralon").expect("a preset").medium, 64, 1);
        assert_eq!(spectralon.monte_carlo, [(1.0, 0.0); 3]);
        let merlot = Audit::new(&preset("merlot").expect("a preset").medium, 256, 1);
        assert!(
            merlot
                .ratio(BssrdfModel::Directional)
                .expect("every medium")[1]
                .is_infinite()
        );
    }
}
