//! The BSSRDF diffusion term `S_d`: the directional dipole (Frisvad et al. 2014) and the standard
//! dipole (Jensen et al. 2001), exactly as in METHOD.md sections 3 and 4, and the tabulated
//! model read from the half-space photon simulation ([`tabulated`]).
//!
//! A material's per-channel constants are computed once into [`MaterialRaw`], a plain struct that
//! is also the GPU layout of `struct MaterialRaw` in `shaders/wgsl/inc/bssrdf.wgsl`, so the CPU and
//! the GPU read the same numbers. The WGSL functions have the same names and the same order of
//! operations as the ones here; a test evaluates both on the same cases.
//!
//! Conventions: `w_i` points from `x_i` towards the light; normals are outward unit vectors;
//! lengths are in whatever unit the medium's coefficients were converted to (mm for presets).
//! Fresnel factors at entry and exit are excluded (`S = T(eta, w_i) S_d T(eta, w_o)`).

pub mod albedo;
mod directional;
pub mod energy;
mod fresnel;
pub mod montecarlo;
mod standard;
pub mod tabulated;

pub use directional::sd_directional;
pub use fresnel::{
    c_e, c_phi, fresnel_r, fresnel_t, hemispherical_transmittance, three_c2, two_c1,
};
pub use standard::{sd_standard, standard_fdr, standard_r_total};

use glam::Vec3;
use lucent_formats::material::Medium;
use lucent_formats::scene::BssrdfModel;

/// Smallest reduced extinction allowed, in the medium's length unit: keeps `D = 1 / (3 sigma_t')`
/// finite for a medium that hardly interacts (resolved materials are already checked > 0).
const MIN_SIGMA_T: f32 = 1e-6;
/// Smallest reduced albedo used in `de = 2.131 D / sqrt(alpha')`: merlot's green channel has
/// `sigma_s' = 0`, which would make the extrapolation distance infinite.
const MIN_ALPHA: f32 = 1e-8;

/// Per-material, per-channel constants of both dipoles, in the GPU layout (every field a vec4;
/// xyz = RGB where the field is per channel).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MaterialRaw {
    /// Effective transport coefficient `sigma_tr = sqrt(3 sigma_a sigma_t')` (xyz).
    pub sigma_tr: [f32; 4],
    /// Diffusion coefficient `D = 1 / (3 sigma_t')` (xyz).
    pub d: [f32; 4],
    /// Directional dipole extrapolation distance `de = 2.131 D / sqrt(alpha')` (xyz).
    pub de: [f32; 4],
    /// Extinction `sigma_t = sigma_a + sigma_s` (not reduced; the back-lit distance uses it) (xyz).
    pub sigma_t: [f32; 4],
    /// Reduced albedo `alpha' = sigma_s' / sigma_t'` (xyz).
    pub alpha_p: [f32; 4],
    /// Standard dipole real source depth `z_r = 1 / sigma_t'` (xyz).
    pub z_r: [f32; 4],
    /// Standard dipole virtual source height `z_v = z_r + 4 A D` (xyz).
    pub z_v: [f32; 4],
    /// (eta, C_phi(eta), C_E(eta), A = (1 - C_E(eta)) / (2 C_phi(eta))).
    pub fresnel: [f32; 4],
    /// (norm = 1 / (4 C_phi(1 / eta)), r_min, sampling sigma, 0): `r_min` is the shortest
    /// distance the dipole formulas are evaluated at (a ten-thousandth of the shortest mean free
    /// path), so `r -> 0` and grazing configurations stay finite.
    pub misc: [f32; 4],
    /// The channels' weights in the disk sampler's radial mixture where `x_o` is not lit (xyz;
    /// `crate::sampling::disk::disk_mix` applies the near field): per material, not per texel.
    pub disk_mix: [f32; 4],
    /// The tabulated model's slab on the GPU ([`tabulated::Slab::gpu_raw`], written by
    /// [`tabulated::gpu_slabs`]; zero until then, and unused on the CPU, which holds the slab
    /// itself in [`MaterialSd`]): the channels' radial scales (xyz) and the column of the
    /// material's first cell in the slab texture (w).
    pub slab_scale: [f32; 4],
    /// The channels' radial offsets (xyz) and the row of the material's first cell (w).
    pub slab_offset: [f32; 4],
    /// The Henyey-Greenstein asymmetry `g` (xyz), clamped to `[-1, 1]`: the tabulated model's
    /// slab is read at it (the dipoles see only the reduced coefficients).
    pub g: [f32; 4],
}

impl MaterialRaw {
    /// Precomputes the constants of `medium` (coefficients in the length unit of the positions
    /// that will be passed to the `sd_*` functions).
    pub fn new(medium: &Medium) -> MaterialRaw {
        let eta = medium.eta;
        let sp = medium.sigma_s_prime();
        let mut raw = MaterialRaw::zeroed_raw();
        // Standard dipole boundary term (Jensen et al. 2001; METHOD.md section 4).
        let a_std = {
            let f_dr = standard_fdr(eta);
            (1.0 + f_dr) / (1.0 - f_dr)
        };
        let mut shortest_mfp = f32::INFINITY;
        let mut longest_range_sigma = f32::INFINITY;
        let mut min_sigma_t_p = f32::INFINITY;
        // Per-channel indexing into several parallel arrays reads best as a plain loop.
        #[allow(clippy::needless_range_loop)]
        for c in 0..3 {
            let sigma_a = medium.sigma_a[c].max(0.0);
            let sigma_s_p = sp[c].max(0.0);
            let sigma_t_p = (sigma_a + sigma_s_p).max(MIN_SIGMA_T);
            let alpha_p = sigma_s_p / sigma_t_p;
            let d = 1.0 / (3.0 * sigma_t_p);
            let sigma_tr = (sigma_a / d).sqrt();
            raw.sigma_tr[c] = sigma_tr;
            raw.d[c] = d;
            raw.de[c] = 2.131 * d / alpha_p.max(MIN_ALPHA).sqrt();
            raw.sigma_t[c] = (sigma_a + medium.sigma_s[c].max(0.0)).max(MIN_SIGMA_T);
            raw.alpha_p[c] = alpha_p;
            raw.z_r[c] = 1.0 / sigma_t_p;
            raw.z_v[c] = raw.z_r[c] + 4.0 * a_std * d;
            raw.g[c] = medium.g[c].clamp(-1.0, 1.0);
            shortest_mfp = shortest_mfp.min(1.0 / sigma_t_p);
            longest_range_sigma = longest_range_sigma.min(sigma_tr);
            min_sigma_t_p = min_sigma_t_p.min(sigma_t_p);
        }
        let c_phi_eta = c_phi(eta);
        let c_e_eta = c_e(eta);
        raw.fresnel = [eta, c_phi_eta, c_e_eta, (1.0 - c_e_eta) / (2.0 * c_phi_eta)];
        // Sampling range: the longest sigma_tr range, but never infinite (sigma_a = 0 gives
        // sigma_tr = 0): at least a hundredth of the smallest reduced extinction.
        let sampling = longest_range_sigma.max(0.01 * min_sigma_t_p);
        raw.misc = [
            1.0 / (4.0 * c_phi(1.0 / eta)),
            1e-4 * shortest_mfp,
            sampling,
            0.0,
        ];
        let channels = channel_mix(raw.alpha_p, eta);
        raw.disk_mix = [channels[0], channels[1], channels[2], 0.0];
        raw
    }

    fn zeroed_raw() -> MaterialRaw {
        bytemuck::Zeroable::zeroed()
    }

    /// The relative index of refraction.
    pub fn eta(&self) -> f32 {
        self.fresnel[0]
    }
}

/// The smallest weight of a channel's component in [`channel_mix`], so that no channel starves.
pub const DISK_MIX_FLOOR: f32 = 0.1;

/// Rec. 709 luminance weights, the figure the mixture's weights aim at.
const LUMINANCE: [f32; 3] = [0.2126, 0.7152, 0.0722];

/// The channels' weights of the accumulation's disk sampler mixture (`crate::sampling::disk`) (stored per material in
/// `MaterialRaw::disk_mix`), summing to 1: shared in proportion to each channel's expected share
/// of the luminance, the Rec. 709 weight times the standard dipole's total diffuse reflectance
/// ([`standard_r_total`], Jensen et al. 2001), each channel's part
/// `DISK_MIX_FLOOR + (1 - 3 DISK_MIX_FLOOR) share` so that none falls below the floor.
pub fn channel_mix(alpha_p: [f32; 4], eta: f32) -> [f32; 3] {
    let share: [f32; 3] = std::array::from_fn(|k| {
        let reflectance = standard_r_total(f64::from(alpha_p[k]), f64::from(eta));
        LUMINANCE[k] * reflectance as f32
    });
    let total = share.iter().sum::<f32>().max(1e-30);
    share.map(|x| DISK_MIX_FLOOR + (1.0 - 3.0 * DISK_MIX_FLOOR) * x / total)
}

/// A material's `S_d` under one model, ready to evaluate: its [`MaterialRaw`] constants and,
/// for the tabulated model, its slab of the shipped table ([`tabulated::Slab`]), both made once
/// per material.
#[derive(Debug, Clone)]
pub struct MaterialSd {
    /// The model evaluated.
    pub model: BssrdfModel,
    /// The material's constants.
    pub raw: MaterialRaw,
    /// The tabulated model's slab; `None` for the dipoles, or where the shipped table cannot be
    /// read (then `S_d = 0`: [`check_model`] reports why before a render).
    slab: Option<tabulated::Slab>,
}

impl MaterialSd {
    /// `raw`'s `S_d` under `model`.
    pub fn new(model: BssrdfModel, raw: MaterialRaw) -> MaterialSd {
        let slab = match model {
            BssrdfModel::Tabulated => tabulated::shipped()
                .ok()
                .map(|table| tabulated::Slab::new(table, &raw)),
            BssrdfModel::Directional | BssrdfModel::Standard => None,
        };
        MaterialSd { model, raw, slab }
    }

    /// `S_d(x_i, w_i; x_o)` per channel (`w_i`, `n_o` are ignored by the standard dipole).
    pub fn sd(&self, xi: Vec3, ni: Vec3, wi: Vec3, xo: Vec3, no: Vec3) -> Vec3 {
        let m = &self.raw;
        match (self.model, &self.slab) {
            (BssrdfModel::Directional, _) => sd_directional(m, xi, ni, wi, xo, no),
            (BssrdfModel::Standard, _) => sd_standard(m, xi, xo),
            (BssrdfModel::Tabulated, Some(slab)) => {
                tabulated::sd_tabulated(slab, m, xi, ni, wi, xo, no)
            }
            (BssrdfModel::Tabulated, None) => Vec3::ZERO,
        }
    }
}

/// Whether `model` can render `medium`: every medium for the dipoles, those the shipped table
/// covers for the tabulated model (an error naming the field and the table's range).
pub fn check_model(model: BssrdfModel, medium: &Medium) -> Result<(), String> {
    match model {
        BssrdfModel::Directional | BssrdfModel::Standard => Ok(()),
        BssrdfModel::Tabulated => tabulated::check_medium(medium),
    }
}

/// The `sigma` of the exponential disk-sampling pdf (METHOD.md section 5): the smallest
/// `sigma_tr` over the channels (the longest range), clamped above zero.
pub fn sampling_sigma(m: &MaterialRaw) -> f32 {
    m.misc[2]
}

#[cfg(test)]
mod tests;
