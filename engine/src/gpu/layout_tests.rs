//! The GPU structs checked against their WGSL twins: naga lays out each WGSL struct (member
//! offsets and size, WGSL's alignment rules), and every Rust field must have the WGSL member's
//! name, in the same order, at the same byte offset, with the same total size. A field added,
//! renamed, moved or resized on one side only fails here rather than as wrong pixels.

use super::present::PresentRaw;
use super::raw::{FrameRaw, LightRaw, ObjectRaw, TextureRaw, ViewRaw};
use super::twin::{DiskCaseRaw, EvalCaseRaw, ShadingCaseRaw};
use crate::bssrdf::MaterialRaw;
use lucent_shaders::{Shader, compose};

/// A Rust struct's name, size and `(field, offset)` list.
macro_rules! rust_layout {
    ($t:ty { $($field:ident),+ $(,)? }) => {
        (
            std::mem::size_of::<$t>(),
            vec![$((stringify!($field).to_string(), std::mem::offset_of!($t, $field))),+],
        )
    };
}

/// The size and `(member, offset)` list of struct `name` in a composed shader.
fn wgsl_layout(shader: Shader, name: &str) -> (usize, Vec<(String, usize)>) {
    let source = compose(shader);
    let module = naga::front::wgsl::parse_str(&source).expect("the shader parses");
    let ty = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("{} has no struct {name}", shader.file()))
        .1;
    let naga::TypeInner::Struct { members, span } = &ty.inner else {
        panic!("{name} is not a struct");
    };
    let fields = members
        .iter()
        .map(|m| (m.name.clone().expect("named member"), m.offset as usize))
        .collect();
    (*span as usize, fields)
}

fn check(shader: Shader, name: &str, rust: (usize, Vec<(String, usize)>)) {
    assert_eq!(
        wgsl_layout(shader, name),
        rust,
        "{name}: WGSL (left) vs Rust (right)"
    );
}

#[test]
fn frame_structs_match_frame_wgsl() {
    check(
        Shader::Combine,
        "FrameRaw",
        rust_layout!(FrameRaw {
            width,
            height,
            light_size,
            lights,
            pattern_points,
            model,
            seed_low,
            seed_high,
            frames_before,
            camera_frames_before,
            flags,
            first_layer_view,
            depth_bias,
            disk_radius,
            accumulation_scale,
            sequence,
            camera_sequence,
            pad2,
            pad3,
            pad4,
            background,
        }),
    );
    check(
        Shader::Combine,
        "ViewRaw",
        rust_layout!(ViewRaw {
            view_proj,
            inv_view_proj,
            eye,
            projection,
            axis,
            texel,
            object,
            object_first_layer,
            object_layers,
            layer_kind,
            depth_range,
            near,
            page,
            pad0,
            bounds,
            tile,
            pad,
        }),
    );
    check(
        Shader::Combine,
        "ObjectRaw",
        rust_layout!(ObjectRaw {
            model,
            id,
            kind,
            first_layer,
            layers,
            albedo,
            camera_layer,
            eta,
            roughness,
            texture,
            pad0,
            uv_u,
            uv_v,
            pad,
        }),
    );
    check(
        Shader::Combine,
        "LightRaw",
        rust_layout!(LightRaw {
            kind,
            first_view,
            first_layer,
            faces,
            dir,
            colour,
            texel,
            focus_distance,
            samples,
            pad0,
        }),
    );
    check(
        Shader::Combine,
        "TextureRaw",
        rust_layout!(TextureRaw {
            first_texel,
            width,
            height,
            wrap,
        }),
    );
}

#[test]
fn pass_uniforms_match_their_shaders() {
    check(
        Shader::Present,
        "PresentRaw",
        rust_layout!(PresentRaw {
            rect,
            source_width,
            source_height,
            mode,
            layer,
            origin,
            pad,
            exposure,
            gamma,
            tone_map,
            srgb_target,
        }),
    );
    check(
        Shader::BssrdfEval,
        "EvalCase",
        rust_layout!(EvalCaseRaw {
            xi,
            material,
            ni,
            model,
            wi,
            xo,
            no,
        }),
    );
    check(
        Shader::ShadingEval,
        "ShadingCase",
        rust_layout!(ShadingCaseRaw {
            n,
            wo,
            wl,
            x,
            light
        }),
    );
    check(
        Shader::DiskEval,
        "DiskCase",
        rust_layout!(DiskCaseRaw {
            sigma,
            mix,
            u_radius,
            bound,
            material,
        }),
    );
}

/// The per-material constants every pass that evaluates a BSSRDF reads (`inc/bssrdf.wgsl`).
#[test]
fn material_matches_bssrdf_wgsl() {
    check(
        Shader::Accumulate,
        "MaterialRaw",
        rust_layout!(MaterialRaw {
            sigma_tr,
            d,
            de,
            sigma_t,
            alpha_p,
            z_r,
            z_v,
            fresnel,
            misc,
            disk_mix,
            slab_scale,
            slab_offset,
            g,
        }),
    );
}
