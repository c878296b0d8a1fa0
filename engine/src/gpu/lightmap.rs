//! The light-map pass (METHOD.md section 5, step 1): every object rendered from each light into
//! one layer per light of world position + object id and normal, and where a translucent
//! object has a texture, the tint of the light entering at each texel
//! ([`crate::world::EntryTint`]). Run only when the lights or the geometry change.

use super::bind::{self, Inputs, clear_colour, clear_depth, mesh_pipeline, shader, slots, target};
use super::targets::{LIGHTMAP_POSITION, lightmap_normal_format};
use super::textures::GpuTextures;
use super::timing::Pass;

pub struct LightMapPass {
    /// Without the entry tint (`fs_main`) and with it (`fs_tinted`), by the targets' format.
    plain: wgpu::RenderPipeline,
    tinted: wgpu::RenderPipeline,
    /// Group 1: the scene's textures (`inc/texture.wgsl`), which the tint samples.
    layout: wgpu::BindGroupLayout,
}

impl LightMapPass {
    pub fn new(device: &wgpu::Device, draw: &wgpu::BindGroupLayout) -> LightMapPass {
        let module = shader(device, lucent_shaders::Shader::Lightmap);
        let f = wgpu::ShaderStages::FRAGMENT;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("light map textures"),
            entries: &[bind::storage(7, f, true), bind::storage(8, f, true)],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("light map"),
            bind_group_layouts: &[Some(draw), Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = |entry_tint: bool| {
            let targets = [
                target(LIGHTMAP_POSITION),
                target(lightmap_normal_format(entry_tint)),
            ];
            let fragment = if entry_tint { "fs_tinted" } else { "fs_main" };
            mesh_pipeline(
                device,
                "light map",
                &module,
                &pipeline_layout,
                fragment,
                &targets,
            )
        };
        LightMapPass {
            plain: pipeline(false),
            tinted: pipeline(true),
            layout,
        }
    }

    /// Group 1 of the pass: the scene's textures.
    pub fn bind_group(&self, device: &wgpu::Device, textures: &GpuTextures) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("light map textures"),
            layout: &self.layout,
            entries: &[
                bind::whole(7, &textures.table),
                bind::whole(8, &textures.texels),
            ],
        })
    }

    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, inputs: &Inputs<'_>) {
        let Inputs {
            targets,
            groups,
            meshes,
            scene,
            frame,
            timing,
            ..
        } = *inputs;
        // One pass per map: a directional light has one, a point light one or six (cube faces).
        let maps: Vec<(u32, u32)> = scene
            .lights
            .iter()
            .flat_map(|l| (0..l.faces).map(move |f| (l.first_view + f, l.first_layer + f)))
            .collect();
        let n = maps.len();
        for (li, &(view, layer)) in maps.iter().enumerate() {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("light map"),
                color_attachments: &[
                    clear_colour(
                        &targets.lightmap_position.layers[layer as usize],
                        wgpu::Color::TRANSPARENT,
                    ),
                    clear_colour(
                        &targets.lightmap_normal.layers[layer as usize],
                        wgpu::Color::TRANSPARENT,
                    ),
                ],
                depth_stencil_attachment: Some(clear_depth(&targets.lightmap_depth)),
                timestamp_writes: timing
                    .and_then(|t| t.render(Pass::LightMaps, li == 0, li + 1 == n)),
                ..Default::default()
            });
            pass.set_pipeline(if targets.layout.entry_tint {
                &self.tinted
            } else {
                &self.plain
            });
            pass.set_bind_group(1, &groups.lightmap, &[]);
            for (i, o) in frame.objects.iter().enumerate() {
                pass.set_bind_group(0, &groups.draw, &slots(view, i as u32));
                meshes[o.mesh.0].draw(&mut pass);
            }
        }
    }
}
