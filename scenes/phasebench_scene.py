"""Procedural phasebench scenes, run inside Blender's embedded Python (bpy 3.4):

    blender -b --factory-startup --python scenes/phasebench_scene.py -- --spec SPEC.json --out DIR

Writes DIR/rgb_render.exr (linear, scene-referred RGB, float32), DIR/depth_render.exr (planar
z-depth in metres from a separate one-sample, minimal-filter pass so that edge pixels hold one
surface's depth; Cycles writes 1e10 for background) and DIR/scene_info.json (what was built).
The same spec gives the same scene: every random draw comes from random.Random(spec["seed"]).

Families: "indoor" (room, tables, boxes, shelves, posters with natural images), "outdoor" (terrain,
rocks, instanced clutter, buildings, sky), and test scenes "plane" (a fronto-parallel plane at
spec["distance_m"]), "sphere" (a sphere of spec["radius_m"] at spec["centre_m"]) and "emissive" (an
emission plane of spec["radiance"] filling the view).
"""
import json
import math
import os
import random
import sys
import time

import bpy

T0 = time.time()


def args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    out = {}
    for k, v in zip(argv[0::2], argv[1::2]):
        out[k.lstrip("-")] = v
    if "spec" not in out or "out" not in out:
        raise SystemExit("phasebench_scene.py: usage: -- --spec SPEC.json --out DIR")
    return out


A = args()
with open(A["spec"]) as f:
    SPEC = json.load(f)
OUT = A["out"]
R = random.Random(int(SPEC.get("seed", 1)))
os.makedirs(OUT, exist_ok=True)

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.use_denoising = False
scene.cycles.seed = int(SPEC.get("render_seed", SPEC.get("seed", 1)))
scene.cycles.samples = int(SPEC.get("samples", 32))
scene.cycles.max_bounces = int(SPEC.get("max_bounces", 4))
scene.cycles.diffuse_bounces = int(SPEC.get("diffuse_bounces", 4))
scene.cycles.glossy_bounces = int(SPEC.get("glossy_bounces", 4))
# Adaptive sampling stops a pixel once its estimated noise falls below the threshold (0: off, every
# pixel gets `samples`); flat and bright regions then cost a fraction of the full count.
_adaptive = float(SPEC.get("adaptive_threshold", 0.0))
scene.cycles.use_adaptive_sampling = _adaptive > 0
if _adaptive > 0:
    scene.cycles.adaptive_threshold = _adaptive
    scene.cycles.adaptive_min_samples = int(SPEC.get("adaptive_min_samples", 32))
# Without a denoiser, noise is the price of samples. These cut its worst part (fireflies from
# indirect and glossy paths) at a small bias: clamp indirect contributions, blur glossy, no caustics.
scene.cycles.sample_clamp_indirect = float(SPEC.get("clamp_indirect", 1.0))
scene.cycles.blur_glossy = 1.0
scene.cycles.caustics_reflective = False
scene.cycles.caustics_refractive = False
scene.render.resolution_x = int(SPEC["width"])
scene.render.resolution_y = int(SPEC["height"])
scene.render.resolution_percentage = 100
scene.render.threads_mode = "FIXED"
scene.render.threads = int(SPEC.get("threads", 2))
scene.view_settings.view_transform = "Standard"  # EXR stays linear either way; the preview uses Standard
scene.view_settings.look = "None"
scene.view_settings.exposure = 0.0
scene.view_settings.gamma = 1.0

# ---------------------------------------------------------------- camera
cam_data = bpy.data.cameras.new("camera")
cam_data.lens = float(SPEC["camera"]["focal_length_mm"])
cam_data.sensor_fit = "HORIZONTAL"
cam_data.sensor_width = float(SPEC["camera"]["sensor_width_mm"])
cam_data.clip_start = float(SPEC.get("clip_start_m", 0.05))
cam_data.clip_end = float(SPEC.get("clip_end_m", 1000.0))
cam = bpy.data.objects.new("camera", cam_data)
scene.collection.objects.link(cam)
scene.camera = cam
# Camera at the origin looking along -Z of Blender's camera = world +Y here: rotate x by 90 deg.
cam.location = (0.0, 0.0, float(SPEC.get("camera_height_m", 0.0)))
cam.rotation_euler = (math.radians(90.0), 0.0, 0.0)

# Half-extents of the view per metre of depth: objects are placed in view fractions, so the same
# spec fills the frame whatever the lens (thesis-kowa: 1.28 mm sensor behind 16 mm, a 4.6 deg view).
TX = cam_data.sensor_width / (2.0 * cam_data.lens)
TZ = TX * scene.render.resolution_y / scene.render.resolution_x

world = bpy.data.worlds.new("world")
scene.world = world
world.use_nodes = True
bg = world.node_tree.nodes["Background"]


# ---------------------------------------------------------------- materials
def material(name, kind, **p):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nt = m.node_tree
    bsdf = nt.nodes["Principled BSDF"]
    bsdf.inputs["Roughness"].default_value = p.get("roughness", 0.6)
    colour = p.get("colour", (0.5, 0.5, 0.5))
    if kind == "flat":
        bsdf.inputs["Base Color"].default_value = (*colour, 1.0)
        return m
    coord = nt.nodes.new("ShaderNodeTexCoord")
    mapping = nt.nodes.new("ShaderNodeMapping")
    mapping.inputs["Scale"].default_value = p.get("scale", (4.0, 4.0, 4.0))
    nt.links.new(coord.outputs["UV" if kind == "image" else "Object"], mapping.inputs["Vector"])
    if kind == "image":
        tex = nt.nodes.new("ShaderNodeTexImage")
        tex.image = bpy.data.images.load(p["image"])
        tex.extension = "REPEAT"
        nt.links.new(mapping.outputs["Vector"], tex.inputs["Vector"])
        nt.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
        return m
    tex = nt.nodes.new({"noise": "ShaderNodeTexNoise", "voronoi": "ShaderNodeTexVoronoi", "wave": "ShaderNodeTexWave",
                        "brick": "ShaderNodeTexBrick", "checker": "ShaderNodeTexChecker"}[kind])
    nt.links.new(mapping.outputs["Vector"], tex.inputs["Vector"])
    ramp = nt.nodes.new("ShaderNodeValToRGB")
    c1 = p.get("colour2", (R.random(), R.random(), R.random()))
    ramp.color_ramp.elements[0].color = (*colour, 1.0)
    ramp.color_ramp.elements[1].color = (*c1, 1.0)
    out = tex.outputs["Fac"] if "Fac" in tex.outputs else tex.outputs[0]
    if kind == "voronoi":
        out = tex.outputs["Distance"]
    nt.links.new(out, ramp.inputs["Fac"])
    nt.links.new(ramp.outputs["Color"], bsdf.inputs["Base Color"])
    if kind in ("noise", "voronoi", "wave"):
        bump = nt.nodes.new("ShaderNodeBump")
        bump.inputs["Strength"].default_value = p.get("bump", 0.2)
        nt.links.new(out, bump.inputs["Height"])
        nt.links.new(bump.outputs["Normal"], bsdf.inputs["Normal"])
    return m


def emission_material(name, rgb, strength):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nt = m.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    e = nt.nodes.new("ShaderNodeEmission")
    e.inputs["Color"].default_value = (*rgb, 1.0)
    e.inputs["Strength"].default_value = strength
    o = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(e.outputs["Emission"], o.inputs["Surface"])
    return m


IMAGES = sorted(os.path.join(SPEC["image_dir"], f) for f in os.listdir(SPEC["image_dir"])
                if f.lower().endswith((".png", ".jpg"))) if SPEC.get("image_dir") else []


def random_material(name, allow_flat=True):
    kinds = ["noise", "voronoi", "wave", "brick", "checker"] + (["image"] * 2 if IMAGES else []) + (["flat"] if allow_flat else [])
    k = R.choice(kinds)
    colour = (R.uniform(0.05, 0.9), R.uniform(0.05, 0.9), R.uniform(0.05, 0.9))
    p = {"colour": colour, "scale": (R.uniform(2, 12),) * 3, "roughness": R.uniform(0.2, 0.9)}
    if k == "image":
        p["image"] = R.choice(IMAGES)
        p["scale"] = (1.0, 1.0, 1.0)
    return material(name, k, **p)


def add(obj, mat):
    scene.collection.objects.link(obj) if obj.name not in scene.collection.objects else None
    if mat is not None:
        obj.data.materials.append(mat)
    return obj


def box(name, centre, size, mat, rot_z=0.0):
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=centre, rotation=(0, 0, rot_z))
    o = bpy.context.active_object
    o.name = name
    o.scale = size
    bpy.ops.object.transform_apply(scale=True)
    bpy.ops.object.editmode_toggle()
    bpy.ops.uv.cube_project(cube_size=1.0)
    bpy.ops.object.editmode_toggle()
    o.data.materials.append(mat)
    return o


def plane(name, centre, size, mat, rotation=(math.radians(90), 0, 0)):
    bpy.ops.mesh.primitive_plane_add(size=1.0, location=centre, rotation=rotation)
    o = bpy.context.active_object
    o.name = name
    o.scale = (size[0], size[1], 1.0)
    bpy.ops.object.transform_apply(scale=True)
    if mat is not None:
        o.data.materials.append(mat)
    return o


def near_far():
    return float(SPEC.get("near_m", 0.45)), float(SPEC.get("far_m", 3.0))


def lights(strength=3.0, indoor=False):
    # Key light beside the camera, aimed along the view (the scenes are small: a 4.6 deg view).
    key = bpy.data.lights.new("key", "AREA")
    key.energy = float(SPEC.get("key_light_w", 40.0)) * R.uniform(0.6, 1.4)
    key.size = 0.4
    ko = bpy.data.objects.new("key", key)
    ko.location = (R.uniform(-0.15, 0.15), -0.3, R.uniform(0.0, 0.2))
    ko.rotation_euler = (math.radians(R.uniform(80, 95)), 0, math.radians(R.uniform(-8, 8)))
    scene.collection.objects.link(ko)
    if indoor:
        return
    sun = bpy.data.lights.new("sun", "SUN")
    sun.energy = strength
    so = bpy.data.objects.new("sun", sun)
    so.rotation_euler = (math.radians(R.uniform(30, 60)), math.radians(R.uniform(-30, 30)), math.radians(R.uniform(0, 360)))
    scene.collection.objects.link(so)
    area = bpy.data.lights.new("area", "AREA")
    area.energy = R.uniform(20, 60)
    area.size = 1.5
    ao = bpy.data.objects.new("area", area)
    ao.location = (R.uniform(-1, 1), 0.2, R.uniform(1.0, 1.8))
    ao.rotation_euler = (math.radians(-20), 0, 0)
    scene.collection.objects.link(ao)


info = {"family": SPEC["family"], "objects": []}
fam = SPEC["family"]
if fam == "plane":
    bg.inputs["Strength"].default_value = 1.0
    d = float(SPEC["distance_m"])
    plane("plane", (0, d, 0), (100 * d, 100 * d), material("m", "checker", scale=(20, 20, 20)))
    lights()
elif fam == "sphere":
    bg.inputs["Strength"].default_value = 0.5
    c = SPEC["centre_m"]
    bpy.ops.mesh.primitive_uv_sphere_add(radius=float(SPEC["radius_m"]), location=tuple(c), segments=256, ring_count=128)
    bpy.context.active_object.data.materials.append(material("m", "flat"))
    bpy.ops.object.shade_smooth()
    lights()
elif fam == "emissive":
    bg.inputs["Strength"].default_value = 0.0
    d = 1.0
    plane("emitter", (0, d, 0), (50, 50), emission_material("e", SPEC["radiance"], 1.0))
elif fam == "indoor":
    near, far = near_far()
    bg.inputs["Color"].default_value = (0.05, 0.05, 0.06, 1.0)
    bg.inputs["Strength"].default_value = 0.2
    depth = R.uniform(far * 0.75, far * 0.95)  # back wall, about the far end of the working range
    half_w = R.uniform(0.8, 1.1) * TX * depth
    floor_z, ceil_z = -R.uniform(0.6, 1.0) * TZ * depth, R.uniform(0.7, 1.1) * TZ * depth
    wall = random_material("wall")
    plane("back_wall", (0, depth, 0), (2 * half_w + 2, ceil_z - floor_z + 2), wall)
    plane("floor", (0, depth / 2, floor_z), (2 * half_w + 2, depth + 1), random_material("floor", allow_flat=False), rotation=(0, 0, 0))
    plane("ceiling", (0, depth / 2, ceil_z), (2 * half_w + 2, depth + 1), material("ceiling", "flat", colour=(0.8, 0.8, 0.78)),
          rotation=(0, 0, 0))
    plane("left_wall", (-half_w, depth / 2, 0), (depth + 1, ceil_z - floor_z + 2), random_material("lwall"), rotation=(math.radians(90), 0, math.radians(90)))
    plane("right_wall", (half_w, depth / 2, 0), (depth + 1, ceil_z - floor_z + 2), random_material("rwall"), rotation=(math.radians(90), 0, math.radians(90)))
    for k in range(R.randint(1, 3)):  # posters with natural images on the back wall
        if IMAGES:
            pw = R.uniform(0.25, 0.5) * 2 * TX * depth
            plane("poster%d" % k, (R.uniform(-0.6, 0.6) * TX * depth, depth - 0.002, R.uniform(-0.5, 0.5) * TZ * depth),
                  (pw, pw * R.uniform(0.6, 0.9)), material("poster%d" % k, "image", image=R.choice(IMAGES), scale=(1, 1, 1)))
    # Objects spread over the working range (near to far in inverse depth, so Psi is covered evenly).
    n = int(SPEC.get("objects", 12))
    for k in range(n):
        inv = R.uniform(1.0 / far, 1.0 / near)
        y = 1.0 / inv
        x = R.uniform(-1.0, 1.0) * TX * y
        z = R.uniform(-1.0, 1.0) * TZ * y
        s = R.uniform(0.15, 0.6) * 2 * TZ * y
        kind = R.choice(["box", "box", "sphere", "thin", "shelf"])
        if kind == "box":
            box("box%d" % k, (x, y, z), (s, s * R.uniform(0.5, 1.5), s * R.uniform(0.5, 1.5)), random_material("b%d" % k), R.uniform(0, 3.14))
        elif kind == "sphere":
            bpy.ops.mesh.primitive_uv_sphere_add(radius=s / 2, location=(x, y, z), segments=48, ring_count=24)
            bpy.context.active_object.data.materials.append(random_material("s%d" % k))
        elif kind == "thin":  # thin structures at depth edges: rods
            bpy.ops.mesh.primitive_cylinder_add(radius=R.uniform(0.004, 0.015) * TX * y, depth=s * 4, location=(x, y, z),
                                                rotation=(R.uniform(0, 3.14), R.uniform(0, 3.14), 0))
            bpy.context.active_object.data.materials.append(random_material("t%d" % k))
        else:  # a shelf: a board with a few boxes on it
            box("shelf%d" % k, (x, y, z), (s * 2, s * 0.6, s * 0.08), random_material("sh%d" % k))
            for j in range(3):
                box("item%d_%d" % (k, j), (x + (j - 1) * s * 0.6, y, z + s * 0.2), (s * 0.3, s * 0.3, s * 0.35), random_material("i%d%d" % (k, j)))
        info["objects"].append({"kind": kind, "y_m": y})
    lights(indoor=True)
elif fam == "outdoor":
    near, far = near_far()
    sky = world.node_tree.nodes.new("ShaderNodeTexSky")
    sky.sky_type = "HOSEK_WILKIE"
    sky.sun_direction = (R.uniform(-0.5, 0.5), R.uniform(0.2, 0.8), R.uniform(0.3, 0.8))
    world.node_tree.links.new(sky.outputs["Color"], bg.inputs["Color"])
    bg.inputs["Strength"].default_value = 1.0
    ground_z = -R.uniform(0.5, 0.9) * TZ * far
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=200, y_subdivisions=200, size=60, location=(0, 28, ground_z))
    terrain = bpy.context.active_object
    tex = bpy.data.textures.new("terrain", "CLOUDS")
    tex.noise_scale = R.uniform(0.2, 0.6)
    mod = terrain.modifiers.new("displace", "DISPLACE")
    mod.texture = tex
    mod.strength = R.uniform(0.2, 0.5) * TZ * far  # gentle at this scale: the view is centimetres high near by
    terrain.data.materials.append(random_material("ground", allow_flat=False))
    for k in range(R.randint(2, 5)):  # buildings in the distance
        h = R.uniform(2, 8)
        box("building%d" % k, (R.uniform(-12, 12), R.uniform(15, 40), ground_z + h / 2), (R.uniform(2, 5), R.uniform(2, 5), h),
            material("bm%d" % k, "brick", colour=(0.6, 0.3, 0.2), colour2=(0.8, 0.8, 0.75), scale=(2, 2, 2)))
    n = int(SPEC.get("objects", 16))
    for k in range(n):  # rocks and clutter over the working range
        inv = R.uniform(1.0 / far, 1.0 / near)
        y = 1.0 / inv
        x = R.uniform(-1.0, 1.0) * TX * y
        s = R.uniform(0.15, 0.6) * 2 * TZ * y
        bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3, radius=s / 2, location=(x, y, R.uniform(-1.0, 0.6) * TZ * y))
        rock = bpy.context.active_object
        rock.scale = (1.0, R.uniform(0.6, 1.4), R.uniform(0.4, 1.0))
        d = rock.modifiers.new("d", "DISPLACE")
        t = bpy.data.textures.new("rock%d" % k, "VORONOI")
        d.texture = t
        d.strength = s * 0.2
        rock.data.materials.append(random_material("r%d" % k, allow_flat=False))
        info["objects"].append({"kind": "rock", "y_m": y})
    for k in range(R.randint(10, 30)):  # vegetation-like instanced blades
        yb = R.uniform(near, far)
        bpy.ops.mesh.primitive_cone_add(radius1=0.01 * TX * yb, depth=R.uniform(0.2, 0.6) * TZ * yb,
                                        location=(R.uniform(-1, 1) * TX * yb, yb, R.uniform(-1.0, -0.3) * TZ * yb))
        bpy.context.active_object.data.materials.append(material("g%d" % k, "flat", colour=(0.1, R.uniform(0.3, 0.6), 0.1)))
    lights(R.uniform(2.0, 5.0))
else:
    raise SystemExit("phasebench_scene.py: unknown family " + fam)

T_BUILD = time.time() - T0


def render(path, samples, filter_width, passes_z):
    scene.cycles.samples = samples
    scene.cycles.filter_width = filter_width
    vl = scene.view_layers[0]
    vl.use_pass_z = passes_z
    scene.use_nodes = True
    nt = scene.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    rl = nt.nodes.new("CompositorNodeRLayers")
    fo = nt.nodes.new("CompositorNodeOutputFile")
    fo.base_path = OUT
    fo.format.file_format = "OPEN_EXR"
    fo.format.color_depth = "32"
    fo.format.exr_codec = "ZIP"
    fo.file_slots.clear()
    fo.format.color_mode = "RGB"  # EXR offers RGB/RGBA only; depth is replicated in R, G, B
    if passes_z:
        fo.file_slots.new(path)
        nt.links.new(rl.outputs["Depth"], fo.inputs[0])
    else:
        fo.file_slots.new(path)
        nt.links.new(rl.outputs["Image"], fo.inputs[0])
    comp = nt.nodes.new("CompositorNodeComposite")
    nt.links.new(rl.outputs["Image"], comp.inputs["Image"])
    scene.render.filepath = os.path.join(OUT, "_composite")
    bpy.ops.render.render(write_still=False)
    # The file output node appends the frame number.
    src = os.path.join(OUT, path + "%04d.exr" % scene.frame_current)
    os.replace(src, os.path.join(OUT, path + ".exr"))


t1 = time.time()
render("rgb_render", int(SPEC.get("samples", 32)), float(SPEC.get("filter_width_px", 1.5)), False)
T_RGB = time.time() - t1
t2 = time.time()
# Depth: one sample through each pixel centre (filter width ~0): one surface per pixel, no blend.
render("depth_render", 1, 0.01, True)
T_DEPTH = time.time() - t2
info.update({"blender_version": bpy.app.version_string, "seconds": {"build": T_BUILD, "render_rgb": T_RGB,
             "render_depth": T_DEPTH}, "samples": int(SPEC.get("samples", 32)), "depth_samples": 1,
             "adaptive_threshold": float(SPEC.get("adaptive_threshold", 0.0)), "background_depth": 1e10})
with open(os.path.join(OUT, "scene_info.json"), "w") as f:
    json.dump(info, f, indent=1)
