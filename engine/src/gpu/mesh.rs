//! Meshes on the GPU: one interleaved vertex buffer (position, normal, texture coordinates) and
//! one index buffer each, uploaded once when the renderer is made.

use super::memory::{Category, MemoryReport};
use glam::Vec3;
use lucent_formats::mesh::Mesh;
use wgpu::util::DeviceExt;

/// Vertex layout: position (xyz), normal (xyz), then texture coordinates (uv; 0 for a mesh
/// without them), f32.
pub const VERTEX_STRIDE: u64 = 32;

pub const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2];

pub fn vertex_layout() -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: VERTEX_STRIDE,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &VERTEX_ATTRIBUTES,
    }
}

pub struct GpuMesh {
    pub vertices: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    pub index_count: u32,
    /// Bounds in mesh coordinates.
    pub bounds: MeshBounds,
}

/// A mesh's bounding box and the largest distance of a vertex from the box's centre (a
/// bounding sphere that fits a round mesh far tighter than the box's own), in mesh coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshBounds {
    pub lo: Vec3,
    pub hi: Vec3,
    pub reach: f32,
}

impl GpuMesh {
    pub fn upload(device: &wgpu::Device, mesh: &Mesh, memory: &mut MemoryReport) -> GpuMesh {
        let uv = |i: usize| mesh.uvs.as_ref().map_or([0.0; 2], |uvs| uvs[i]);
        let vertices: Vec<f32> = mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .enumerate()
            .flat_map(|(i, (p, n))| {
                let [u, v] = uv(i);
                [p[0], p[1], p[2], n[0], n[1], n[2], u, v]
            })
            .collect();
        let indices: Vec<u32> = mesh.indices.iter().flatten().copied().collect();
        let vb = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh vertices"),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let ib = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh indices"),
            contents: bytemuck::cast_slice(&indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        memory.add(Category::Scene, "mesh vertices", vb.size());
        memory.add(Category::Scene, "mesh indices", ib.size());
        let (lo, hi) = mesh.bounds();
        let (lo, hi) = (Vec3::from(lo), Vec3::from(hi));
        let centre = 0.5 * (lo + hi);
        let reach = mesh
            .positions
            .iter()
            .map(|p| Vec3::from(*p).distance(centre))
            .fold(0.0, f32::max);
        GpuMesh {
            vertices: vb,
            indices: ib,
            index_count: indices.len() as u32,
            bounds: MeshBounds { lo, hi, reach },
        }
    }

    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.index_count, 0, 0..1);
    }
}
