//! A material's slab of the table: the shipped table read once per material at its `eta` and
//! each channel's reduced albedo, in the material's own length unit, on a fixed grid over
//! `(cos theta_i, r, cos phi)`. A render then reads one cell of 8 values per channel and sample
//! (bilinear in `cos theta_i` and `cos phi`, log-linear in `r`) where the whole table needs 32
//! (its eta and albedo axes as well) and searches of its nodes.
//!
//! **Grid** (the counts are `lucent_shaders::constants`, shared with `inc/tabulated.wgsl`):
//! [`SLAB_COS_NODES`] nodes evenly spaced in `cos theta_i` over `[0, 1]` (finer than the table's
//! own nodes, which they include but for 0.55, so reading between them adds little to the
//! table's own interpolation); per channel [`SLAB_RADIAL`] radial bins log-spaced from
//! [`Table::inner`] to [`Table::outer`] at the channel's albedo, in its mean free paths (values at
//! the bin centres, constant inside the first centre, zero from the outer edge), so the radial
//! position of a distance is one multiply-add on `ln r` shared by the channels; [`SLAB_AZIMUTH`]
//! nodes evenly spaced in `cos phi` from 1 (the exit point where the refracted light travels) to
//! -1, so a render needs no `acos` (the profile is smooth in `cos phi`, being even in `phi`
//! about both ends). Evenly spaced nodes are found by arithmetic, without a search.
//!
//! **Cells.** Each cell holds the 8 nodes around one `(cos_i, radial, azimuth)` grid position
//! (the next radial ring is 0 past the last) in half precision, divided by the channel's unit
//! (its largest value, so the cells hold at most 1): `[ring k, k + 1][cos node ci, ci + 1]`
//! as four words, each the azimuth nodes `j` (low half) and `j + 1` (high half). A lookup reads
//! one 16-byte cell per channel: on a CPU driver (lavapipe) every storage read is a gather over
//! the SIMD lanes, and the reads, not the arithmetic, set the model's cost (a node is stored up
//! to eight times for it). Half precision keeps the nodes within 2^-11 of the table's values
//! ([`Table::eval`]) from a 2^-14 of the unit up, and below that (the far tail, 10 ranges out
//! and more) within 2^-24 of the unit.
//!
//! **On the GPU** ([`gpu_slabs`], read by `inc/tabulated.wgsl`): one `Rgba32Uint` texel per
//! cell, each distinct material's cells a rectangle [`CELLS_WIDE`] x [`CELLS_HIGH`] texels (`x`
//! = radial x azimuth, `y` = channel x `cos theta_i`), [`SLABS_PER_ROW`] rectangles side by side
//! in a texture at most [`TEXTURE_MAX`] texels on a side; the rectangle's origin, the radial
//! scales and offsets and the units ride in `MaterialRaw` ([`Slab::gpu_raw`]), read once per
//! texel of the radiance map rather than once per sample. A texel fetch is the cheapest read a
//! CPU driver (lavapipe) offers: reading the cells from a storage buffer cost the model half
//! again the directional dipole's accumulation time, the texture about nothing.

use super::Table;
use crate::bssrdf::MaterialRaw;
pub use lucent_shaders::constants::{SLAB_AZIMUTH, SLAB_COS_NODES, SLAB_RADIAL};

const NC: usize = SLAB_COS_NODES as usize;
const NR: usize = SLAB_RADIAL as usize;
const NA: usize = SLAB_AZIMUTH as usize;
/// Cells per channel: between the nodes in `cos theta_i` and `cos phi`, at every radius.
const CHANNEL: usize = (NC - 1) * NR * (NA - 1);
/// Cells of one material.
pub const MATERIAL_CELLS: usize = 3 * CHANNEL;
/// Width of one material's rectangle of cells in the GPU's texture: radial x azimuth.
pub const CELLS_WIDE: usize = NR * (NA - 1);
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
    /// Per channel, the cells hold `S_d` (per squared length unit) divided by this unit.
    pub unit: [f32; 3],
    /// The cells, `[channel][cos_i][radial][azimuth]` (module docs).
    pub cells: Vec<[u32; 4]>,
}

/// Where a lookup's coordinates fall on the grid, shared by the three channels: the lower node
/// and the upper's weight in `cos theta_i` and in `cos phi`, and `ln r`.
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
            unit: [0.0; 3],
            cells: vec![[0; 4]; MATERIAL_CELLS],
        };
        let phis: Vec<f32> = (0..NA)
            .map(|j| (1.0 - 2.0 * j as f32 / (NA - 1) as f32).acos())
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
            let s = (1.0 - alpha).sqrt();
            let scale = NR as f32 / (table.outer(s) / table.inner).ln();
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
                        nodes[(ci * NR + k) * NA + j] =
                            area * table.eval(m.eta(), alpha, cos_i, r, phi);
                    }
                }
            }
            let unit = nodes.iter().fold(0f32, |m, &v| m.max(v));
            if !(unit > 0.0 && unit.is_finite()) {
                continue;
            }
            slab.unit[c] = unit;
            // Two azimuth nodes in one word, in units of `unit`; ring NR (past the last) is 0.
            let pair = |ci: usize, k: usize, j: usize| {
                if k >= NR {
                    return 0;
                }
                let half = |v: f32| u32::from(half::f16::from_f32(v / unit).to_bits());
                let at = (ci * NR + k) * NA + j;
                half(nodes[at]) | half(nodes[at + 1]) << 16
            };
            let channel = &mut slab.cells[c * CHANNEL..(c + 1) * CHANNEL];
            for ci in 0..NC - 1 {
                for k in 0..NR {
                    for j in 0..NA - 1 {
                        channel[(ci * NR + k) * (NA - 1) + j] = [
                            pair(ci, k, j),
                            pair(ci + 1, k, j),
                            pair(ci, k + 1, j),
                            pair(ci + 1, k + 1, j),
                        ];
                    }
                }
            }
        }
        slab
    }

    /// The coordinates a lookup shares between the channels: `cos theta_i`, `cos phi` and the
    /// distance `r` (the material's length unit).
    pub fn point(cos_i: f32, cos_phi: f32, r: f32) -> SlabPoint {
        SlabPoint {
            cos: even_bracket(cos_i * (NC - 1) as f32, NC),
            azimuth: even_bracket((1.0 - cos_phi) * (0.5 * (NA - 1) as f32), NA),
            ln_r: r.max(1e-30).ln(),
        }
    }

    /// `S_d` of channel `c` at `p`: bilinear in `cos theta_i` and `cos phi` at the two radial
    /// centres around `r`, then log-linear between them (the profile falls exponentially, and a
    /// straight line between two points of a convex curve overestimates the tail), linear where
    /// one of them is 0.
    pub fn value(&self, c: usize, p: &SlabPoint) -> f32 {
        let u = p.ln_r * self.radial_scale[c] + self.radial_offset[c];
        // NaN and the outer edge read 0.
        if !(u < NR as f32) {
            return 0.0;
        }
        let t = (u - 0.5).max(0.0);
        let k0 = (t as usize).min(NR - 1);
        let fk = t - k0 as f32;
        let ((ci, fc), (j, fj)) = (p.cos, p.azimuth);
        let cell = self.cells[c * CHANNEL + (ci * NR + k0) * (NA - 1) + j];
        // One word's two azimuth nodes, interpolated.
        let row = |w: u32| {
            let node = |bits: u32| half::f16::from_bits(bits as u16).to_f32();
            node(w & 0xffff) * (1.0 - fj) + node(w >> 16) * fj
        };
        let near = row(cell[0]) * (1.0 - fc) + row(cell[1]) * fc;
        let far = row(cell[2]) * (1.0 - fc) + row(cell[3]) * fc;
        let unit = self.unit[c];
        if near > 0.0 && far > 0.0 {
            unit * near * (far / near).powf(fk)
        } else {
            unit * (near * (1.0 - fk) + far * fk)
        }
    }

    /// The slab's fields of `MaterialRaw` for a material whose rectangle of cells starts at
    /// texel `origin` of the GPU's texture: `(slab_scale, slab_offset, slab_unit)`.
    pub fn gpu_raw(&self, origin: [u32; 2]) -> ([f32; 4], [f32; 4], [f32; 4]) {
        let [s0, s1, s2] = self.radial_scale;
        let [o0, o1, o2] = self.radial_offset;
        let [u0, u1, u2] = self.unit;
        (
            [s0, s1, s2, origin[0] as f32],
            [o0, o1, o2, origin[1] as f32],
            [u0, u1, u2, 0.0],
        )
    }
}

/// A scene's slabs for the GPU's texture (module docs).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GpuSlabs {
    /// Distinct materials, each one's [`MATERIAL_CELLS`] cells (four words each) in the order
    /// of their rectangle's texels, row by row.
    pub words: Vec<u32>,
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

/// The slabs of `table` for `materials`, one per distinct translucent material (a zeroed
/// material is an opaque object's and has none), each material's slab fields written into it
/// ([`Slab::gpu_raw`]).
pub fn gpu_slabs(table: &Table, materials: &mut [MaterialRaw]) -> GpuSlabs {
    type Fields = ([f32; 4], [f32; 4], [f32; 4]);
    let zero: MaterialRaw = bytemuck::Zeroable::zeroed();
    let mut placed: std::collections::HashMap<Vec<u8>, Option<Fields>> = Default::default();
    let mut out = GpuSlabs::default();
    for m in materials.iter_mut() {
        if *m == zero {
            continue;
        }
        let key = bytemuck::bytes_of(m).to_vec();
        let fields = match placed.get(&key) {
            Some(fields) => *fields,
            None => {
                let slot = placed.len();
                let fields = (slot < SLAB_CAPACITY).then(|| {
                    let slab = Slab::new(table, m);
                    out.words.extend(slab.cells.iter().flatten());
                    slab.gpu_raw(slot_origin(slot))
                });
                placed.insert(key, fields);
                fields
            }
        };
        if let Some(fields) = fields {
            (m.slab_scale, m.slab_offset, m.slab_unit) = fields;
        }
    }
    out.materials = placed.len();
    out
}
