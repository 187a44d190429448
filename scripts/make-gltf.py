# Makes the glTF test and demo scenes with Blender's own glTF exporter
# (Debian's blender 3.4, io_scene_gltf2), headless:
#
#   blender -b --factory-startup --python scripts/make-gltf.py -- room OUTDIR
#   blender -b --factory-startup --python scripts/make-gltf.py -- materials OUTDIR
#   blender -b --factory-startup --python scripts/make-gltf.py -- textured OUTDIR
#
# "room": a closed box room (Blender metres, +z up) with a diffuse sphere and a
# rotated diffuse cube, an emissive ceiling panel (the area light) and a point
# light, a camera: written as OUTDIR/room.glb, OUTDIR/room.gltf (+ room.bin)
# and the sphere alone as OUTDIR/room_sphere.obj (the same mesh, for the
# hand-written Quasar twin tests/data/gltf/room_twin.json). Every material
# has Specular 0, so the import is Lambertian and loads without the new BSDFs.
# "materials": the same room with a rough gold sphere, a glass sphere and a
# rough red plastic cube (scenes/gltf_materials.glb).
# "textured": the room with a PNG texture on the floor and a JPEG on the back
# wall, written two ways: OUTDIR/textured.glb (images in the binary buffer)
# and OUTDIR/textured.gltf (+ textured.bin, checker.png, tiles.jpg: images as
# files), for tests/cpu/test_gltf_textures.cpp. (Blender's "glTF Embedded"
# puts images in bufferViews of a data: URI buffer, not data: URI images: the
# test makes that case from textured.gltf.)
import math
import os
import sys
import tempfile

import bpy

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
which = argv[0] if argv else "room"
outdir = os.path.abspath(argv[1] if len(argv) > 1 else ".")
os.makedirs(outdir, exist_ok=True)

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.resolution_x = 256
scene.render.resolution_y = 256


def material(name, base, specular=0.0, metallic=0.0, roughness=0.5, transmission=0.0, ior=1.5,
             emission=None, strength=0.0, thickness=0.0):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    p = m.node_tree.nodes["Principled BSDF"]
    p.inputs["Base Color"].default_value = (*base, 1.0)
    p.inputs["Specular"].default_value = specular
    p.inputs["Metallic"].default_value = metallic
    p.inputs["Roughness"].default_value = roughness
    p.inputs["Transmission"].default_value = transmission
    p.inputs["IOR"].default_value = ior
    if emission is not None:
        p.inputs["Emission"].default_value = (*emission, 1.0)
        p.inputs["Emission Strength"].default_value = strength
    if thickness > 0:
        # The exporter's "glTF Material Output" group: its Thickness becomes
        # KHR_materials_volume's thicknessFactor, which makes the glass solid
        # (without it glTF's transmission is thin-walled).
        g = bpy.data.node_groups.get("glTF Material Output")
        if g is None:
            g = bpy.data.node_groups.new("glTF Material Output", "ShaderNodeTree")
            g.inputs.new("NodeSocketFloat", "Thickness")
        n = m.node_tree.nodes.new("ShaderNodeGroup")
        n.node_tree = g
        n.inputs["Thickness"].default_value = thickness
    return m


def plane(name, size, location, rotation, mat):
    bpy.ops.mesh.primitive_plane_add(size=size, location=location, rotation=rotation)
    o = bpy.context.active_object
    o.name = name
    o.data.materials.append(mat)
    return o


white = material("white", (0.7, 0.7, 0.7))
red = material("red", (0.6, 0.1, 0.1))
green = material("green", (0.1, 0.5, 0.15))
lamp = material("lamp", (0.0, 0.0, 0.0), emission=(1.0, 1.0, 1.0), strength=5.0)

# The room: x in [-2, 2], y in [-2, 2], z in [0, 3]; every plane faces inward.
d = math.radians
floor = plane("floor", 4, (0, 0, 0), (0, 0, 0), white)
plane("ceiling", 4, (0, 0, 3), (d(180), 0, 0), white)
back = plane("back", 4, (0, 2, 1.5), (d(90), 0, 0), white)  # normal -y
plane("front", 4, (0, -2, 1.5), (d(-90), 0, 0), white)    # normal +y, behind the camera
plane("left", 4, (-2, 0, 1.5), (0, d(90), 0), red)        # normal +x
plane("right", 4, (2, 0, 1.5), (0, d(-90), 0), green)     # normal -x
# Scaled plane: exercises the node's scale.
panel = plane("lamp", 1, (0, 0.3, 2.99), (d(180), 0, 0), lamp)
panel.scale = (1.2, 0.8, 1.0)

if which == "room":
    sphere_mat = material("orange", (0.8, 0.35, 0.1))
    cube_mat = material("grey", (0.5, 0.5, 0.55))
else:
    sphere_mat = material("gold", (1.0, 0.78, 0.34), specular=0.5, metallic=1.0, roughness=0.35)
    cube_mat = material("red_plastic", (0.6, 0.05, 0.05), specular=0.5, roughness=0.4)
    glass = material("glass", (1.0, 1.0, 1.0), specular=0.5, roughness=0.0, transmission=1.0, ior=1.5, thickness=0.9)

bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=0.6, location=(-0.7, 0.4, 0.6))
sphere = bpy.context.active_object
sphere.name = "sphere"
bpy.ops.object.shade_smooth()
sphere.data.materials.append(sphere_mat)

# A cube as the child of an empty: the hierarchy and TRS compose.
bpy.ops.object.empty_add(location=(0.8, -0.2, 0.0), rotation=(0, 0, d(30)))
holder = bpy.context.active_object
holder.name = "holder"
bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0, 0, 0.5))
cube = bpy.context.active_object
cube.name = "cube"
cube.data.materials.append(cube_mat)
cube.parent = holder

if which == "textured":
    def image_file(name, w, h, texel, fmt, ext):
        # A small image of texel(x, y) -> (r, g, b), saved as a file first so
        # that the exporter writes it in that format (its "AUTO" image format).
        img = bpy.data.images.new(name, w, h)
        px = []
        for y in range(h):
            for x in range(w):
                px += [*texel(x, y), 1.0]
        img.pixels = px
        img.filepath_raw = os.path.join(tempfile.mkdtemp(), name + ext)
        img.file_format = fmt
        img.save()
        return img

    def textured(name, img):
        m = material(name, (1.0, 1.0, 1.0))
        t = m.node_tree.nodes.new("ShaderNodeTexImage")
        t.image = img
        t.interpolation = "Closest"
        m.node_tree.links.new(t.outputs["Color"], m.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
        return m

    checker = image_file("checker", 8, 8, lambda x, y: (0.8, 0.2, 0.1) if (x + y) % 2 else (0.1, 0.3, 0.7 * y / 7),
                         "PNG", ".png")
    tiles = image_file("tiles", 16, 16, lambda x, y: (x / 15.0, 0.5, y / 15.0), "JPEG", ".jpg")
    floor.data.materials[0] = textured("floor_png", checker)
    back.data.materials[0] = textured("wall_jpeg", tiles)

if which == "materials":
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=0.45, location=(0.5, -0.9, 0.45))
    g = bpy.context.active_object
    g.name = "glass_sphere"
    bpy.ops.object.shade_smooth()
    g.data.materials.append(glass)

bpy.ops.object.light_add(type="POINT", location=(1.0, -0.5, 2.2))
pl = bpy.context.active_object
pl.name = "point"
pl.data.energy = 100.0  # W: glTF intensity 100 / (4 pi) * 683 cd

bpy.ops.object.camera_add(location=(0.0, -1.9, 1.4), rotation=(d(85), 0, 0))
cam = bpy.context.active_object
cam.name = "camera"
cam.data.sensor_fit = "VERTICAL"
cam.data.angle_y = d(60)
scene.camera = cam

common = dict(export_cameras=True, export_lights=True, export_apply=True, export_yup=True)
if which == "room":
    bpy.ops.export_scene.gltf(filepath=os.path.join(outdir, "room.glb"), export_format="GLB", **common)
    bpy.ops.export_scene.gltf(filepath=os.path.join(outdir, "room.gltf"), export_format="GLTF_SEPARATE", **common)
    # The sphere alone, in the glTF's axes (+y up, -z forward), for the hand-written twin.
    bpy.ops.object.select_all(action="DESELECT")
    sphere.select_set(True)
    bpy.ops.wm.obj_export(filepath=os.path.join(outdir, "room_sphere.obj"), export_selected_objects=True,
                          export_materials=False, export_uv=False, export_normals=True,
                          forward_axis="NEGATIVE_Z", up_axis="Y")
elif which == "textured":
    common["export_image_format"] = "AUTO"  # PNG stays PNG, JPEG stays JPEG
    bpy.ops.export_scene.gltf(filepath=os.path.join(outdir, "textured.glb"), export_format="GLB", **common)
    bpy.ops.export_scene.gltf(filepath=os.path.join(outdir, "textured.gltf"), export_format="GLTF_SEPARATE", **common)
else:
    bpy.ops.export_scene.gltf(filepath=os.path.join(outdir, "gltf_materials.glb"), export_format="GLB", **common)
print("make-gltf: wrote", which, "to", outdir)
