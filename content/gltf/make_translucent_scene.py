"""Builds Lucent's glTF test scene in Blender and exports it as GLB.

Run: blender -b --factory-startup -P content/gltf/make_translucent_scene.py -- out.glb

The scene (docs/SCENE.md, section 11): a translucent "Jade" sphere whose Principled BSDF
transmits (KHR_materials_transmission), with an index of refraction (KHR_materials_ior) and a
Volume Absorption node (KHR_materials_volume, which Blender's exporter writes only with a
"glTF Material Output" group giving a thickness); a "Marble" cube, child of a rotated and
scaled "Plinth" empty, whose material names a Lucent preset in a custom property that the
exporter writes as `extras`; an opaque floor; a perspective camera, a sun, a point light and a
spot light. The sphere is shaded smooth, the cube keeps its sharp edges (auto smooth), and the
floor has custom split normals, so the file's own normals are what Lucent must keep.
"""

import math
import sys

import bpy

out = sys.argv[sys.argv.index("--") + 1]

for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj, do_unlink=True)

scene = bpy.context.scene
# Millimetres per file unit: the objects are about 20 mm across, a size at which the measured
# presets scatter visibly. The exporter writes lights in photometric units (683 lm/W: the sun's
# 3 W/m^2 becomes 2049 lux), so the exposure of 1/683 brings them back to Blender's values. The
# point and spot lights are a few centimetres from the objects at this scale, so their powers
# are a few hundredths of a watt (0.05 W at 4 units = 40 mm gives about the sun's irradiance).
scene["lucent"] = {"unit_mm": 10.0, "exposure": 1.0 / 683.0}
scene.render.resolution_x = 320
scene.render.resolution_y = 240


def principled(name, base, roughness=0.4):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*base, 1.0)
    bsdf.inputs["Roughness"].default_value = roughness
    return mat, bsdf


def gltf_output_group():
    """The node group Blender's glTF exporter reads the volume thickness from."""
    group = bpy.data.node_groups.get("glTF Material Output")
    if group is None:
        group = bpy.data.node_groups.new("glTF Material Output", "ShaderNodeTree")
        group.inputs.new("NodeSocketFloat", "Thickness")
        group.nodes.new("NodeGroupInput")
    return group


# Jade: transmission, IOR and volume absorption.
jade, bsdf = principled("Jade", (0.6, 0.85, 0.6), roughness=0.3)
bsdf.inputs["Transmission"].default_value = 1.0
bsdf.inputs["IOR"].default_value = 1.4
nodes = jade.node_tree.nodes
absorb = nodes.new("ShaderNodeVolumeAbsorption")
absorb.inputs["Color"].default_value = (0.35, 0.8, 0.45, 1.0)
absorb.inputs["Density"].default_value = 0.5
jade.node_tree.links.new(absorb.outputs["Volume"], nodes["Material Output"].inputs["Volume"])
settings = nodes.new("ShaderNodeGroup")
settings.node_tree = gltf_output_group()
settings.inputs["Thickness"].default_value = 1.0

# Marble: a Lucent preset through a custom property (exported as extras.lucent).
marble, _ = principled("Marble", (0.9, 0.9, 0.88))
marble["lucent"] = {"preset": "marble"}

floor_mat, _ = principled("Floor", (0.5, 0.45, 0.4), roughness=0.8)

bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3, radius=0.9, location=(-1.1, 0.9, 0.3))
sphere = bpy.context.active_object
sphere.name = "Jade sphere"
sphere.rotation_euler = (math.radians(20), 0.0, math.radians(35))
sphere.scale = (1.0, 1.1, 1.0)
bpy.ops.object.shade_smooth()
sphere.data.materials.append(jade)

bpy.ops.object.empty_add(type="PLAIN_AXES", location=(1.2, -0.4, 0.0))
plinth = bpy.context.active_object
plinth.name = "Plinth"
plinth.rotation_euler = (0.0, 0.0, math.radians(-25))
plinth.scale = (1.2, 1.2, 1.2)

bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.0, 0.0, 0.6))
cube = bpy.context.active_object
cube.name = "Marble cube"
cube.rotation_euler = (math.radians(10), math.radians(15), math.radians(40))
bpy.ops.object.shade_smooth()
cube.data.use_auto_smooth = True
cube.data.auto_smooth_angle = math.radians(30)
cube.data.materials.append(marble)
cube.parent = plinth

bpy.ops.mesh.primitive_plane_add(size=1.0, location=(0.0, 0.0, -0.6))
floor = bpy.context.active_object
floor.name = "Floor"
floor.scale = (8.0, 8.0, 1.0)
floor.data.use_auto_smooth = True
floor.data.normals_split_custom_set([(0.0, 0.0, 1.0)] * len(floor.data.loops))
floor.data.materials.append(floor_mat)

bpy.ops.object.camera_add(location=(0.0, -6.5, 3.2))
camera = bpy.context.active_object
camera.name = "Camera"
camera.rotation_euler = (math.radians(66), 0.0, 0.0)
camera.data.lens = 40.0
scene.camera = camera

bpy.ops.object.light_add(type="SUN", location=(3.0, -2.0, 5.0))
sun = bpy.context.active_object
sun.name = "Sun"
sun.rotation_euler = (math.radians(40), math.radians(25), math.radians(20))
sun.data.energy = 3.0

bpy.ops.object.light_add(type="POINT", location=(-2.5, -2.0, 2.5))
bulb = bpy.context.active_object
bulb.name = "Bulb"
bulb.data.energy = 0.05
bulb.data.color = (1.0, 0.85, 0.7)

bpy.ops.object.light_add(type="SPOT", location=(2.0, 2.5, 3.0))
spot = bpy.context.active_object
spot.name = "Spot"
spot.rotation_euler = (math.radians(-40), math.radians(30), 0.0)
spot.data.energy = 0.03

bpy.ops.export_scene.gltf(
    filepath=out,
    export_format="GLB",
    export_cameras=True,
    export_lights=True,
    export_extras=True,
    export_yup=True,
    export_apply=False,
    export_texcoords=False,
    export_normals=True,
)
