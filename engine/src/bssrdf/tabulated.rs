//! A prototype of a tabulated diffusion profile: `S_d` of a medium at normal incidence as a radial
//! table filled by the half-space photon simulation ([`super::montecarlo`]) with the medium's own
//! coefficients and eta, so that the table's plane integral is the simulated total diffuse
//! reflectance by construction (the property the dipoles lack, docs/BSSRDF.md).
//!
//! The table is piecewise constant over annuli whose radii grow geometrically from a hundredth of
//! a reduced mean free path to many scattering ranges; each value is the simulation's
//! bin-averaged `S_d` (its exitance per entered photon, divided by the bin's area and by
//! `H = Integral T(eta, w_o) cos dw_o`). What it does not hold yet: the dependence on the angle
//! of incidence and the azimuth (the directional effects), and it is not a model a scene can
//! choose; the CPU renderers and the GPU do not read it.

use super::hemispherical_transmittance;
use super::montecarlo::{self, McSetup};
use lucent_formats::material::Medium;

/// Annuli per channel after the central disk.
pub const BINS: usize = 64;

/// Innermost radius, in reduced mean free paths `1 / sigma_t'`.
const INNER_MFP: f64 = 0.01;

/// Outermost radius, in scattering ranges `1 / sigma_tr`: the profile falls as
/// `exp(-sigma_tr r)`, so what lies beyond is below 1e-7 of the total.
const OUTER_RANGES: f64 = 20.0;

/// One channel's table.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelTable {
    /// Bin edges (length unit of the coefficients), from 0.
    pub edges: Vec<f64>,
    /// Bin-averaged `S_d` per bin (per unit area and steradian).
    pub sd: Vec<f64>,
    /// The simulation's total exitant fraction per entered photon, everything that left.
    pub total_exitant: f64,
}

impl ChannelTable {
    /// `S_d` at distance `r` from the point of incidence (0 beyond the table).
    pub fn eval(&self, r: f64) -> f64 {
        if r.is_nan() || r < 0.0 || r >= *self.edges.last().expect("edges") {
            return 0.0;
        }
        let k = self.edges.partition_point(|&e| e <= r) - 1;
        self.sd[k]
    }

    /// `Integral over the plane of S_d dA`, exactly (the bins are annuli).
    pub fn plane_integral(&self) -> f64 {
        self.edges
            .windows(2)
            .zip(&self.sd)
            .map(|(e, s)| s * std::f64::consts::PI * (e[1] * e[1] - e[0] * e[0]))
            .sum()
    }
}

/// The three channels' tables of a medium.
#[derive(Debug, Clone, PartialEq)]
pub struct RadialTable {
    pub channels: [ChannelTable; 3],
    /// `H(eta)`: the exitance of a direction-independent `S_d` per unit of its plane integral.
    pub h: f64,
}

impl RadialTable {
    /// Simulates `photons` photons per channel at normal incidence. A channel that does not
    /// absorb has no scattering range to end the table at, and one that does not scatter has no
    /// profile: both are errors naming the channel and its values.
    pub fn simulate(medium: &Medium, photons: u64, seed: u64) -> Result<RadialTable, String> {
        let mut channels = Vec::with_capacity(3);
        for c in 0..3 {
            let (sigma_a, sigma_s, g) = (
                medium.sigma_a[c] as f64,
                medium.sigma_s[c] as f64,
                medium.g[c] as f64,
            );
            if !(sigma_a > 0.0 && sigma_s > 0.0) {
                return Err(format!(
                    "channel {c}: sigma_a = {sigma_a}, sigma_s = {sigma_s}; a radial table \
                     needs absorption (to end it) and scattering (to fill it)"
                ));
            }
            let sigma_t_p = sigma_a + sigma_s * (1.0 - g);
            let sigma_tr = (3.0 * sigma_a * sigma_t_p).sqrt();
            let (inner, outer) = (INNER_MFP / sigma_t_p, OUTER_RANGES / sigma_tr);
            let ratio = (outer / inner).powf(1.0 / BINS as f64);
            let mut edges = vec![0.0];
            edges.extend((0..=BINS).map(|k| inner * ratio.powi(k as i32)));
            let mc = montecarlo::simulate(&McSetup {
                sigma_a,
                sigma_s,
                g,
                eta: medium.eta as f64,
                incidence_deg: 0.0,
                photons,
                seed: seed.wrapping_add(c as u64 * 1_000_003),
                edges: edges.clone(),
                // The whole circle: every exit point counts as "forward".
                sector: std::f64::consts::PI,
            });
            channels.push(ChannelTable {
                edges,
                sd: mc.forward,
                total_exitant: mc.total_exitant,
            });
        }
        Ok(RadialTable {
            channels: channels.try_into().expect("three channels"),
            h: hemispherical_transmittance(medium.eta),
        })
    }

    /// Per channel, the fraction of the entered light the table lets out: `H Integral S_d dA`.
    pub fn exitant_fraction(&self) -> [f64; 3] {
        std::array::from_fn(|c| self.h * self.channels[c].plane_integral())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bssrdf::energy;
    use lucent_formats::material::preset;

    /// The table's plane integral times `H` is the total diffuse reflectance of an independent
    /// simulation (another seed, no bins), for a high-albedo and a strongly absorbing medium.
    #[test]
    fn plane_integral_is_the_simulated_total_diffuse_reflectance() {
        for name in ["ketchup", "skin1"] {
            let medium = preset(name).expect("a preset").medium;
            let table = RadialTable::simulate(&medium, 20_000, 3).expect("absorbing media");
            let independent = energy::monte_carlo_exitant_fraction(&medium, 20_000, 4);
            for (c, got) in table.exitant_fraction().iter().enumerate() {
                let (want, err) = independent[c];
                eprintln!("{name} channel {c}: table {got:.4}, simulation {want:.4} +- {err:.4}");
                assert!(
                    (got - want).abs() < 4.0 * err * 2f64.sqrt() + 2e-3 * want,
                    "{name} channel {c}: table {got}, simulation {want} +- {err}"
                );
            }
        }
    }

    #[test]
    fn lookups_and_refusals() {
        let medium = preset("skin1").expect("a preset").medium;
        let table = RadialTable::simulate(&medium, 2_000, 1).expect("an absorbing medium");
        let red = &table.channels[0];
        // Monotone falloff far from the entry point, zero past the table and for bad radii.
        let (near, far) = (red.eval(1.0), red.eval(10.0));
        assert!(near > far && far > 0.0, "{near} {far}");
        assert_eq!(red.eval(1e9), 0.0);
        assert_eq!(red.eval(f64::NAN), 0.0);
        assert_eq!(red.eval(-1.0), 0.0);
        let spectralon = preset("spectralon").expect("a preset").medium;
        let err = RadialTable::simulate(&spectralon, 64, 1).expect_err("no absorption");
        assert!(
            err.contains("channel 0") && err.contains("sigma_a = 0"),
            "{err}"
        );
    }
}
