//! GPU layouts of the per-frame data: the Rust twins of the structs of
//! `shaders/wgsl/inc/frame.wgsl` (same names, same field order; `layout_tests` checks every
//! field's offset against naga's layout of the WGSL). What fills them is in [`super::scene`]
//! (the scene's tables) and [`super::views`] (the fitted views).

use lucent_formats::scene::BssrdfModel;
/// The kind and flag codes the structs below carry (defined with their WGSL twins).
pub use lucent_shaders::constants;
use lucent_shaders::constants::{
    MODEL_DIRECTIONAL, MODEL_STANDARD, MODEL_TABULATED, OBJECT_OPAQUE,
};

/// Global constants of one frame (see `FrameRaw` in `inc/frame.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FrameRaw {
    /// Output size in pixels.
    pub width: u32,
    pub height: u32,
    /// W_l in texels.
    pub light_size: u32,
    pub lights: u32,
    /// M, the points of the disk pattern.
    pub pattern_points: u32,
    /// [`model_code`] of the BSSRDF model.
    pub model: u32,
    pub seed_low: u32,
    pub seed_high: u32,
    /// Frames accumulated in the fixed layers before this one.
    pub frames_before: u32,
    /// Frames accumulated in the camera layers before this one.
    pub camera_frames_before: u32,
    /// `FRAME_BACKGROUND_MAP` where an environment map is bound.
    pub flags: u32,
    /// Index in the view table of the first radiance-layer view.
    pub first_layer_view: u32,
    /// Depth bias in scene units.
    pub depth_bias: f32,
    /// Disk radius in units of 1 / sigma ([`DISK_RADIUS_SIGMAS`]).
    pub disk_radius: f32,
    /// The radiance maps hold radiance / scale (see
    /// [`super::scene::accumulation_scale`]).
    pub accumulation_scale: f32,
    /// The index of this frame's sample rotations in the fixed and the camera layers: their
    /// frames since the last restart (more than `frames_before` after a motion kept part of
    /// the history).
    pub sequence: u32,
    pub camera_sequence: u32,
    pub pad2: f32,
    pub pad3: f32,
    pub pad4: f32,
    /// Linear RGB, w = 1.
    pub background: [f32; 4],
}

/// A camera, light-map or radiance-layer view; 256 bytes so that one buffer serves as a
/// dynamic-offset uniform and as a storage array.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ViewRaw {
    pub view_proj: [[f32; 4]; 4],
    pub inv_view_proj: [[f32; 4]; 4],
    pub eye: [f32; 3],
    /// `VIEW_ORTHOGRAPHIC` or `VIEW_PERSPECTIVE`.
    pub projection: u32,
    /// Unit viewing direction.
    pub axis: [f32; 3],
    /// World units per texel at the view's focus.
    pub texel: f32,
    /// Radiance layers: the object's index, its first fixed layer and its K.
    pub object: u32,
    pub object_first_layer: u32,
    pub object_layers: u32,
    /// `LAYER_FIXED` or `LAYER_CAMERA`.
    pub layer_kind: u32,
    /// far - near and near: distances along `axis` from the eye, in world units.
    pub depth_range: f32,
    pub near: f32,
    /// Radiance layers: the atlas page of the layer's tile.
    pub page: u32,
    pub pad0: f32,
    /// Radiance layers: the object's bounding sphere (centre, radius), which bounds where the
    /// accumulation pass samples its light maps (`inc/disk.wgsl`).
    pub bounds: [f32; 4],
    /// Radiance layers: the texels of the layer in its page: x, y, width, height
    /// (`super::atlas`). The view's image maps onto exactly these.
    pub tile: [u32; 4],
    pub pad: [[f32; 4]; 2],
}

/// An object instance; 256 bytes like [`ViewRaw`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ObjectRaw {
    pub model: [[f32; 4]; 4],
    /// Index + 1 (0 marks an empty light-map texel).
    pub id: u32,
    /// `OBJECT_OPAQUE` or `OBJECT_TRANSLUCENT`.
    pub kind: u32,
    /// Translucent: the first fixed radiance layer and K.
    pub first_layer: u32,
    pub layers: u32,
    /// Opaque: the albedo.
    pub albedo: [f32; 3],
    /// Translucent: the camera layer.
    pub camera_layer: u32,
    /// Translucent: relative index of refraction and GGX roughness.
    pub eta: f32,
    pub roughness: f32,
    /// Opaque: its base-colour texture, index + 1 into the texture table (0: none), and the
    /// texture transform's rows: `uv' = (uv_u . (u, v, 1), uv_v . (u, v, 1))`.
    pub texture: u32,
    pub pad0: f32,
    pub uv_u: [f32; 4],
    pub uv_v: [f32; 4],
    pub pad: [[f32; 4]; 7],
}

impl ObjectRaw {
    /// The fields the light maps and the radiance-map geometry read (placement, identity, layer
    /// rows, the texture that tints the light maps), with those only the accumulation and the
    /// combination read set to 0: the index and roughness, and an opaque object's albedo (a
    /// textured translucent object's albedo field is its light-map tint scale, and stays). Two
    /// rows with the same placement need no map rendered again.
    pub fn placement(&self) -> ObjectRaw {
        ObjectRaw {
            eta: 0.0,
            roughness: 0.0,
            albedo: if self.kind == OBJECT_OPAQUE {
                [0.0; 3]
            } else {
                self.albedo
            },
            ..*self
        }
    }
}

/// A texture of the scene's table (`inc/texture.wgsl`): its first texel in the texel buffer,
/// its size, and its wrap codes (`TEXTURE_WRAP_*`, u in the low byte, v in the next).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TextureRaw {
    pub first_texel: u32,
    pub width: u32,
    pub height: u32,
    pub wrap: u32,
}

/// A light: `LIGHT_DIRECTIONAL` (`dir` towards the light, `colour` irradiance) or `LIGHT_POINT`
/// (`dir` = position, `colour` = intensity).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LightRaw {
    pub kind: u32,
    /// Its first view in the view table and its first light-map layer.
    pub first_view: u32,
    pub first_layer: u32,
    /// 1, or 6 for a cube map.
    pub faces: u32,
    pub dir: [f32; 4],
    pub colour: [f32; 4],
    /// Light-map texel size in world units at the focus.
    pub texel: f32,
    /// Distance to the focus.
    pub focus_distance: f32,
    /// Samples per texel for this light: N, or its share of N for an environment's lights.
    pub samples: u32,
    pub pad0: f32,
}

/// The shaders' code of a model (`FrameRaw.model`, the BSSRDF evaluator's cases).
pub fn model_code(model: BssrdfModel) -> u32 {
    match model {
        BssrdfModel::Directional => MODEL_DIRECTIONAL,
        BssrdfModel::Standard => MODEL_STANDARD,
        BssrdfModel::Tabulated => MODEL_TABULATED,
    }
}

/// Byte stride of views and objects in their buffers (the dynamic-offset alignment).
pub const SLOT: u64 = 256;

const _: () = assert!(std::mem::size_of::<ViewRaw>() as u64 == SLOT);
const _: () = assert!(std::mem::size_of::<ObjectRaw>() as u64 == SLOT);

/// Disk radius R of the accumulation pass in units of the sampling range `1 / sigma`: the
/// radial pdf leaves e^-8 = 0.03 % of its mass beyond it.
pub const DISK_RADIUS_SIGMAS: f32 = 8.0;
