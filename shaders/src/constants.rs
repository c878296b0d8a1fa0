//! The integer codes and flags that the GPU structs carry (`lucent_engine::gpu::raw`,
//! `inc/frame.wgsl`) and the samplers' tuning constants, defined once: the Rust constants below,
//! and the same names and values as WGSL `const` declarations in the virtual file
//! `inc/constants.wgsl`, which [`crate::compose`] generates from this list. Neither side can
//! drift from the other.

macro_rules! gpu_constants {
    ($($(#[doc = $doc:expr])+ $name:ident = $value:expr;)+) => {
        $($(#[doc = $doc])+ pub const $name: u32 = $value;)+

        /// Every constant as `(name, value)`, in declaration order.
        pub const ALL: &[(&str, u32)] = &[$((stringify!($name), $name)),+];
    };
}

gpu_constants! {
    /// `ObjectRaw.kind` of an opaque (Lambertian) object.
    OBJECT_OPAQUE = 0;
    /// `ObjectRaw.kind` of a translucent object, which owns radiance-map layers.
    OBJECT_TRANSLUCENT = 1;
    /// `LightRaw.kind` of a directional light (`dir` towards the light, `colour` irradiance).
    LIGHT_DIRECTIONAL = 0;
    /// `LightRaw.kind` of a point light (`dir` its position, `colour` its intensity).
    LIGHT_POINT = 1;
    /// `ViewRaw.projection` of an orthographic view (fixed layers, directional light maps).
    VIEW_ORTHOGRAPHIC = 0;
    /// `ViewRaw.projection` of a perspective view (the camera, its layers, point-light maps).
    VIEW_PERSPECTIVE = 1;
    /// `ViewRaw.layer_kind` of one of an object's K fixed radiance-map layers.
    LAYER_FIXED = 0;
    /// `ViewRaw.layer_kind` of an object's camera layer.
    LAYER_CAMERA = 1;
    /// `FrameRaw.model`: the directional dipole (Frisvad et al. 2014).
    MODEL_DIRECTIONAL = 0;
    /// `FrameRaw.model`: the standard dipole (Jensen et al. 2001).
    MODEL_STANDARD = 1;
    /// `FrameRaw.model`: the tabulated model (`lucent_engine::bssrdf::tabulated`).
    MODEL_TABULATED = 2;
    /// Bit of `FrameRaw.flags`: an environment map is bound as the background.
    FRAME_BACKGROUND_MAP = 1;
    /// Bit of `FrameRaw.flags`: the light maps hold the entry tint beside the normal (a
    /// translucent object has a texture).
    FRAME_ENTRY_TINT = 2;
    /// Bit of `FrameRaw.flags`: the fixed radiance layers hold few frames, and the combination
    /// reads them through the spatial filter (`combine.wgsl`).
    FRAME_FILTER = 4;
    /// Bit of `FrameRaw.flags`: the same for the camera layers.
    FRAME_FILTER_CAMERA = 8;
    /// Tone curve `1 - exp(-x)` followed by `x^(1/gamma)` (`lucent_engine::tonemap`).
    TONE_MAP_EXPONENTIAL = 0;
    /// Tone curve: clamp to 1 and sRGB-encode.
    TONE_MAP_SRGB = 1;
    /// `PresentRaw.mode`: the final image, tone mapped.
    PRESENT_FINAL = 0;
    /// `PresentRaw.mode`: a light-map layer's normals as colour.
    PRESENT_LIGHT_MAP = 1;
    /// `PresentRaw.mode`: a radiance-map layer's accumulated radiance, tone mapped.
    PRESENT_RADIANCE_MAP = 2;
    /// Coverage code of an opaque or background pixel.
    SEEN_OPAQUE = 0;
    /// Coverage code of a translucent pixel lit through the fixed layers.
    SEEN_FIXED = 1;
    /// Coverage code of a translucent pixel only its camera layer sees.
    SEEN_CAMERA = 2;
    /// Coverage code of a translucent pixel no layer sees (a hole).
    SEEN_NONE = 3;
    /// `TextureRaw.wrap` code (per axis, u in the low byte, v in the next) of a texture that
    /// repeats.
    TEXTURE_WRAP_REPEAT = 0;
    /// `TextureRaw.wrap` code of a texture clamped to its edge texels.
    TEXTURE_WRAP_CLAMP = 1;
    /// `TextureRaw.wrap` code of a texture mirrored at every edge.
    TEXTURE_WRAP_MIRROR = 2;
    /// Radiance-map geometry texel value of a texel no surface covers.
    EMPTY_TEXEL = 0xffff_ffff;
    /// Nodes of a tabulated slab (`lucent_engine::bssrdf::tabulated::Slab`) in `cos theta_i`,
    /// evenly spaced over `[0, 1]`.
    SLAB_COS_NODES = 11;
    /// Radial bins of a tabulated slab per channel and `cos theta_i` node.
    SLAB_RADIAL = 64;
    /// Nodes of a tabulated slab in the azimuth `phi`: the centres of as many equal sectors of
    /// `[0, pi]`.
    SLAB_AZIMUTH = 8;
}

macro_rules! gpu_float_constants {
    ($($(#[doc = $doc:expr])+ $name:ident = $value:expr;)+) => {
        $($(#[doc = $doc])+ pub const $name: f32 = $value;)+

        /// Every `f32` constant as `(name, value)`, in declaration order.
        pub const ALL_F32: &[(&str, f32)] = &[$((stringify!($name), $name)),+];
    };
}

gpu_float_constants! {
    /// The disk sampler's least squash factor (`lucent_engine::sampling::disk::Squash`, `DiskSquash`
    /// in `inc/disk.wgsl`). Measured (docs/PERFORMANCE.md, "Noise at equal N"): 0.85 and 0.7
    /// lower the grapefruit's noise by a fifth; 0.25 raises every scene's several times.
    DISK_SQUASH_MIN = 0.85;
    /// The weight of the disk sampler's near-field component where `x_o` is lit (0 elsewhere:
    /// behind the lit surface `S_d` has no peak at `x_o`; `lucent_engine::sampling::disk::disk_mix`).
    /// Measured (docs/PERFORMANCE.md, "Noise at equal N"): of 0, 0.15, 0.25, 0.35 and 0.45, 0.25
    /// gave the lowest noise on the bunny and none higher on the grapefruit.
    DISK_NEAR_FIELD = 0.25;
}

/// The WGSL text of `inc/constants.wgsl`.
pub fn wgsl() -> String {
    let mut out =
        String::from("// Generated from lucent_shaders::constants, which documents each.\n");
    for (name, value) in ALL {
        out.push_str(&format!("const {name}: u32 = {value}u;\n"));
    }
    for (name, value) in ALL_F32 {
        // Debug prints the shortest decimal that reads back as the same f32, with a point.
        out.push_str(&format!("const {name}: f32 = {value:?};\n"));
    }
    out
}
