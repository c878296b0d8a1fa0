//! The second of a frame's three steps (plan, upload, encode): writes into the scene buffers
//! what the [`Plan`] says changed, and the frame constants, which change every frame. Buffer
//! writes go through the queue, so they land before the next submit, whichever encoder records
//! the passes.

use super::buffers::{SceneBuffers, write_slabs};
use super::plan::Plan;
use super::raw::{DISK_RADIUS_SIGMAS, FrameRaw, SLOT, model_code};
use super::scene::SceneRaw;
use crate::bssrdf::tabulated::shipped_gpu_slabs;
use crate::extract::FrameData;
use crate::sampling::pattern::{PatternKind, disk_pattern};
use lucent_formats::image::HdrImage;
use lucent_shaders::constants::{
    FRAME_BACKGROUND_MAP, FRAME_ENTRY_TINT, FRAME_FILTER, FRAME_FILTER_CAMERA,
};

/// Writes this frame's changes and constants into `buffers`.
pub fn upload(
    queue: &wgpu::Queue,
    buffers: &SceneBuffers,
    plan: &Plan,
    scene: &SceneRaw,
    frame: &FrameData,
) {
    let u = plan.uploads;
    // Views: the camera (0), the light maps (1..nl), the fixed layers (nl..nc), the camera
    // layers (nc..).
    let nl = scene.first_layer_view as usize;
    let nc = nl + scene.first_camera_layer as usize;
    if u.camera_view {
        queue.write_buffer(&buffers.views, 0, bytemuck::bytes_of(&scene.views[0]));
    }
    if u.fixed_views {
        queue.write_buffer(
            &buffers.views,
            SLOT,
            bytemuck::cast_slice(&scene.views[1..nc]),
        );
    }
    if u.camera_layer_views {
        queue.write_buffer(
            &buffers.views,
            nc as u64 * SLOT,
            bytemuck::cast_slice(&scene.views[nc..]),
        );
    }
    if u.lights {
        queue.write_buffer(&buffers.lights, 0, bytemuck::cast_slice(&scene.lights));
    }
    if u.objects {
        queue.write_buffer(&buffers.objects, 0, bytemuck::cast_slice(&scene.objects));
    }
    if u.materials {
        let mut filled = scene.materials.clone();
        let slabs = shipped_gpu_slabs(&mut filled);
        queue.write_buffer(&buffers.materials, 0, bytemuck::cast_slice(&filled));
        write_slabs(queue, &buffers.sd_slabs, &slabs);
    }
    let s = &frame.settings;
    if u.pattern {
        let pattern = disk_pattern(PatternKind::default(), s.disk_points as usize, s.seed);
        queue.write_buffer(&buffers.pattern, 0, bytemuck::cast_slice(&pattern));
    }
    if let (true, Some(bg)) = (u.background, &frame.background) {
        upload_background(queue, &buffers.background, bg);
    }
    let constants = frame_constants(frame, scene, plan);
    queue.write_buffer(&buffers.frame, 0, bytemuck::bytes_of(&constants));
}

/// The frame constants of `inc/frame.wgsl`.
pub fn frame_constants(frame: &FrameData, scene: &SceneRaw, plan: &Plan) -> FrameRaw {
    let s = &frame.settings;
    FrameRaw {
        width: s.size.0,
        height: s.size.1,
        light_size: s.light_size,
        lights: scene.lights.len() as u32,
        pattern_points: s.disk_points,
        model: model_code(s.model()),
        seed_low: s.seed as u32,
        seed_high: (s.seed >> 32) as u32,
        frames_before: plan.frames_before,
        camera_frames_before: plan.camera_frames_before,
        flags: if frame.background.is_some() {
            FRAME_BACKGROUND_MAP
        } else {
            0
        } | if scene.entry_tint {
            FRAME_ENTRY_TINT
        } else {
            0
        } | if plan.frames_after < s.filter_frames {
            FRAME_FILTER
        } else {
            0
        } | if plan.camera_frames_after < s.filter_frames {
            FRAME_FILTER_CAMERA
        } else {
            0
        },
        first_layer_view: scene.first_layer_view,
        depth_bias: s.depth_bias,
        disk_radius: DISK_RADIUS_SIGMAS,
        accumulation_scale: plan.accumulation_scale,
        sequence: plan.sequence,
        camera_sequence: plan.camera_sequence,
        pad2: 0.0,
        pad3: 0.0,
        pad4: 0.0,
        background: [s.background[0], s.background[1], s.background[2], 1.0],
    }
}

fn upload_background(queue: &wgpu::Queue, texture: &wgpu::Texture, bg: &HdrImage) {
    let texels: Vec<[f32; 4]> = bg.pixels.iter().map(|p| [p[0], p[1], p[2], 1.0]).collect();
    queue.write_texture(
        texture.as_image_copy(),
        bytemuck::cast_slice(&texels),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(bg.width as u32 * 16),
            rows_per_image: Some(bg.height as u32),
        },
        wgpu::Extent3d {
            width: bg.width as u32,
            height: bg.height as u32,
            depth_or_array_layers: 1,
        },
    );
}
