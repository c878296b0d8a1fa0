//! The tabulated model: `S_d` read from a table filled by the engine's own half-space photon
//! simulation ([`super::montecarlo`]), over the relative index `eta`, the reduced albedo
//! `alpha'`, the cosine of the angle of incidence, the distance from the point of incidence and
//! the azimuth of the exit point around it, so that the directional effects the simulation shows
//! stay in the model and its plane integral is the simulated total diffuse reflectance (the
//! property both dipoles lack, docs/BSSRDF.md "Energy").
//!
//! **Units.** The table is dimensionless: lengths in reduced mean free paths `1 / sigma_t'` and
//! `S_d` per squared mean free path, simulated with `sigma_t' = 1`, `sigma_s' = alpha'` and
//! Henyey-Greenstein asymmetry `g` (`sigma_s = alpha' / (1 - g)`), so a medium is looked up by
//! its reduced coefficients and its `g`. `S_d(r) = sigma_t'^2 S_table(sigma_t' r)`.
//!
//! **Why `g` is an axis.** The similarity relation (METHOD.md section 3: a medium of asymmetry
//! `g` scatters like one of reduced coefficients and `g = 0`) holds where light has scattered
//! many times before it leaves; where it leaves after a few events (low albedo: coffee, beer)
//! a forward-scattering medium sends its light deeper than the reduced isotropic one and returns
//! less (coffee at eta 1.3: a `g = 0` table returns 2.6 times the simulated energy). So the
//! table is simulated at `g` nodes too, for the albedos where it matters: at `alpha' >= 0.974`
//! (`s <= 0.16`) the `g = 0` slice is read for every `g` ([`Table::g_first_s`]; a test measures
//! the similarity there). A negative `g` reads `g = 0` (through the similarity relation); one
//! above the last node reads the last node.
//!
//! **Convention** (the one the renderers use for both dipoles, `S = T(eta, w_i) S_d T(eta, w_o)`):
//! the simulation starts photons with weight 1 after they have entered, so `T(eta, w_i)` is not
//! in the table; it scores the radiant exitance per entered photon, which is divided by
//! `H(eta) = Integral T(eta, w_o) cos dw_o` (exact quadrature, `pi` at eta = 1) so that the
//! renderers' outgoing `T(eta, w_o)` restores it. Each slice is scaled so that `H` times the plane
//! integral of its interpolant equals the simulated total exitant fraction (the bins hold
//! bin averages; the scale corrects only the piecewise-linear reading of them, by under 1 %).
//!
//! **Layout and reading** ([`Table::eval`]): multilinear in `eta`, `-log2(1 - g)` (the nodes
//! are evenly spaced in it), `s = sqrt(1 - alpha')` (the
//! scattering range in mean free paths is `1 / (sqrt(3) s)`: nodes in `s` are dense where the
//! albedo is near 1) and `cos theta_i`. Each albedo node has its own radial grid, log-spaced from
//! [`Table::inner`] to `outer(s) = outer_mfp + outer_ranges / (sqrt(3) s)`, read linearly between
//! bin centres in the log coordinate; the azimuth `phi` (0: the exit point lies where the refracted
//! light travels, away from the light) covers `[0, pi]` (the profile is symmetric about the plane
//! of incidence), read linearly between bin centres.
//!
//! On a curved surface the distance is the chord `|x_o - x_i|`, `theta_i` is measured from the
//! normal at `x_i` and `phi` in its tangent plane; the table describes a flat half-space, and
//! where `x_o` leaves `x_i`'s tangent plane (thin parts, curvature) the value is scaled by the
//! diffusion exitant flux through the true `x_o` and `n_o` over that on the plane
//! ([`sd_tabulated`]; docs/BSSRDF.md, docs/TRUTH.md).

mod build;
mod file;
mod slab;

pub use build::{BuildOptions, build, simulate_slice, slice_photons, slice_plane_integral};
pub use file::{FORMAT_VERSION, decode, encode};
pub use slab::{
    CELLS_HIGH, CELLS_WIDE, GpuSlabs, MATERIAL_CELLS, SLAB_CAPACITY, SLABS_PER_ROW, Slab,
    SlabPoint, TEXTURE_MAX, distinct_materials, gpu_slabs, slot_origin, texture_size,
};

use super::MaterialRaw;
use glam::Vec3;
use lucent_formats::material::Medium;
use std::sync::OnceLock;

/// The shipped table (`lucent bssrdf --tabulate` regenerates it; docs/BSSRDF.md).
const SHIPPED: &[u8] = include_bytes!("shipped.sdtable");

/// A tabulated `S_d` in reduced mean free paths.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Relative indices of refraction, increasing.
    pub etas: Vec<f32>,
    /// Henyey-Greenstein asymmetry nodes, increasing from 0, below 1.
    pub g: Vec<f32>,
    /// The first albedo node with its own slices at the nodes `g > 0`: the albedo nodes before
    /// it (the highest albedos) read their `g = 0` slice at every `g`.
    pub g_first_s: usize,
    /// Albedo nodes `s = sqrt(1 - alpha')`, increasing (the albedo decreasing).
    pub s: Vec<f32>,
    /// `cos theta_i` nodes, increasing.
    pub cos_i: Vec<f32>,
    /// Radial bins per slice.
    pub radial: usize,
    /// Azimuth bins over `[0, pi]` per radial bin.
    pub azimuth: usize,
    /// Origin of the radial log coordinate, in mean free paths: bin `k >= 1` spans
    /// `inner (outer / inner)^(k / radial)` to the next such radius; bin 0 is the whole disk
    /// inside bin 1.
    pub inner: f32,
    /// `outer(s) = outer_mfp + outer_ranges / (sqrt(3) s)`, in mean free paths.
    pub outer_mfp: f32,
    pub outer_ranges: f32,
    /// Photons simulated per slice ([`slice_photons`]: more at the lowest albedos).
    pub photons: u64,
    /// `S_d / alpha'` per squared mean free path, indexed `[eta][s][cos_i][radial][azimuth]`.
    /// Divided by the albedo because at low albedo the profile is nearly proportional to it
    /// (single scattering dominates), so interpolating between albedo nodes stays accurate there.
    /// These are the slices at `g = 0`.
    pub values: Vec<f32>,
    /// The same at the nodes `g > 0` and albedo nodes from [`Table::g_first_s`], indexed
    /// `[eta][g - 1][s - g_first_s][cos_i][radial][azimuth]`.
    pub anisotropic: Vec<f32>,
}

/// One slice's node: indices into [`Table::etas`], [`Table::g`], [`Table::s`] and
/// [`Table::cos_i`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Node {
    pub eta: usize,
    pub g: usize,
    pub s: usize,
    pub cos_i: usize,
}

/// What the table is read at for one channel of a medium: its relative index, reduced albedo
/// `alpha' = sigma_s' / (sigma_a + sigma_s')` and asymmetry `g`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableMedium {
    pub eta: f32,
    pub alpha: f32,
    pub g: f32,
}

/// The table's coordinate along its `g` axis, `-log2(1 - g)`: the forward peak reaches about
/// `1 / (1 - g)` scattering lengths, and the nodes halve `1 - g` from one to the next.
fn g_coordinate(g: f32) -> f32 {
    -(1.0 - g.clamp(0.0, 0.999_999)).log2()
}

/// Where a point falls between two nodes of an axis: the lower node and the weight of the upper.
fn bracket(nodes: &[f32], x: f32) -> (usize, f32) {
    let n = nodes.len();
    // NaN is read as the first node.
    if n == 1 || x.is_nan() || x <= nodes[0] {
        return (0, 0.0);
    }
    if x >= nodes[n - 1] {
        return (n - 2, 1.0);
    }
    let k = nodes.partition_point(|&v| v <= x) - 1;
    (k, (x - nodes[k]) / (nodes[k + 1] - nodes[k]))
}

impl Table {
    /// Outer edge of the radial grid of albedo node `s`, in mean free paths.
    pub fn outer(&self, s: f32) -> f32 {
        self.outer_mfp + self.outer_ranges / (3f32.sqrt() * s)
    }

    /// Every node that has a slice of its own, in the order the slices are stored: the `g = 0`
    /// slices `[eta][s][cos_i]`, then [`Table::anisotropic`]'s.
    pub fn nodes(&self) -> Vec<Node> {
        let (ne, ng, ns, nc) = (
            self.etas.len(),
            self.g.len(),
            self.s.len(),
            self.cos_i.len(),
        );
        let mut nodes = Vec::new();
        for eta in 0..ne {
            for s in 0..ns {
                nodes.extend((0..nc).map(|cos_i| Node {
                    eta,
                    g: 0,
                    s,
                    cos_i,
                }));
            }
        }
        for eta in 0..ne {
            for g in 1..ng {
                for s in self.g_first_s.min(ns)..ns {
                    nodes.extend((0..nc).map(|cos_i| Node { eta, g, s, cos_i }));
                }
            }
        }
        nodes
    }

    /// The values of `node`'s slice (the `g = 0` slice for an albedo node before
    /// [`Table::g_first_s`]).
    pub fn slice(&self, node: Node) -> &[f32] {
        let len = self.radial * self.azimuth;
        let Node { eta, g, s, cos_i } = node;
        let nc = self.cos_i.len();
        if g == 0 || s < self.g_first_s {
            let start = ((eta * self.s.len() + s) * nc + cos_i) * len;
            return &self.values[start..start + len];
        }
        let ns = self.s.len() - self.g_first_s;
        let row = (eta * (self.g.len() - 1) + g - 1) * ns + s - self.g_first_s;
        let start = (row * nc + cos_i) * len;
        &self.anisotropic[start..start + len]
    }

    /// The radial bin position of `r` (mean free paths) on the grid of albedo node `s`, in bin
    /// units: bin `k` spans `[k, k + 1)`, its centre at `k + 0.5`.
    pub fn radial_position(&self, s: f32, r: f32) -> f32 {
        let r = r.max(self.inner * 1e-3);
        (r / self.inner).ln() / (self.outer(s) / self.inner).ln() * self.radial as f32
    }

    /// One slice's value at radial position `u` (bin units) and azimuth `phi` in `[0, pi]`:
    /// log-linear in r and linear in phi between bin centres, constant inside the first
    /// centre, zero from the outer edge.
    pub fn slice_value(&self, slice: &[f32], u: f32, phi: f32) -> f32 {
        let nr = self.radial;
        if u.is_nan() || u >= nr as f32 {
            return 0.0;
        }
        let t = (u - 0.5).max(0.0);
        let k0 = (t as usize).min(nr - 1);
        let fk = t - k0 as f32;
        let v = (phi / std::f32::consts::PI * self.azimuth as f32 - 0.5)
            .clamp(0.0, (self.azimuth - 1) as f32);
        let j0 = (v as usize).min(self.azimuth - 1);
        let j1 = (j0 + 1).min(self.azimuth - 1);
        let fj = v - j0 as f32;
        let at = |k: usize, j: usize| {
            if k < nr {
                slice[k * self.azimuth + j]
            } else {
                0.0
            }
        };
        let row = |k: usize| at(k, j0) * (1.0 - fj) + at(k, j1) * fj;
        let (near, far) = (row(k0), row(k0 + 1));
        // Log-linear in r between centres where both are lit: the profile falls exponentially,
        // and a straight line between two points of a convex curve overestimates the tail.
        if near > 0.0 && far > 0.0 {
            near * (far / near).powf(fk)
        } else {
            near * (1.0 - fk) + far * fk
        }
    }

    /// The `g` node below `g` and the upper node's weight, linear in [`g_coordinate`] (a NaN or
    /// negative `g` reads node 0, one above the last node the last).
    fn g_bracket(&self, g: f32) -> (usize, f32) {
        let g = if g.is_nan() { 0.0 } else { g };
        let (k, f) = bracket(&self.g, g);
        if f <= 0.0 || f >= 1.0 {
            return (k, f);
        }
        let (lo, hi) = (g_coordinate(self.g[k]), g_coordinate(self.g[k + 1]));
        (k, ((g_coordinate(g) - lo) / (hi - lo)).clamp(0.0, 1.0))
    }

    /// `S_d` per squared mean free path at distance `r` (mean free paths) and azimuth `phi`
    /// (radians, `[0, pi]`) for light entering at `cos_i` into `medium`. Inputs outside the
    /// table are clamped to its edges ([`check_medium`] refuses such media before a render; a
    /// negative `g` reads 0).
    pub fn eval(&self, medium: TableMedium, cos_i: f32, r: f32, phi: f32) -> f32 {
        let TableMedium { eta, alpha, g } = medium;
        let alpha = if alpha.is_nan() {
            0.0
        } else {
            alpha.clamp(0.0, 1.0)
        };
        let s = (1.0 - alpha).sqrt();
        let (e0, fe) = bracket(&self.etas, eta);
        let (a0, fa) = bracket(&self.s, s);
        let (c0, fc) = bracket(&self.cos_i, cos_i);
        let (g0, fg) = self.g_bracket(g);
        let phi = if phi.is_nan() {
            0.5 * std::f32::consts::PI
        } else {
            phi
        };
        let mut sum = 0.0;
        let pairs = |f: f32| [(0, 1.0 - f), (1, f)];
        for (de, we) in pairs(fe) {
            let eta = (e0 + de).min(self.etas.len() - 1);
            for (dg, wg) in pairs(fg) {
                let g = (g0 + dg).min(self.g.len() - 1);
                for (da, wa) in pairs(fa) {
                    let s = (a0 + da).min(self.s.len() - 1);
                    let u = self.radial_position(self.s[s], r);
                    for (dc, wc) in pairs(fc) {
                        let w = we * wg * wa * wc;
                        if w > 0.0 {
                            let cos_i = (c0 + dc).min(self.cos_i.len() - 1);
                            let node = Node { eta, g, s, cos_i };
                            sum += w * self.slice_value(self.slice(node), u, phi);
                        }
                    }
                }
            }
        }
        sum * alpha
    }

    /// The largest reduced extinction (per length unit) whose `S_d = sigma_t'^2 S_table`
    /// stays a thousand times below the largest f32, so that the renderers' products with
    /// areas and irradiance stay finite too.
    pub fn max_sigma_t_prime(&self) -> f32 {
        let peak = self.values.iter().fold(f32::MIN_POSITIVE, |m, &v| m.max(v));
        (f32::MAX / 1e3 / peak).sqrt()
    }

    /// The highest reduced albedo the table covers (its smallest `s` node). Below its lowest
    /// albedo node [`Table::eval`] reads that node's `S_d / alpha'` times `alpha'`: the
    /// single-scattering limit, exact as `alpha'` tends to 0, so every albedo from 0 up is read.
    pub fn max_albedo(&self) -> f32 {
        1.0 - self.s[0].powi(2)
    }
}

/// The shipped table, or where it does not decode a table of one slice that covers only albedo
/// 0 (so every slab of it reads 0; [`check_medium`] then refuses the model, so no render uses
/// it): what the GPU's slab buffer is made from.
fn shipped_or_empty() -> &'static Table {
    static EMPTY: OnceLock<Table> = OnceLock::new();
    shipped().unwrap_or_else(|_| {
        EMPTY.get_or_init(|| Table {
            etas: vec![1.0],
            g: vec![0.0],
            g_first_s: 1,
            s: vec![1.0],
            cos_i: vec![1.0],
            radial: 1,
            azimuth: 1,
            inner: 0.01,
            outer_mfp: 2.0,
            outer_ranges: 16.0,
            photons: 0,
            values: vec![0.0],
            anisotropic: Vec::new(),
        })
    })
}

/// [`gpu_slabs`] of the shipped table for `materials` (each one's slab fields written into it).
pub fn shipped_gpu_slabs(materials: &mut [MaterialRaw]) -> GpuSlabs {
    gpu_slabs(shipped_or_empty(), materials)
}

/// The shipped table, decoded once.
pub fn shipped() -> Result<&'static Table, String> {
    static TABLE: OnceLock<Result<Table, String>> = OnceLock::new();
    TABLE
        .get_or_init(|| decode(SHIPPED).map_err(|e| format!("the shipped S_d table: {e}")))
        .as_ref()
        .map_err(Clone::clone)
}

/// Whether the shipped table covers `medium`, as an error naming the field, its value and the
/// limit: the index inside the table's nodes, every channel's reduced albedo at most
/// [`Table::max_albedo`] (which refuses albedo 1, `sigma_a = 0`: without absorption the profile
/// has no finite range), some channel that scatters (a medium of albedo 0 in every channel has no
/// subsurface light; one such channel, merlot's green, is exactly `S_d = 0`), `sigma_t' > 0`,
/// `-1 < g < 1`, finite coefficients, and a reduced extinction low enough that
/// `S_d = sigma_t'^2 S_table` stays finite in f32.
pub fn check_medium(medium: &Medium) -> Result<(), String> {
    check_medium_against(shipped()?, medium)
}

/// [`check_medium`] against `table`.
pub fn check_medium_against(table: &Table, medium: &Medium) -> Result<(), String> {
    let hi = table.max_albedo();
    let (e_lo, e_hi) = (table.etas[0], table.etas[table.etas.len() - 1]);
    if !(e_lo..=e_hi).contains(&medium.eta) {
        return Err(format!(
            "eta = {} is outside the tabulated model's range {e_lo} to {e_hi}",
            medium.eta
        ));
    }
    let sp = medium.sigma_s_prime();
    let limit = table.max_sigma_t_prime();
    for (c, name) in ["red", "green", "blue"].iter().enumerate() {
        let (sigma_a, sigma_s, g) = (medium.sigma_a[c], medium.sigma_s[c], medium.g[c]);
        if !(g > -1.0 && g < 1.0) {
            return Err(format!(
                "g = {g} ({name}) is not a Henyey-Greenstein asymmetry (expected -1 < g < 1)"
            ));
        }
        if !(sigma_a >= 0.0 && sigma_s >= 0.0 && sigma_a.is_finite() && sigma_s.is_finite()) {
            return Err(format!(
                "sigma_a = {sigma_a}, sigma_s = {sigma_s} ({name}) are not coefficients \
                 (expected finite values >= 0)"
            ));
        }
        let sigma_t_p = sigma_a + sp[c];
        if sigma_t_p <= 0.0 {
            return Err(format!(
                "sigma_a + sigma_s' = 0 ({name}): light would never interact (expected a \
                 positive extinction)"
            ));
        }
        if sigma_t_p > limit {
            return Err(format!(
                "sigma_a + sigma_s' = {sigma_t_p} ({name}) is too dense for the tabulated model \
                 (expected at most {limit} per length unit: S_d = sigma_t'^2 S_table would \
                 overflow)"
            ));
        }
        let alpha = sp[c] / sigma_t_p;
        if alpha > hi {
            let why = if sigma_a == 0.0 {
                "sigma_a = 0: without absorption the light spreads without bound, and no table of \
                 finite size holds its profile"
            } else {
                "beyond the table's highest albedo node"
            };
            return Err(format!(
                "the reduced albedo sigma_s' / (sigma_a + sigma_s') = {alpha} ({name}; sigma_a = \
                 {sigma_a}, sigma_s = {sigma_s}, g = {g}) is above the tabulated model's range \
                 0 to {hi} ({why}; expected sigma_a >= {} sigma_s')",
                (1.0 - hi) / hi
            ));
        }
    }
    if sp.iter().all(|&v| v == 0.0) {
        return Err(format!(
            "the reduced albedo is 0 in every channel (sigma_s = {:?}): the medium does not \
             scatter, so it has no subsurface light to model (expected sigma_s > 0 in some channel)",
            medium.sigma_s
        ));
    }
    Ok(())
}

/// The largest `thin_correction` factor: a bound that keeps `S_d` finite where `x_o` comes
/// close to the dipole's real source (a part thinner than a mean free path); the table's density
/// limit ([`Table::max_sigma_t_prime`]) leaves a factor 1000 below the largest f32.
pub const MAX_THIN_CORRECTION: f32 = 100.0;

/// One diffusion source's exitant flux at `x_o` through the normal `n_o`, up to `alpha' / (4 pi)`:
/// `-D grad(phi) . n_o = t (1 + sigma_tr d) e^(-sigma_tr d) / d^3`, from the squared distance
/// `d2 = |x_o - x_s|^2` and `t = (x_o - x_s) . n_o`.
fn source_flux(sigma_tr: f32, z_r: f32, d2: f32, t: f32) -> f32 {
    // d > 0 even where x_o meets a source (a part thinner than z_r); d2 >= 0 despite rounding.
    let d = d2.max(0.0).sqrt().max(1e-3 * z_r);
    t * (1.0 + sigma_tr * d) * (-sigma_tr * d).exp() / (d * d * d)
}

/// The geometry of `x = x_o - x_i` that the exitant flux reads, shared by the channels:
/// `|x|^2`, `x . n_i`, `x . n_o` and `n_i . n_o`.
#[derive(Debug, Clone, Copy)]
struct FluxGeometry {
    r2: f32,
    x_ni: f32,
    x_no: f32,
    ni_no: f32,
}

impl FluxGeometry {
    /// The geometry of `x = x_o - x_i` with the normals at both ends.
    fn new(x: Vec3, ni: Vec3, no: Vec3) -> FluxGeometry {
        FluxGeometry {
            r2: x.dot(x),
            x_ni: x.dot(ni),
            x_no: x.dot(no),
            ni_no: ni.dot(no),
        }
    }
}

/// The diffusion exitant flux at `x_o` through a surface of outward normal `n_o`, up to the
/// factor `alpha' / (4 pi)`, from light entering at `x_i`: the standard dipole (Jensen et al.
/// 2001, eq. 4 and 5; METHOD.md section 4), the real source at depth `z_r` below `x_i` and its
/// negative image at height `z_v` above it ([`source_flux`] each); and both mirrored, signs
/// reversed, in `x_o`'s own extrapolated boundary (the plane `h = 2 A D = (z_v - z_r) / 2`
/// outside `x_o`, normal `n_o`), weighted by `(1 - n_i . n_o) / 2`, the part of `x_o`'s boundary
/// that is not `x_i`'s: 0 on a plane, where the dipole's image already is that of `x_o`'s
/// boundary, and 1 across a slab, where the four sources are the first four terms of Donner and
/// Jensen's 2005 multipole (within 4 % of its transmittance, a test checks).
///
/// Scalars only: for `q = x_o - x_s`, the mirrored source's `q'` has `|q'|^2 = |q|^2 +
/// 4 h (q . n_o + h)` and `q' . n_o = -(q . n_o) - 2 h`.
fn dipole_exitant_flux(m: &MaterialRaw, c: usize, g: &FluxGeometry) -> f32 {
    let (sigma_tr, z_r, z_v) = (m.sigma_tr[c], m.z_r[c], m.z_v[c]);
    let h = 0.5 * (z_v - z_r);
    // q = x + n_i z_r (real source), x - n_i z_v (image).
    let real = (g.r2 + z_r * (2.0 * g.x_ni + z_r), g.x_no + z_r * g.ni_no);
    let image = (g.r2 - z_v * (2.0 * g.x_ni - z_v), g.x_no - z_v * g.ni_no);
    let flux = |(d2, t): (f32, f32)| source_flux(sigma_tr, z_r, d2, t);
    let mirrored = |(d2, t): (f32, f32)| (d2 + 4.0 * h * (t + h), -t - 2.0 * h);
    let dipole = flux(real) - flux(image);
    let weight = 0.5 * (1.0 - g.ni_no);
    if weight > 0.0 {
        dipole + weight * (flux(mirrored(image)) - flux(mirrored(real)))
    } else {
        dipole
    }
}

/// The factor by which a curved or thin object's geometry changes the half-space table's value,
/// per channel: the diffusion exitant flux ([`dipole_exitant_flux`]) at the true `x_o` through
/// its true normal `n_o` divided by the same at `x_o` moved onto `x_i`'s tangent plane at the
/// same chord (`n_o = n_i`: the standard dipole's `R_d` profile, the dipole being symmetric
/// about `n_i`), so exactly 1 on a plane. Where light has crossed a thin part, `x_o` lies below
/// `x_i`'s tangent plane facing away from it and the flux is larger than along the boundary of a
/// half-space, where the image source takes most of it back. Diffusion describes only the light
/// scattered more than once, a fraction of about `alpha'` of what scatters (the probability that
/// a scattered photon scatters again), so the factor applies to that fraction:
/// `1 + alpha' (flux / flux_on_plane - 1)`, within `[1 - alpha', 1 + alpha'
/// (MAX_THIN_CORRECTION - 1)]`.
fn thin_correction(m: &MaterialRaw, c: usize, g: &FluxGeometry) -> f32 {
    let on_plane = FluxGeometry {
        r2: g.r2,
        x_ni: 0.0,
        x_no: 0.0,
        ni_no: 1.0,
    };
    let plane = dipole_exitant_flux(m, c, &on_plane);
    if plane.is_nan() || plane <= 0.0 {
        return 1.0;
    }
    let ratio = (dipole_exitant_flux(m, c, g).max(0.0) / plane).min(MAX_THIN_CORRECTION);
    1.0 + m.alpha_p[c] * (ratio - 1.0)
}

/// Tabulated `S_d(x_i, w_i; x_o)` per channel, Fresnel factors excluded (the same inputs and
/// units as [`super::sd_directional`]): the material's slab of the half-space table
/// ([`Slab::new`] of `m`) at the chord, the angle of incidence and the azimuth in `x_i`'s tangent
/// plane, times `thin_correction` for where `x_o` and `n_o` leave that plane.
pub fn sd_tabulated(
    slab: &Slab,
    m: &MaterialRaw,
    xi: Vec3,
    ni: Vec3,
    wi: Vec3,
    xo: Vec3,
    no: Vec3,
) -> Vec3 {
    let x = xo - xi;
    let g = FluxGeometry::new(x, ni, no);
    let r = g.r2.sqrt();
    let cos_i = wi.dot(ni).clamp(0.0, 1.0);
    // Azimuth in the tangent plane at x_i from the direction the refracted light travels; where
    // either direction vanishes (normal incidence, x_o on the normal's line), across (pi / 2).
    let forward = ni * cos_i - wi;
    let across = x - ni * g.x_ni;
    let lengths = forward.length() * across.length();
    let phi = if lengths > 1e-12 * (1.0 + g.r2) {
        (forward.dot(across) / lengths).clamp(-1.0, 1.0).acos()
    } else {
        0.5 * std::f32::consts::PI
    };
    let at = Slab::point(cos_i, phi, r);
    let channel = |c: usize| slab.value(c, &at) * thin_correction(m, c, &g);
    Vec3::new(channel(0), channel(1), channel(2))
}

#[cfg(test)]
mod tests;
