//! A material's slab of the table: the shipped table read once per material at its `eta` and
//! each channel's reduced albedo and asymmetry `g`, in the material's own length unit, on a
//! fixed grid over `(cos theta_i, r, phi)`. A render then reads one cell of 8 values per channel
//! and sample (bilinear in `cos theta_i` and `phi`, log-linear in `r`) where the whole table
//! needs 64 (its eta, g and albedo axes as well) and searches of its nodes.
//!
//! **Grid** (the counts are `lucent_shaders::constants`, shared with `inc/tabulated.wgsl`):
//! [`SLAB_COS_NODES`] nodes evenly spaced in `cos theta_i` over `[0, 1]` (finer than the table's
//! own nodes, which they include but for 0.55, so reading between them adds little to the
//! table's own interpolation); per channel [`SLAB_RADIAL`] radial bins log-spaced from
//! [`Table::inner`] to [`Table::outer`] of the albedo node below the channel's albedo (the
//! farther of the two edges that the table blends there), in its mean free paths (values at
//! the bin centres, constant inside the first centre, zero from the outer edge), so the radial
//! position of a distance is one multiply-add on `ln r` shared by the channels; [`SLAB_AZIMUTH`]
//! nodes at the centres of as many equal sectors of `phi` over `[0, pi]` (0: the exit point
//! lies where the refracted light travels), constant outside the first and last centres, as the
//! table reads its own azimuth bins (nodes evenly spaced in `cos phi` would spare the `acos`
//! but read the table up to 13 % off between them at oblique incidence). Evenly spaced nodes
//! are found by arithmetic, without a search.
//!
//! **Cells.** Each cell holds the 8 nodes around one `(cos_i, radial, azimuth)` grid position
//! (the next radial ring is 0 past the last), `S_d` per squared length unit in f32 (the profile
//! spans more than nine decades between the point of incidence and the far side of a thick
//! object, more than half precision holds against one unit): ring `k` then ring `k + 1`, each
//! `(v[ci][j], v[ci][j + 1], v[ci + 1][j], v[ci + 1][j + 1])`. A lookup reads one cell per
//! channel (a node is stored up to eight times for it).
//!
//! **On the GPU** ([`gpu_slabs`], read by `inc/tabulated.wgsl`): one cell in two `Rgba32Float`
//! texels (ring `k`, then `k + 1`), each distinct material's cells a rectangle [`CELLS_WIDE`] x
//! [`CELLS_HIGH`] texels (`x` = radial x azimuth x ring, `y` = channel x `cos theta_i`),
//! [`SLABS_PER_ROW`] rectangles side by side in a texture at most [`TEXTURE_MAX`] texels on a
//! side; the rectangle's origin and the radial scales and offsets ride in `MaterialRaw`
//! ([`Slab::gpu_raw`]), read once per texel of the radiance map rather than once per sample. A
//! texel fetch is the cheapest read a CPU driver (lavapipe) offers: reading the cells from a
//! storage buffer cost the model half again the directional dipole's accumulation time, two
//! texel fetches per channel about nothing.

use super::{Table, TableMedium, bracket};
use crate::bssrdf::MaterialRaw;
pub use lucent_shaders::constants::{SLAB_AZIMUTH, SLAB_COS_NODES, SLAB_RADIAL};

const NC: usize = SLAB_COS_NODES as usize;
const NR: usize = SLAB_RADIAL as usize;
const NA: usize = SLAB_AZIMUTH as usize;
/// Cells per channel: between the nodes in `cos theta_i` and `phi`, at every radius.
const CHANNEL: usize = (NC - 1) * NR * (NA - 1);
/// Cells of one material.
pub const MATERIAL_CELLS: usize = 3 * CHANNEL;
/// Width of one material's rectangle of cells in the GPU's texture: radial x azimuth x the two
/// rings of a cell.
pub const CELLS_WIDE: usize = 2 * NR * (NA - 1);
/// Height of one material's rectangle: channel x `cos theta_i`.
pub const CELLS_HIGH: usize = 3 * (NC - 1);
/// The largest side of the GPU's texture (WebGPU's guaranteed 2-D texture size).
pub const TEXTURE_MAX: usize = 8192;
/// Materials' rectangles side by side in one row of the texture.
pub const SLABS_PER_ROW: usize = TEXTURE_MAX / CELLS_WIDE;
/// The most distinct materials the texture holds.
pub const SLAB_CAPACITY: usize = SLABS_PER_ROW * (TEXTURE_MAX / CELLS_HIGH);

/// One material's slab (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Slab {
    /// Per channel, the radial position (bin units) of a distance `r` is
    /// `ln r * radial_scale + radial_offset`; a channel outside the table has scale 0 and an
    /// offset past the outer edge, so it reads 0.
    pub radial_scale: [f32; 3],
    pub radial_offset: [f32; 3],
    /// The cells, `[channel][cos_i][radial][azimuth]` (module docs).
    pub cells: Vec<[f32; 8]>,
}

/// Where a lookup's coordinates fall on the grid, shared by the three channels: the lower node
/// and the upper's weight in `cos theta_i` and in `phi`, and `ln r`.
#[derive(Debug, Clone, Copy)]
pub struct SlabPoint {
    cos: (usize, f32),
    azimuth: (usize, f32),
    ln_r: f32,
}

/// The lower of two evenly spaced nodes around position `v` (node units, clamped to the `n`
/// nodes; NaN reads as node 0) and the upper's weight.
fn even_bracket(v: f32, n: usize) -> (usize, f32) {
    let v = if v.is_nan() {
        0.0
    } else {
        v.clamp(0.0, (n - 1) as f32)
    };
    let k = (v as usize).min(n - 2);
    (k, v - k as f32)
}

impl Slab {
    /// `table` read at `m`'s eta and each channel's reduced albedo `alpha'`, in `m`'s length
    /// unit (`S_d = sigma_t'^2 S_table(sigma_t' r)`, `sigma_t' = 1 / z_r`). A channel the table
    /// does not cover (an albedo above [`Table::max_albedo`], a non-finite or zero extinction:
    /// [`super::check_medium`] refuses such media before a render) reads 0.
    pub fn new(table: &Table, m: &MaterialRaw) -> Slab {
        let mut slab = Slab {
            radial_scale: [0.0; 3],
            radial_offset: [2.0 * NR as f32; 3],
            cells: vec![[0.0; 8]; MATERIAL_CELLS],
        };
        let phis: Vec<f32> = (0..NA)
            .map(|j| (j as f32 + 0.5) * std::f32::consts::PI / NA as f32)
            .collect();
        for c in 0..3 {
            let sigma_t_p = 1.0 / m.z_r[c];
            let alpha = m.alpha_p[c];
            let covered = sigma_t_p.is_finite()
                && sigma_t_p > 0.0
                && (0.0..=table.max_albedo()).contains(&alpha);
            if !covered {
                continue;
            }
            // The grid reaches as far as the table reads at this albedo: to the outer edge of
            // the albedo node below it (the longer range of the two that Table::eval blends).
            let (a0, _) = bracket(&table.s, (1.0 - alpha).sqrt());
            let scale = NR as f32 / (table.outer(table.s[a0]) / table.inner).ln();
            let medium = TableMedium {
                eta: m.eta(),
                alpha,
                g: m.g[c],
            };
            slab.radial_scale[c] = scale;
            slab.radial_offset[c] = (sigma_t_p / table.inner).ln() * scale;
            let area = sigma_t_p * sigma_t_p;
            let mut nodes = vec![0.0; NC * NR * NA];
            for ci in 0..NC {
                let cos_i = ci as f32 / (NC - 1) as f32;
                for k in 0..NR {
                    // The centre of radial bin k, in mean free paths.
                    let r = table.inner * ((k as f32 + 0.5) / scale).exp();
                    for (j, &phi) in phis.iter().enumerate() {
                        nodes[(ci * NR + k) * NA + j] = area * table.eval(medium, cos_i, r, phi);
                    }
                }
            }
            // Ring NR (past the last) is 0.
            let node = |ci: usize, k: usize, j: usize| {
                if k < NR {
                    nodes[(ci * NR + k) * NA + j]
                } else {
                    0.0
                }
            };
            let channel = &mut slab.cells[c * CHANNEL..(c + 1) * CHANNEL];
            for ci in 0..NC - 1 {
                for k in 0..NR {
                    for j in 0..NA - 1 {
                        channel[(ci * NR + k) * (NA - 1) + j] = [
                            node(ci, k, j),
                            node(ci, k, j + 1),
                            node(ci + 1, k, j),
                            node(ci + 1, k, j + 1),
                            node(ci, k + 1, j),
                            node(ci, k + 1, j + 1),
                            node(ci + 1, k + 1, j),
                            node(ci + 1, k + 1, j + 1),
                        ];
                    }
                }
            }
        }
        slab
    }

    /// The coordinates a lookup shares between the channels: `cos theta_i`, the azimuth `phi`
    /// (radians, `[0, pi]`) and the distance `r` (the material's length unit).
    pub fn point(cos_i: f32, phi: f32, r: f32) -> SlabPoint {
        SlabPoint {
            cos: even_bracket(cos_i * (NC - 1) as f32, NC),
            azimuth: even_bracket(phi / std::f32::consts::PI * NA as f32 - 0.5, NA),
            ln_r: r.max(1e-30).ln(),
        }
    }

    /// `S_d` of channel `c` at `p`: bilinear in `cos theta_i` and `phi` at the two radial
    /// centres around `r`, then log-linear between them (the profile falls exponentially, and a
    /// straight line between two points of a convex curve overestimates the tail), linear where
    /// one of them is 0.
    pub fn value(&self, c: usize, p: &SlabPoint) -> f32 {
        let u = p.ln_r * self.radial_scale[c] + self.radial_offset[c];
        // NaN and the outer edge read 0.
        if u.is_nan() || u >= NR as f32 {
            return 0.0;
        }
        let t = (u - 0.5).max(0.0);
        let k0 = (t as usize).min(NR - 1);
        let fk = t - k0 as f32;
        let ((ci, fc), (j, fj)) = (p.cos, p.azimuth);
        let v = self.cells[c * CHANNEL + (ci * NR + k0) * (NA - 1) + j];
        let ring = |w: &[f32]| {
            let row_a = w[0] * (1.0 - fj) + w[1] * fj;
            let row_b = w[2] * (1.0 - fj) + w[3] * fj;
            row_a * (1.0 - fc) + row_b * fc
        };
        let (near, far) = (ring(&v[..4]), ring(&v[4..]));
        if near > 0.0 && far > 0.0 {
            near * (far / near).powf(fk)
        } else {
            near * (1.0 - fk) + far * fk
        }
    }

    /// The slab's fields of `MaterialRaw` for a material whose rectangle of cells starts at
    /// texel `origin` of the GPU's texture: `(slab_scale, slab_offset)`.
    pub fn gpu_raw(&self, origin: [u32; 2]) -> ([f32; 4], [f32; 4]) {
        let [s0, s1, s2] = self.radial_scale;
        let [o0, o1, o2] = self.radial_offset;
        (
            [s0, s1, s2, origin[0] as f32],
            [o0, o1, o2, origin[1] as f32],
        )
    }
}

/// A scene's slabs for the GPU's texture (module docs).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GpuSlabs {
    /// Distinct materials, each one's [`MATERIAL_CELLS`] cells (eight values each) in the order
    /// of their rectangle's texels, row by row.
    pub values: Vec<f32>,
    /// How many distinct translucent materials the scene has: more than [`SLAB_CAPACITY`] and
    /// those past it read 0 (the renderer refuses the tabulated model for such a scene).
    pub materials: usize,
}

/// The texel at which rectangle `slot` starts.
pub fn slot_origin(slot: usize) -> [u32; 2] {
    [
        ((slot % SLABS_PER_ROW) * CELLS_WIDE) as u32,
        ((slot / SLABS_PER_ROW) * CELLS_HIGH) as u32,
    ]
}

/// The GPU texture's size for `materials` rectangles (at least one, at most [`SLAB_CAPACITY`]).
pub fn texture_size(materials: usize) -> [u32; 2] {
    let n = materials.clamp(1, SLAB_CAPACITY);
    [
        (n.min(SLABS_PER_ROW) * CELLS_WIDE) as u32,
        (n.div_ceil(SLABS_PER_ROW) * CELLS_HIGH) as u32,
    ]
}

/// What tells materials apart for their slabs: the constants' bytes, `None` for an opaque
/// object's zeroed material (which has no slab).
fn slab_key(m: &MaterialRaw) -> Option<Vec<u8>> {
    let zero: MaterialRaw = bytemuck::Zeroable::zeroed();
    (*m != zero).then(|| bytemuck::bytes_of(m).to_vec())
}

/// How many slabs [`gpu_slabs`] makes for `materials`: their distinct translucent materials.
pub fn distinct_materials(materials: &[MaterialRaw]) -> usize {
    let keys: std::collections::HashSet<Vec<u8>> = materials.iter().filter_map(slab_key).collect();
    keys.len()
}

/// The slabs of `table` for `materials`, one per distinct translucent material (a zeroed
/// material is an opaque object's and has none), each material's slab fields written into it
/// ([`Slab::gpu_raw`]).
pub fn gpu_slabs(table: &Table, materials: &mut [MaterialRaw]) -> GpuSlabs {
    type Fields = ([f32; 4], [f32; 4]);
    let mut placed: std::collections::HashMap<Vec<u8>, Option<Fields>> = Default::default();
    let mut out = GpuSlabs::default();
    for m in materials.iter_mut() {
        let Some(key) = slab_key(m) else {
            continue;
        };
        let fields = match placed.get(&key) {
            Some(fields) => *fields,
            None => {
                let slot = placed.len();
                let fields = (slot < SLAB_CAPACITY).then(|| {
                    let slab = Slab::new(table, m);
                    out.values.extend(slab.cells.iter().flatten());
                    slab.gpu_raw(slot_origin(slot))
                });
                placed.insert(key, fields);
                fields
            }
        };
        if let Some(fields) = fields {
            (m.slab_scale, m.slab_offset) = fields;
        }
    }
    out.materials = placed.len();
    out
}
