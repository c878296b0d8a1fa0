//! The scene's tables on the GPU: the frame constants, the view, object, light and material
//! tables, the tabulated model's slabs, the disk pattern, the background map, and the coverage
//! pass's counts. Sized by a [`Layout`] like the render targets ([`super::targets`]) and made
//! again with them; what is written into them each frame is [`super::upload`]'s.

use super::memory::{Category, MemoryReport};
use super::raw::{FrameRaw, LightRaw, SLOT};
use super::targets::{HDR, Layout, buffer, plain};
use crate::bssrdf::MaterialRaw;

/// The tabulated model's slab cells (`bssrdf::tabulated::gpu_slabs`): a cell's ring in a texel.
pub const SLAB_CELLS: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// The buffers and textures the passes read the scene from.
pub struct SceneBuffers {
    /// The frame constants ([`FrameRaw`]).
    pub frame: wgpu::Buffer,
    /// Camera, light and layer views (storage array and dynamic-offset uniform).
    pub views: wgpu::Buffer,
    /// Objects (storage array and dynamic-offset uniform).
    pub objects: wgpu::Buffer,
    pub lights: wgpu::Buffer,
    pub materials: wgpu::Buffer,
    /// The tabulated model's slab cells, one rectangle per distinct material
    /// (`bssrdf::tabulated::gpu_slabs`, [`write_slabs`], `inc/tabulated.wgsl`).
    pub sd_slabs: wgpu::Texture,
    pub sd_slabs_view: wgpu::TextureView,
    /// The disk pattern's M points.
    pub pattern: wgpu::Buffer,
    pub background: wgpu::Texture,
    pub background_view: wgpu::TextureView,
    /// The coverage pass's counts (`coverage.wgsl`), read back by `CoverageReadback`.
    pub coverage_counts: wgpu::Buffer,
    pub memory: MemoryReport,
}

impl SceneBuffers {
    pub fn new(device: &wgpu::Device, layout: Layout) -> SceneBuffers {
        let mut memory = MemoryReport::default();
        let m = &mut memory;
        let upload = wgpu::BufferUsages::COPY_DST;
        let coverage_counts = buffer(
            device,
            m,
            Category::Scene,
            "coverage counts",
            16,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | upload,
        );
        let frame = buffer(
            device,
            m,
            Category::Scene,
            "frame",
            std::mem::size_of::<FrameRaw>() as u64,
            wgpu::BufferUsages::UNIFORM | upload,
        );
        let views = buffer(
            device,
            m,
            Category::Scene,
            "views",
            layout.views as u64 * SLOT,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::STORAGE | upload,
        );
        let objects = buffer(
            device,
            m,
            Category::Scene,
            "objects",
            layout.objects as u64 * SLOT,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::STORAGE | upload,
        );
        let lights = buffer(
            device,
            m,
            Category::Scene,
            "lights",
            // At least one element: a binding must hold one array element even with no lights.
            layout.lights.max(1) as u64 * std::mem::size_of::<LightRaw>() as u64,
            wgpu::BufferUsages::STORAGE | upload,
        );
        let materials = buffer(
            device,
            m,
            Category::Scene,
            "materials",
            layout.objects as u64 * std::mem::size_of::<MaterialRaw>() as u64,
            wgpu::BufferUsages::STORAGE | upload,
        );
        let (sd_slabs, sd_slabs_view) = slab_texture(device, m, layout.slab_materials as usize);
        let pattern = buffer(
            device,
            m,
            Category::Scene,
            "disk pattern",
            layout.pattern_points as u64 * 8,
            wgpu::BufferUsages::STORAGE | upload,
        );
        let (background, background_view) = plain(
            device,
            m,
            Category::Scene,
            "background map",
            HDR,
            layout.background,
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        );
        SceneBuffers {
            frame,
            views,
            objects,
            lights,
            materials,
            sd_slabs,
            sd_slabs_view,
            pattern,
            background,
            background_view,
            coverage_counts,
            memory,
        }
    }
}

/// The texture of the tabulated model's slab cells for up to `materials` distinct materials.
pub fn slab_texture(
    device: &wgpu::Device,
    memory: &mut MemoryReport,
    materials: usize,
) -> (wgpu::Texture, wgpu::TextureView) {
    let [width, height] = crate::bssrdf::tabulated::texture_size(materials);
    plain(
        device,
        memory,
        Category::Scene,
        "tabulated S_d slabs",
        SLAB_CELLS,
        (width, height),
        wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
    )
}

/// Writes each material's rectangle of `slabs` at its place in the texture of [`slab_texture`]
/// (as many as it holds).
pub fn write_slabs(
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    slabs: &crate::bssrdf::tabulated::GpuSlabs,
) {
    use crate::bssrdf::tabulated::{CELLS_HIGH, CELLS_WIDE, MATERIAL_CELLS, slot_origin};
    let fits = (texture.width() as usize / CELLS_WIDE) * (texture.height() as usize / CELLS_HIGH);
    for (slot, values) in slabs
        .values
        .chunks(8 * MATERIAL_CELLS)
        .take(fits)
        .enumerate()
    {
        let [x, y] = slot_origin(slot);
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d { x, y, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(values),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(CELLS_WIDE as u32 * 16),
                rows_per_image: Some(CELLS_HIGH as u32),
            },
            wgpu::Extent3d {
                width: CELLS_WIDE as u32,
                height: CELLS_HIGH as u32,
                depth_or_array_layers: 1,
            },
        );
    }
}
