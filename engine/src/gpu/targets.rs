//! The renderer's size-dependent render targets: the light maps, the radiance-map geometry and
//! accumulation (the pages of the atlas, `super::atlas`), and the camera targets. They are made for one [`Layout`] and made again only
//! when the layout changes (map sizes, light or layer counts, output size), never per frame;
//! a new output size remakes only the camera targets. Everything allocated is recorded in a
//! [`MemoryReport`].

use super::memory::{Category, MemoryReport, texel_bytes};
use super::scene::SceneRaw;
use crate::bssrdf::tabulated::distinct_materials;
use crate::extract::FrameData;

pub const LIGHTMAP_POSITION: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
pub const LIGHTMAP_NORMAL: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// [`LIGHTMAP_NORMAL`] with the entry tint in a second word ([`lightmap_normal_format`]).
pub const LIGHTMAP_NORMAL_TINT: wgpu::TextureFormat = wgpu::TextureFormat::Rg32Uint;
pub const GEOMETRY: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
pub const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
pub const HDR: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Per camera pixel, which radiance layers gave it its subsurface light (`combine.wgsl`).
pub const COVERAGE: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// The accumulated radiance: per texel the RGB running mean and whether the texel is in use,
/// in two words (`pack_radiance` in `inc/frame.wgsl`), the words of page p in layers 2p and
/// 2p + 1, read and written in place by the accumulation pass.
pub const ACCUM: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

/// Layers of the accumulation array per atlas page: the two words of every texel.
pub const ACCUM_WORDS: u32 = 2;

/// Bytes of `layers` light maps of `size` texels a side and their shared depth buffer, with the
/// entry tint beside the normal where `entry_tint` ([`lightmap_normal_format`]).
pub fn light_map_bytes(size: u32, layers: u32, entry_tint: bool) -> u64 {
    let texels = size as u64 * size as u64;
    let normal = texel_bytes(lightmap_normal_format(entry_tint));
    texels * layers.max(1) as u64 * (texel_bytes(LIGHTMAP_POSITION) + normal)
        + texels * texel_bytes(DEPTH)
}

/// The light maps' normal target: the packed normal (`pack_normal`), and where a translucent
/// object has a texture the tint of the light entering there in a second word (`pack_rgb9e5`
/// of `inc/frame.wgsl`), which scenes without such a texture do without.
pub fn lightmap_normal_format(entry_tint: bool) -> wgpu::TextureFormat {
    if entry_tint {
        LIGHTMAP_NORMAL_TINT
    } else {
        LIGHTMAP_NORMAL
    }
}

/// What the size-dependent resources depend on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    pub size: (u32, u32),
    pub light_size: u32,
    pub lights: u32,
    /// Light-map layers (a point light inside the scene takes six).
    pub light_layers: u32,
    /// Radiance layers (their tiles in the atlas), the atlas's pages and their side, and the
    /// side of the geometry pass's scratch target (the largest tile's).
    pub layers: u32,
    pub pages: u32,
    pub page_size: u32,
    pub scratch_size: u32,
    pub views: u32,
    pub objects: u32,
    /// Distinct translucent materials: the tabulated model's slabs
    /// (`bssrdf::tabulated::distinct_materials`).
    pub slab_materials: u32,
    pub pattern_points: u32,
    pub background: (u32, u32),
    /// Whether the light maps store the entry tint ([`SceneRaw::entry_tint`]).
    pub entry_tint: bool,
}

impl Layout {
    /// Whether targets and buffers made for `self` serve a frame that needs `needed`: the same
    /// in everything but the counts of lights, light-map layers and views, of which `needed` may
    /// have fewer (a light turned off or removed leaves its layers and rows unused, so turning it
    /// on again, or adding one in its place, keeps the radiance maps).
    pub fn holds(&self, needed: &Layout) -> bool {
        self.lights >= needed.lights
            && self.light_layers >= needed.light_layers
            && self.views >= needed.views
            && Layout {
                lights: needed.lights,
                light_layers: needed.light_layers,
                views: needed.views,
                ..*self
            } == *needed
    }

    /// The layout a frame needs: its settings' sizes and its scene tables' counts.
    pub fn of(frame: &FrameData, scene: &SceneRaw) -> Layout {
        let s = &frame.settings;
        let atlas = &scene.maps.atlas;
        Layout {
            size: s.size,
            light_size: s.light_size,
            lights: scene.lights.len() as u32,
            light_layers: scene.light_layers,
            layers: scene.layers,
            pages: atlas.pages,
            page_size: atlas.page_size,
            scratch_size: atlas.largest_side(),
            views: scene.views.len() as u32,
            objects: scene.objects.len() as u32,
            slab_materials: distinct_materials(&scene.materials) as u32,
            pattern_points: s.disk_points,
            background: frame
                .background
                .as_ref()
                .map_or((1, 1), |b| (b.width as u32, b.height as u32)),
            entry_tint: scene.entry_tint,
        }
    }
}

/// A 2-D texture (array) with one render view per layer and one view of all layers.
pub struct LayeredTexture {
    pub texture: wgpu::Texture,
    pub layers: Vec<wgpu::TextureView>,
    pub all: wgpu::TextureView,
}

#[allow(clippy::too_many_arguments)]
fn layered(
    device: &wgpu::Device,
    memory: &mut MemoryReport,
    category: Category,
    label: &str,
    format: wgpu::TextureFormat,
    size: u32,
    layers: u32,
    usage: wgpu::TextureUsages,
) -> LayeredTexture {
    let layers = layers.max(1);
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size,
            height: size,
            depth_or_array_layers: layers,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    });
    memory.add(
        category,
        label,
        size as u64 * size as u64 * layers as u64 * texel_bytes(format),
    );
    let layer_views = (0..layers)
        .map(|l| {
            texture.create_view(&wgpu::TextureViewDescriptor {
                label: Some(label),
                dimension: Some(wgpu::TextureViewDimension::D2),
                base_array_layer: l,
                array_layer_count: Some(1),
                ..Default::default()
            })
        })
        .collect();
    let all = texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some(label),
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        ..Default::default()
    });
    LayeredTexture {
        texture,
        layers: layer_views,
        all,
    }
}

pub(super) fn plain(
    device: &wgpu::Device,
    memory: &mut MemoryReport,
    category: Category,
    label: &str,
    format: wgpu::TextureFormat,
    (width, height): (u32, u32),
    usage: wgpu::TextureUsages,
) -> (wgpu::Texture, wgpu::TextureView) {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    });
    memory.add(
        category,
        label,
        width as u64 * height as u64 * texel_bytes(format),
    );
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    (texture, view)
}

pub(super) fn buffer(
    device: &wgpu::Device,
    memory: &mut MemoryReport,
    category: Category,
    label: &str,
    size: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    let size = size.max(16).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT);
    memory.add(category, label, size);
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage,
        mapped_at_creation: false,
    })
}

/// The render targets of one [`Layout`]: the light maps, the radiance maps (geometry and the
/// accumulated radiance) and the camera's targets. The scene's tables are in
/// [`super::buffers::SceneBuffers`].
pub struct Targets {
    pub layout: Layout,
    pub lightmap_position: LayeredTexture,
    pub lightmap_normal: LayeredTexture,
    pub lightmap_depth: wgpu::TextureView,
    /// The atlas pages of the radiance layers' geometry, and the scratch target (with its depth
    /// buffer) each tile is rendered into before it is copied into its page.
    pub geometry: LayeredTexture,
    pub geometry_scratch: wgpu::Texture,
    pub geometry_scratch_view: wgpu::TextureView,
    pub geometry_depth: wgpu::TextureView,
    /// The atlas pages of the accumulated radiance ([`ACCUM`], [`ACCUM_WORDS`] layers a page).
    pub accum: LayeredTexture,
    pub hdr: wgpu::Texture,
    pub hdr_view: wgpu::TextureView,
    pub camera_depth: wgpu::TextureView,
    /// The combination pass's per-pixel coverage codes.
    pub coverage: wgpu::TextureView,
    pub memory: MemoryReport,
}

/// The camera's HDR target (and its view), depth buffer and coverage codes.
struct CameraTargets {
    hdr: wgpu::Texture,
    hdr_view: wgpu::TextureView,
    depth: wgpu::TextureView,
    coverage: wgpu::TextureView,
}

fn camera_targets(
    device: &wgpu::Device,
    memory: &mut MemoryReport,
    size: (u32, u32),
) -> CameraTargets {
    let (hdr, hdr_view) = plain(
        device,
        memory,
        Category::Camera,
        "camera hdr",
        HDR,
        size,
        wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::TEXTURE_BINDING,
    );
    let (_, depth) = plain(
        device,
        memory,
        Category::Camera,
        "camera depth",
        DEPTH,
        size,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
    );
    let (_, coverage) = plain(
        device,
        memory,
        Category::Camera,
        "camera coverage",
        COVERAGE,
        size,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
    );
    CameraTargets {
        hdr,
        hdr_view,
        depth,
        coverage,
    }
}

/// Bytes per padded row of the HDR readback.
pub fn padded_row_bytes(width: u32) -> u32 {
    (width * texel_bytes(HDR) as u32).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
}

impl Targets {
    /// Makes the camera targets again for a new output size, keeping the maps (and so the
    /// accumulated radiance): a window resize must not restart the refinement.
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        self.memory
            .allocations
            .retain(|a| a.category != Category::Camera);
        let c = camera_targets(device, &mut self.memory, size);
        self.hdr = c.hdr;
        self.hdr_view = c.hdr_view;
        self.camera_depth = c.depth;
        self.coverage = c.coverage;
        self.layout.size = size;
    }

    pub fn new(device: &wgpu::Device, layout: Layout) -> Targets {
        let mut memory = MemoryReport::default();
        let m = &mut memory;
        let wl = layout.light_size;
        let maps = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
        let lightmap_position = layered(
            device,
            m,
            Category::LightMaps,
            "light map position+id",
            LIGHTMAP_POSITION,
            wl,
            layout.light_layers,
            maps,
        );
        let lightmap_normal = layered(
            device,
            m,
            Category::LightMaps,
            "light map normal",
            lightmap_normal_format(layout.entry_tint),
            wl,
            layout.light_layers,
            maps,
        );
        let (_, lightmap_depth) = plain(
            device,
            m,
            Category::LightMaps,
            "light map depth",
            DEPTH,
            (wl, wl),
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let geometry = layered(
            device,
            m,
            Category::RadianceGeometry,
            "radiance geometry",
            GEOMETRY,
            layout.page_size,
            layout.pages,
            wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let scratch = (layout.scratch_size, layout.scratch_size);
        let (geometry_scratch, geometry_scratch_view) = plain(
            device,
            m,
            Category::RadianceGeometry,
            "radiance geometry scratch",
            GEOMETRY,
            scratch,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let (_, geometry_depth) = plain(
            device,
            m,
            Category::RadianceGeometry,
            "radiance geometry depth",
            DEPTH,
            scratch,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let accum = layered(
            device,
            m,
            Category::Accumulation,
            "radiance accumulation",
            ACCUM,
            layout.page_size,
            layout.pages * ACCUM_WORDS,
            wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let camera = camera_targets(device, m, layout.size);
        Targets {
            layout,
            lightmap_position,
            lightmap_normal,
            lightmap_depth,
            geometry,
            geometry_scratch,
            geometry_scratch_view,
            geometry_depth,
            accum,
            hdr: camera.hdr,
            hdr_view: camera.hdr_view,
            camera_depth: camera.depth,
            coverage: camera.coverage,
            memory,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Layout;

    fn layout() -> Layout {
        Layout {
            size: (64, 48),
            light_size: 256,
            lights: 3,
            light_layers: 8,
            layers: 34,
            pages: 1,
            page_size: 512,
            scratch_size: 128,
            views: 43,
            objects: 3,
            slab_materials: 2,
            pattern_points: 4096,
            background: (1, 1),
            entry_tint: false,
        }
    }

    /// Targets made for a layout serve frames with fewer lights, light-map layers and views
    /// (a light turned off or removed), not with more, and not with any other difference.
    #[test]
    fn a_layout_holds_fewer_lights_and_nothing_else() {
        let made = layout();
        assert!(made.holds(&made));
        let fewer = Layout {
            lights: 2,
            light_layers: 2,
            views: 37,
            ..made
        };
        assert!(made.holds(&fewer));
        assert!(!fewer.holds(&made));
        for other in [
            Layout {
                size: (64, 64),
                ..fewer
            },
            Layout {
                layers: 35,
                ..fewer
            },
            Layout {
                objects: 4,
                ..fewer
            },
            Layout {
                light_size: 512,
                ..fewer
            },
            Layout {
                entry_tint: true,
                ..fewer
            },
        ] {
            assert!(!made.holds(&other), "{other:?}");
        }
    }
}
