"""Procedural phasebench scenes, run inside Blender's embedded Python (bpy 3.4):

    blender -b --factory-startup --python scenes/phasebench_scene.py -- --spec SPEC.json --out DIR

Writes DIR/rgb_render.exr (linear, scene-referred RGB, float32), DIR/albedo_render.exr and
DIR/normal_render.exr (Cycles' denoising guides: albedo and normal of the first surface),
DIR/depth_render.exr (planar z-depth in metres from a separate one-sample, minimal-filter pass so
that edge pixels hold one surface's depth; Cycles writes 1e10 for background) and
DIR/scene_info.json (what was built). The same spec gives the same scene: every random draw comes
from random.Random(spec["seed"]).

Families: "indoor" and "outdoor" places (scenes/pb_places.py; layouts pictures, bookcase, kitchen,
window / garden, street, woodland, yard) with materials at the pixel's scale (scenes/pb_materials.py),
and test scenes "plane" (a fronto-parallel plane at spec["distance_m"], optionally of a material
family and with a relief of spec["displace_m"]), "sphere" (a sphere of spec["radius_m"] at
spec["centre_m"]) and "emissive" (an emission plane of spec["radiance"] filling the view).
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
    scene.cycles.adaptive_min_samples = int(SPEC.get("adaptive_min_samples", 0))  # 0: Cycles chooses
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


# ---------------------------------------------------------------- places
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pb_materials import Materials  # noqa: E402
from pb_places import Builder, indoor, outdoor  # noqa: E402

PIXEL_M_PER_M = cam_data.sensor_width / (cam_data.lens * scene.render.resolution_x)  # footprint per metre of depth
PHOTOS = []
for d in SPEC.get("texture_dirs", []):
    for root, _dirs, files in os.walk(d):
        PHOTOS += [os.path.join(root, f) for f in files if f.lower().endswith((".png", ".jpg", ".jpeg", ".pat"))]
PHOTOS.sort()
MATS = Materials(R, PIXEL_M_PER_M, PHOTOS)
MATS.bump_scale = float(SPEC.get("bump_scale", 0.5))
info = {"family": SPEC["family"], "objects": [], "pixel_footprint_m_per_m": PIXEL_M_PER_M}


def hdri_world(names, strength):
    """One of the CC0 environment maps Blender ships (datafiles/studiolights/world) as world light,
    turned about the vertical by a random angle."""
    folder = SPEC.get("hdri_dir") or bpy.utils.system_resource("DATAFILES", path="studiolights/world")
    avail = sorted(f for f in os.listdir(folder) if f.endswith(".exr") and f[:-4] in names) if folder and os.path.isdir(folder) else []
    if not avail:
        bg.inputs["Color"].default_value = (0.6, 0.65, 0.7, 1.0)
        bg.inputs["Strength"].default_value = strength
        info["world"] = {"hdri": None, "strength": strength}
        return
    name = R.choice(avail)
    nt = world.node_tree
    env = nt.nodes.new("ShaderNodeTexEnvironment")
    env.image = bpy.data.images.load(os.path.join(folder, name))
    coord = nt.nodes.new("ShaderNodeTexCoord")
    mp = nt.nodes.new("ShaderNodeMapping")
    mp.inputs["Rotation"].default_value = (0, 0, R.uniform(0, 2 * math.pi))
    nt.links.new(coord.outputs["Generated"], mp.inputs["Vector"])
    nt.links.new(mp.outputs["Vector"], env.inputs["Vector"])
    nt.links.new(env.outputs["Color"], bg.inputs["Color"])
    bg.inputs["Strength"].default_value = strength
    info["world"] = {"hdri": name, "strength": strength}


def lamp(kind, location, rotation, energy, size=0.5):
    ld = bpy.data.lights.new(kind, "AREA" if kind != "sun" else "SUN")
    ld.energy = energy
    if kind == "sun":
        ld.angle = math.radians(R.uniform(0.5, 3.0))  # soft-edged shadows as from a hazy sun
    else:
        ld.size = size
    lo = bpy.data.objects.new(kind, ld)
    lo.location = location
    lo.rotation_euler = rotation
    scene.collection.objects.link(lo)
    info.setdefault("lights", []).append({"kind": kind, "energy": energy})


fam = SPEC["family"]
if fam == "plane":
    bg.inputs["Strength"].default_value = 1.0
    d = float(SPEC["distance_m"])
    relief = "displace_m" in SPEC  # a plane just wider than the view, finely subdivided, for the relief
    bpy.ops.mesh.primitive_plane_add(size=(3 * TX * d) if relief else 100 * d, location=(0, d, 0), rotation=(math.radians(90), 0, 0))
    o = bpy.context.active_object
    o.data.materials.append(MATS.checker(20.0) if "material" not in SPEC else MATS.make(SPEC["material"], d))
    if "displace_m" in SPEC:  # relief of a known amplitude: depth must stay within it
        sub = o.modifiers.new("subdivide", "SUBSURF")
        sub.subdivision_type = "SIMPLE"
        sub.levels = sub.render_levels = 8
        t = bpy.data.textures.new("relief", "CLOUDS")
        t.noise_scale = 0.1 * TX * d
        dm = o.modifiers.new("displace", "DISPLACE")
        dm.texture = t
        dm.direction = "Z"
        dm.mid_level = 0.5
        dm.strength = float(SPEC["displace_m"])  # texture in [0, 1]: offsets within +-strength/2
    lamp("key", (0.0, -0.3, 0.1), (math.radians(90), 0, 0), 40.0, 0.4)
elif fam == "sphere":
    bg.inputs["Strength"].default_value = 0.5
    c = SPEC["centre_m"]
    bpy.ops.mesh.primitive_uv_sphere_add(radius=float(SPEC["radius_m"]), location=tuple(c), segments=256, ring_count=128)
    bpy.context.active_object.data.materials.append(MATS.checker(200.0))
    bpy.ops.object.shade_smooth()
    lamp("key", (0.0, -0.3, 0.1), (math.radians(90), 0, 0), 40.0, 0.4)
elif fam == "emissive":
    bg.inputs["Strength"].default_value = 0.0
    bpy.ops.mesh.primitive_plane_add(size=50, location=(0, 1.0, 0), rotation=(math.radians(90), 0, 0))
    bpy.context.active_object.data.materials.append(MATS.emission(SPEC["radiance"], 1.0))
elif fam in ("indoor", "outdoor"):
    near, far = float(SPEC.get("near_m", 0.45)), float(SPEC.get("far_m", 2.6))
    b = Builder(R, MATS, cam, SPEC, TX, TZ, info)
    if fam == "indoor":
        info["layout_info"] = indoor(b, near, far)
        hdri_world(["interior", "studio", "courtyard"], R.uniform(0.3, 1.0))
        ceiling, wall_y = info["layout_info"]["ceiling_z_m"], info["layout_info"]["wall_y_m"]
        lamp("ceiling", (R.uniform(-0.5, 0.5), wall_y * R.uniform(0.3, 0.6), ceiling - 0.05), (0, 0, 0), R.uniform(80, 250), 1.0)
        lamp("window", (R.choice([-1.4, 1.4]), wall_y * R.uniform(0.2, 0.7), ceiling * 0.6),
             (0, math.radians(90) * R.choice([-1, 1]), 0), R.uniform(50, 200), 1.2)
    else:
        info["layout_info"] = outdoor(b, near, far)
        hdri_world(["forest", "courtyard", "city", "sunrise", "sunset"], R.uniform(0.6, 1.5))
        lamp("sun", (0, 0, 5), (math.radians(R.uniform(25, 60)), 0, math.radians(R.uniform(-150, 150))), R.uniform(1.5, 4.0))
    b.apply_scale([o for o in scene.objects if o.type == "LIGHT"])
    gaps = b.rest_gaps()
    info["props_resting"] = len(gaps)
    info["rest_gap_m"] = [min(gaps), max(gaps)] if gaps else None
else:
    raise SystemExit("phasebench_scene.py: unknown family " + fam)
info["materials"] = MATS.log

T_BUILD = time.time() - T0


def render(samples, filter_width, outputs, guides=False):
    """One Cycles render, each (file, render-layer socket) of `outputs` written to OUT/<file>.exr.
    `guides` renders what the denoiser is guided by: the albedo and normal of the first surface
    each ray meets (Cycles' denoising data passes), with the lights, world and bounces off, so that
    a sample costs a camera ray and one shader evaluation and many samples are cheap."""
    scene.cycles.samples = samples
    scene.cycles.filter_width = filter_width
    vl = scene.view_layers[0]
    vl.use_pass_z = any(sock == "Depth" for _f, sock in outputs)
    vl.cycles.denoising_store_passes = any(sock.startswith("Denoising") for _f, sock in outputs)
    socks = {sock for _f, sock in outputs}
    for flag, sock in LIGHT_PASS_FLAGS:
        setattr(vl, flag, sock in socks)
    saved = (scene.cycles.max_bounces, bg.inputs["Strength"].default_value, [o.hide_render for o in LIGHTS])
    if guides:
        scene.cycles.max_bounces = 0
        bg.inputs["Strength"].default_value = 0.0
        for o in LIGHTS:
            o.hide_render = True
    scene.use_nodes = True
    nt = scene.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    rl = nt.nodes.new("CompositorNodeRLayers")
    for name, socket in outputs:
        fo = nt.nodes.new("CompositorNodeOutputFile")
        fo.base_path = OUT
        fo.format.file_format = "OPEN_EXR"
        fo.format.color_depth = "32"
        fo.format.exr_codec = "ZIP"
        fo.format.color_mode = "RGB"  # EXR offers RGB/RGBA only; depth is replicated in R, G, B
        fo.file_slots.clear()
        fo.file_slots.new(name)
        nt.links.new(rl.outputs[socket], fo.inputs[0])
    comp = nt.nodes.new("CompositorNodeComposite")
    nt.links.new(rl.outputs["Image"], comp.inputs["Image"])
    scene.render.filepath = os.path.join(OUT, "_composite")
    bpy.ops.render.render(write_still=False)
    for name, _socket in outputs:  # the file output node appends the frame number
        os.replace(os.path.join(OUT, name + "%04d.exr" % scene.frame_current), os.path.join(OUT, name + ".exr"))
    scene.cycles.max_bounces, bg.inputs["Strength"].default_value = saved[0], saved[1]
    for o, h in zip(LIGHTS, saved[2]):
        o.hide_render = h


LIGHTS = [o for o in scene.objects if o.type == "LIGHT"]
GUIDES = [("albedo_render", "Denoising Albedo"), ("normal_render", "Denoising Normal")]
# The colour render split by light path (spec "light_passes"): the denoiser smooths the indirect
# light, which is noisy and smooth, apart from the direct light, which carries shadows and bump shading.
LIGHT_PASS_FLAGS = [("use_pass_diffuse_direct", "DiffDir"), ("use_pass_diffuse_indirect", "DiffInd"),
                    ("use_pass_diffuse_color", "DiffCol"), ("use_pass_glossy_direct", "GlossDir"),
                    ("use_pass_glossy_indirect", "GlossInd"), ("use_pass_glossy_color", "GlossCol")]
LIGHT_PASSES = [(sock.lower() + "_render", sock) for _flag, sock in LIGHT_PASS_FLAGS] if SPEC.get("light_passes", False) else []
SAMPLES = int(SPEC.get("samples", 32))
GUIDE_SAMPLES = int(SPEC.get("guide_samples", 0))  # 0: the guides come from the colour render itself
# Pixel filter width: the presets ask 0.01 px (point sampling at the pixel centre: one surface per
# pixel, an albedo pass without sampling noise; the coded camera's PSF integrates the pixel itself).
FILTER = float(SPEC.get("filter_width_px", 1.5))
# Depth from the colour render itself when that render is point-sampled: Cycles writes its depth
# pass from each pixel's first sample only, which is the ray a 1-sample render at the same filter
# and seed traces, so the pass is the separate depth render's bytes (measured: identical on quick
# and tauagent frames; test Render.DepthFromThePointSampledColourRenderIsTheSeparateOnes) and the
# separate render's 3-4 s a frame are saved. A wider filter jitters that first sample off the
# pixel centre, so it keeps the separate render.
DEPTH_PASS = SPEC.get("depth_pass", "colour" if FILTER <= 0.01 else "separate")
t1 = time.time()
render(SAMPLES, FILTER, [("rgb_render", "Image")] + ([("depth_render", "Depth")] if DEPTH_PASS == "colour" else []) +
       ([] if GUIDE_SAMPLES else GUIDES) + LIGHT_PASSES)
T_RGB = time.time() - t1
t3 = time.time()
if GUIDE_SAMPLES:
    # The albedo carries the texture into the denoised frame untouched, so its own sampling noise
    # (texture seen through a few jittered rays per pixel) would stay: it gets many samples here.
    render(GUIDE_SAMPLES, FILTER, GUIDES, guides=True)
T_GUIDES = time.time() - t3
t2 = time.time()
# Depth: one sample through each pixel centre (filter width ~0): one surface per pixel, no blend.
if DEPTH_PASS == "separate":
    render(1, 0.01, [("depth_render", "Depth")])
T_DEPTH = time.time() - t2
info.update({"blender_version": bpy.app.version_string, "seconds": {"build": T_BUILD, "render_rgb": T_RGB,
             "render_guides": T_GUIDES, "render_depth": T_DEPTH}, "samples": SAMPLES, "guide_samples": GUIDE_SAMPLES,
             "depth_samples": 1, "depth_pass": DEPTH_PASS,
             "adaptive_threshold": float(SPEC.get("adaptive_threshold", 0.0)), "background_depth": 1e10})
with open(os.path.join(OUT, "scene_info.json"), "w") as f:
    json.dump(info, f, indent=1)
