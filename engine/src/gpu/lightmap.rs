//! The light-map pass (METHOD.md section 5, step 1): every object rendered from each light into
//! one layer per light of world position + object id and normal. Run only when the lights or the
//! geometry change.

use super::bind::{Inputs, clear_colour, clear_depth, mesh_pipeline, shader, slots, target};
use super::targets::{LIGHTMAP_NORMAL, LIGHTMAP_POSITION};
use super::timing::Pass;

pub struct LightMapPass {
    pipeline: wgpu::RenderPipeline,
}

impl LightMapPass {
    pub fn new(device: &wgpu::Device, draw: &wgpu::BindGroupLayout) -> LightMapPass {
        let module = shader(device, lucent_shaders::Shader::Lightmap);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("light map"),
            bind_group_layouts: &[Some(draw)],
            immediate_size: 0,
        });
        LightMapPass {
            pipeline: mesh_pipeline(
                device,
                "light map",
                &module,
                &layout,
                &[target(LIGHTMAP_POSITION), target(LIGHTMAP_NORMAL)],
            ),
        }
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
            pass.set_pipeline(&self.pipeline);
            for (i, o) in frame.objects.iter().enumerate() {
                pass.set_bind_group(0, &groups.draw, &slots(view, i as u32));
                meshes[o.mesh.0].draw(&mut pass);
            }
        }
    }
}
