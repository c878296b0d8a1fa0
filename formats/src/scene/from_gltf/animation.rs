//! A glTF file's animations and node hierarchy as a [`Rig`]: every channel that drives a node's
//! translation, rotation or scale, its keyframes checked (glTF 2.0, section 3.11: times strictly
//! increasing, one output per time or three for CUBICSPLINE), and the nodes' rest transforms.

use super::warnings::Warnings;
use crate::animation::{Animation, Channel, Interpolation, Property, Rig, Trs};
use crate::mesh::GltfFile;
use glam::{Mat4, Quat, Vec3, Vec4};
use gltf::accessor::{DataType, Dimensions};

/// Most keyframes of one channel: a minute at 60 keyframes a second, a hundred times over.
const MAX_KEYFRAMES: usize = 360_000;

/// The file's rig; morph-target weight channels are listed in `warnings` and left out.
pub(super) fn read_rig(
    file: &GltfFile,
    parents: &[Option<usize>],
    warnings: &mut Warnings,
) -> Result<Rig, String> {
    let doc = &file.gltf.document;
    let mut rest = Vec::new();
    let mut fixed = Vec::new();
    for node in doc.nodes() {
        match node.transform() {
            gltf::scene::Transform::Matrix { matrix } => {
                rest.push(Trs::default());
                fixed.push(Some(Mat4::from_cols_array_2d(&matrix)));
            }
            gltf::scene::Transform::Decomposed {
                translation,
                rotation,
                scale,
            } => {
                rest.push(Trs {
                    translation: Vec3::from(translation),
                    rotation: Quat::from_array(rotation),
                    scale: Vec3::from(scale),
                });
                fixed.push(None);
            }
        }
    }
    let mut animations = Vec::new();
    for anim in doc.animations() {
        let name = anim
            .name()
            .map_or_else(|| format!("animation {}", anim.index()), str::to_string);
        let mut channels = Vec::new();
        for channel in anim.channels() {
            let node = channel.target().node().index();
            let what = format!(
                "animation {} \"{name}\" channel {}",
                anim.index(),
                channel.index()
            );
            let property = match channel.target().property() {
                gltf::animation::Property::Translation => Property::Translation,
                gltf::animation::Property::Rotation => Property::Rotation,
                gltf::animation::Property::Scale => Property::Scale,
                gltf::animation::Property::MorphTargetWeights => {
                    warnings.push(format!("{what}: morph target weights ignored"));
                    continue;
                }
            };
            if fixed[node].is_some() {
                return Err(format!(
                    "{what} drives the {} of node {node}, which is given by a matrix (glTF: an animated node has translation, rotation and scale instead)",
                    property.name()
                ));
            }
            channels.push(
                read_channel(file, &channel, node, property).map_err(|e| format!("{what}: {e}"))?,
            );
        }
        animations.push(Animation { name, channels });
    }
    Ok(Rig {
        animations,
        parents: parents.to_vec(),
        rest,
        fixed,
        order: file.nodes.iter().map(|(n, _)| *n).collect(),
        ..Rig::default()
    })
}

fn read_channel(
    file: &GltfFile,
    channel: &gltf::animation::Channel,
    node: usize,
    property: Property,
) -> Result<Channel, String> {
    let sampler = channel.sampler();
    let interpolation = match sampler.interpolation() {
        gltf::animation::Interpolation::Step => Interpolation::Step,
        gltf::animation::Interpolation::Linear => Interpolation::Linear,
        gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
    };
    let input = sampler.input();
    let times = file
        .read_floats(&input, &[DataType::F32], Dimensions::Scalar)
        .map_err(|e| format!("input accessor {}: {e}", input.index()))?;
    if times.len() > MAX_KEYFRAMES {
        return Err(format!(
            "{} keyframes (at most {MAX_KEYFRAMES})",
            times.len()
        ));
    }
    if let Some(i) = times.iter().position(|t| !t.is_finite()) {
        return Err(format!(
            "keyframe {i}'s time is {} (expected seconds, a finite number)",
            times[i]
        ));
    }
    if let Some(i) = times.windows(2).position(|w| w[1] <= w[0]) {
        return Err(format!(
            "keyframe {} at {} s does not come after keyframe {i} at {} s (times must increase)",
            i + 1,
            times[i + 1],
            times[i]
        ));
    }
    let output = sampler.output();
    let (types, dims): (&[DataType], _) = match property {
        Property::Rotation => (
            &[
                DataType::F32,
                DataType::I8,
                DataType::U8,
                DataType::I16,
                DataType::U16,
            ],
            Dimensions::Vec4,
        ),
        Property::Translation | Property::Scale => (&[DataType::F32], Dimensions::Vec3),
    };
    let raw = file
        .read_floats(&output, types, dims)
        .map_err(|e| format!("output accessor {}: {e}", output.index()))?;
    let per = dims.multiplicity();
    let values: Vec<Vec4> = raw
        .chunks_exact(per)
        .map(|c| Vec4::new(c[0], c[1], c[2], c.get(3).copied().unwrap_or(0.0)))
        .collect();
    let per_key = if interpolation == Interpolation::CubicSpline {
        3
    } else {
        1
    };
    if values.len() != per_key * times.len() {
        return Err(format!(
            "output accessor {} has {} elements for {} keyframes (expected {} with {})",
            output.index(),
            values.len(),
            times.len(),
            per_key * times.len(),
            interpolation.name()
        ));
    }
    let limit = crate::limits::MAX_COORDINATE;
    if let Some(i) = values
        .iter()
        .position(|v| !v.is_finite() || v.abs().max_element() > limit)
    {
        return Err(format!(
            "output {i} is {} (expected finite numbers within {limit:e})",
            values[i]
        ));
    }
    if property == Property::Rotation {
        let value = |k: usize| values[per_key * k + per_key / 2];
        if let Some(k) = (0..times.len()).find(|&k| value(k).length() < 1e-3) {
            return Err(format!(
                "keyframe {k}'s rotation {} is not a unit quaternion",
                value(k)
            ));
        }
    }
    Ok(Channel {
        node,
        property,
        interpolation,
        times,
        values,
    })
}
