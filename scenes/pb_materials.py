"""Materials for the phasebench scenes, at the scale the pixel sees (run inside Blender 3.4).

Every material is built for a reference planar depth d (metres) and the render camera's pixel
footprint p(d) = d * sensor_width / (focal_length * width_px). Its finest albedo feature is drawn
from [FEATURE_PX_MIN, FEATURE_PX_MAX] pixels at d, so a surface that spans the working range (about
4x in depth) keeps features between roughly 2 and 30 px wherever it sits; bump and displacement
scale with the same feature size. Blur is read from texture: a surface whose albedo is flat over a
patch carries no depth cue there, which is why no family here is a plain colour.

Families follow Infinigen's habit (procedural textures through colour ramps, with bump): wood,
marble, stone, brick, tiles, concrete, fabric, leather, bark, foliage, soil, grass, painted, metal,
plastic, paper; and "photo": an image texture box-projected in object space at view scale with a
random offset, rotation and hue jitter. Photo sources are given by the spec (never evaluation images;
the C++ side refuses folders that simulate::is_evaluation_only marks) and may be PNG/JPEG or GIMP .pat patterns, read here.
"""
import colorsys
import math
import os
import struct

import bpy

FEATURE_PX_MIN = 4.0
FEATURE_PX_MAX = 10.0


class Palette:
    """Colour draws with a seeded generator, kept away from black and white (8-bit headroom)."""

    def __init__(self, rng):
        self.r = rng

    def hsv(self, h, s, v):
        return colorsys.hsv_to_rgb(h % 1.0, max(0.0, min(1.0, s)), max(0.02, min(0.85, v)))

    def near(self, rgb, amount):
        """A neighbour colour whose value differs by amount x (0.7-1.3), darker or lighter: ramps
        built from neighbours always carry albedo contrast."""
        h, s, v = colorsys.rgb_to_hsv(*rgb)
        dv = amount * self.r.uniform(0.7, 1.3) * (1 if self.r.random() < 0.4 else -1)
        return self.hsv(h + self.r.uniform(-0.03, 0.03), s * self.r.uniform(1 - amount, 1 + amount), v * (1 + dv))


def _load_pat(path):
    """A GIMP pattern (.pat: big-endian header size, version, width, height, bytes per pixel,
    'GPAT', name, then 8-bit rows top to bottom) as a Blender image."""
    with open(path, "rb") as f:
        data = f.read()
    header, _version, w, h, bpp = struct.unpack(">5I", data[:20])
    if data[20:24] != b"GPAT" or bpp not in (1, 2, 3, 4) or w * h * bpp > len(data) - header:
        raise SystemExit("phasebench_scene.py: not a GIMP pattern: " + path)
    px = data[header:header + w * h * bpp]
    img = bpy.data.images.new(os.path.basename(path), w, h, alpha=False)
    out = [0.0] * (w * h * 4)
    for y in range(h):
        row = (h - 1 - y) * w  # Blender images start at the bottom row
        for x in range(w):
            i = (y * w + x) * bpp
            if bpp >= 3:
                r, g, b = px[i], px[i + 1], px[i + 2]
            else:
                r = g = b = px[i]
            o = (row + x) * 4
            out[o], out[o + 1], out[o + 2], out[o + 3] = r / 255.0, g / 255.0, b / 255.0, 1.0
    img.pixels = out
    img.colorspace_settings.name = "sRGB"
    return img


class Materials:
    def __init__(self, rng, pixel_m_per_m, photos):
        self.r = rng
        self.pal = Palette(rng)
        self.pixel_m_per_m = pixel_m_per_m  # pixel footprint per metre of planar depth
        self.photos = photos
        self._images = {}
        self._depth = 1.0  # reference depth of the material being built
        self.bump_scale = 1.0
        self.count = 0
        self.log = []  # (name, family, reference depth, feature size in px)

    # ------------------------------------------------------------ helpers
    def feature_m(self, depth_m):
        """The finest feature's size in metres for a surface at planar depth `depth_m`."""
        return self.r.uniform(FEATURE_PX_MIN, FEATURE_PX_MAX) * self.pixel_m_per_m * max(depth_m, 0.05)

    def _new(self, family):
        self.count += 1
        m = bpy.data.materials.new("%s_%d" % (family, self.count))
        m.use_nodes = True
        nt = m.node_tree
        bsdf = nt.nodes["Principled BSDF"]
        coord = nt.nodes.new("ShaderNodeTexCoord")
        return m, nt, bsdf, coord

    def _mapping(self, nt, coord, scale, stretch=(1.0, 1.0, 1.0), rotate=True):
        mp = nt.nodes.new("ShaderNodeMapping")
        mp.inputs["Scale"].default_value = (scale * stretch[0], scale * stretch[1], scale * stretch[2])
        mp.inputs["Location"].default_value = (self.r.uniform(-50, 50), self.r.uniform(-50, 50), self.r.uniform(-50, 50))
        if rotate:
            mp.inputs["Rotation"].default_value = (self.r.uniform(0, 6.28), self.r.uniform(0, 6.28), self.r.uniform(0, 6.28))
        nt.links.new(coord.outputs["Object"], mp.inputs["Vector"])
        return mp

    def _ramp(self, nt, fac, colours, positions=None):
        ramp = nt.nodes.new("ShaderNodeValToRGB")
        els = ramp.color_ramp.elements
        positions = positions or [k / (len(colours) - 1) for k in range(len(colours))]
        while len(els) < len(colours):
            els.new(0.5)
        for e, c, p in zip(els, colours, positions):
            e.position = p
            e.color = (*c, 1.0)
        nt.links.new(fac, ramp.inputs["Fac"])
        return ramp

    def _noise(self, nt, vec, scale=1.0, detail=6.0, rough=0.6, distortion=0.0):
        # Octaves stop at about a pixel: finer texture is removed by the optics anyway and, sampled
        # by a few rays per pixel, would only add render noise (texture aliasing) to the frame.
        if vec.node.bl_idname == "ShaderNodeMapping":
            finest = max(vec.node.inputs["Scale"].default_value) * scale  # cycles per metre, finest axis
            base_px = 1.0 / (finest * self.pixel_m_per_m * max(self._depth, 0.05))
            detail = min(detail, max(0.0, math.log2(max(base_px, 1.0))))
        n = nt.nodes.new("ShaderNodeTexNoise")
        n.inputs["Scale"].default_value = scale
        n.inputs["Detail"].default_value = detail
        n.inputs["Roughness"].default_value = rough
        n.inputs["Distortion"].default_value = distortion
        nt.links.new(vec, n.inputs["Vector"])
        return n

    def _bump(self, nt, bsdf, height, strength, distance_m):
        b = nt.nodes.new("ShaderNodeBump")
        b.inputs["Strength"].default_value = strength * self.bump_scale
        b.inputs["Distance"].default_value = distance_m
        nt.links.new(height, b.inputs["Height"])
        nt.links.new(b.outputs["Normal"], bsdf.inputs["Normal"])

    def _mix(self, nt, fac, a, b, blend="MIX"):
        m = nt.nodes.new("ShaderNodeMixRGB")
        m.blend_type = blend
        if isinstance(fac, float):
            m.inputs["Fac"].default_value = fac
        else:
            nt.links.new(fac, m.inputs["Fac"])
        for slot, v in ((1, a), (2, b)):
            if isinstance(v, tuple):
                m.inputs[slot].default_value = (*v, 1.0)
            else:
                nt.links.new(v, m.inputs[slot])
        return m

    def _grain(self, nt, coord, colour_out, f):
        """Multiplies a colour by a fine mottle of +-6 % at the feature size f: every family keeps
        albedo texture at the pixel scale even where its structure (planks, bricks) is coarse."""
        mp = self._mapping(nt, coord, 1.0 / f)
        n = self._noise(nt, mp.outputs["Vector"], 1.0, 8.0, 0.65)
        ramp = self._ramp(nt, n.outputs["Fac"], [(0.86, 0.86, 0.86), (1.1, 1.1, 1.1)], [0.38, 0.62])
        return self._mix(nt, 1.0, colour_out, ramp.outputs["Color"], "MULTIPLY"), n

    # ------------------------------------------------------------ families
    def make(self, family, depth_m, base=None, **kw):
        f = self.feature_m(depth_m)
        self._depth = depth_m
        fn = getattr(self, "_" + family)
        m = fn(f, base, **kw)
        self.log.append({"material": m.name, "family": family, "depth_m": round(depth_m, 4),
                         "feature_px": round(f / (self.pixel_m_per_m * max(depth_m, 0.05)), 2), "feature_m": f})
        return m

    def _surface(self, nt, bsdf, coord, colour_socket, f, rough, bump=None, metallic=0.0):
        """The common tail of a family: the pixel-scale mottle on its colour, the BSDF, and bump
        from `bump` = (height socket or "grain" for the mottle's own noise, strength, distance)."""
        col, grain = self._grain(nt, coord, colour_socket, f)
        self._finish(nt, bsdf, col.outputs["Color"], rough, metallic)
        if bump:
            self._bump(nt, bsdf, grain.outputs["Fac"] if isinstance(bump[0], str) else bump[0], bump[1], bump[2])

    def _finish(self, nt, bsdf, colour_socket, rough=(0.4, 0.8), metallic=0.0):
        nt.links.new(colour_socket, bsdf.inputs["Base Color"])
        bsdf.inputs["Roughness"].default_value = self.r.uniform(*rough)
        bsdf.inputs["Metallic"].default_value = metallic

    def _wood(self, f, base, **kw):
        m, nt, bsdf, coord = self._new("wood")
        c0 = base or self.pal.hsv(self.r.uniform(0.05, 0.11), self.r.uniform(0.4, 0.75), self.r.uniform(0.18, 0.6))
        ring = self.r.uniform(3.0, 8.0) * f  # growth rings a few features apart, grain along one axis
        mp = self._mapping(nt, coord, 1.0 / ring, stretch=(1.0, 1.0, self.r.uniform(0.05, 0.2)))
        w = nt.nodes.new("ShaderNodeTexWave")
        w.wave_type = "RINGS"
        w.inputs["Scale"].default_value = 1.0
        w.inputs["Distortion"].default_value = self.r.uniform(2, 8)
        w.inputs["Detail"].default_value = 4.0
        nt.links.new(mp.outputs["Vector"], w.inputs["Vector"])
        ramp = self._ramp(nt, w.outputs["Fac"], [self.pal.near(c0, 0.2), c0, self.pal.near(c0, 0.35)], [0.0, 0.5, 1.0])
        self._surface(nt, bsdf, coord, ramp.outputs["Color"], f, (0.3, 0.7), ("grain", 0.15, f * 0.3))
        return m

    def _marble(self, f, base, **kw):
        m, nt, bsdf, coord = self._new("marble")
        c0 = base or self.pal.hsv(self.r.uniform(0, 1), self.r.uniform(0.0, 0.15), self.r.uniform(0.55, 0.8))
        mp = self._mapping(nt, coord, 1.0 / (self.r.uniform(6, 15) * f))
        n = self._noise(nt, mp.outputs["Vector"], 1.0, 10.0, 0.62, distortion=self.r.uniform(1, 4))
        w = nt.nodes.new("ShaderNodeTexWave")
        w.inputs["Scale"].default_value = 1.0
        w.inputs["Distortion"].default_value = self.r.uniform(6, 14)
        w.inputs["Detail"].default_value = 8.0
        nt.links.new(mp.outputs["Vector"], w.inputs["Vector"])
        mix = self._mix(nt, 0.5, w.outputs["Color"], n.outputs["Color"])
        vein = self.pal.near(c0, 0.2)
        vein = (vein[0] * 0.45, vein[1] * 0.45, vein[2] * 0.45)
        ramp = self._ramp(nt, mix.outputs["Color"], [vein, self.pal.near(c0, 0.1), c0], [0.2, 0.45, 0.8])
        self._surface(nt, bsdf, coord, ramp.outputs["Color"], f, (0.1, 0.35), ("grain", 0.05, f * 0.1))
        return m

    def _stone(self, f, base, **kw):
        m, nt, bsdf, coord = self._new("stone")
        c0 = base or self.pal.hsv(self.r.uniform(0.02, 0.15), self.r.uniform(0.05, 0.35), self.r.uniform(0.2, 0.6))
        mp = self._mapping(nt, coord, 1.0 / (self.r.uniform(2, 5) * f))
        v = nt.nodes.new("ShaderNodeTexVoronoi")
        v.inputs["Scale"].default_value = 1.0
        v.inputs["Randomness"].default_value = 1.0
        nt.links.new(mp.outputs["Vector"], v.inputs["Vector"])
        n = self._noise(nt, mp.outputs["Vector"], 2.0, 10.0, 0.7)
        mix = self._mix(nt, 0.5, v.outputs["Color"], n.outputs["Color"])
        ramp = self._ramp(nt, mix.outputs["Color"], [self.pal.near(c0, 0.4), c0, self.pal.near(c0, 0.3)], [0.25, 0.5, 0.75])
        self._surface(nt, bsdf, coord, ramp.outputs["Color"], f, (0.5, 0.9), (v.outputs["Distance"], 0.4, f * 0.8))
        return m

    def _brick(self, f, base, tile=False, **kw):
        m, nt, bsdf, coord = self._new("tiles" if tile else "brick")
        c0 = base or (self.pal.hsv(self.r.uniform(0.0, 0.08), self.r.uniform(0.45, 0.75), self.r.uniform(0.25, 0.55)) if not tile
                      else self.pal.hsv(self.r.uniform(0, 1), self.r.uniform(0.05, 0.5), self.r.uniform(0.4, 0.8)))
        mortar = self.pal.hsv(self.r.uniform(0, 1), 0.05, self.r.uniform(0.45, 0.75))
        size = (self.r.uniform(0.1, 0.2), 0.0) if tile else (self.r.uniform(0.19, 0.24), 0.0)  # real sizes, metres
        mp = nt.nodes.new("ShaderNodeMapping")
        nt.links.new(coord.outputs["Object"], mp.inputs["Vector"])
        mp.inputs["Location"].default_value = (self.r.uniform(0, 1), self.r.uniform(0, 1), self.r.uniform(0, 1))
        b = nt.nodes.new("ShaderNodeTexBrick")
        b.offset = 0.0 if tile else 0.5
        b.inputs["Scale"].default_value = 1.0
        b.inputs["Brick Width"].default_value = size[0]
        b.inputs["Row Height"].default_value = size[0] if tile else size[0] * 0.33
        b.inputs["Mortar Size"].default_value = max(0.004, 2.5 * f / 6)
        b.inputs["Color1"].default_value = (*c0, 1.0)
        b.inputs["Color2"].default_value = (*self.pal.near(c0, 0.3), 1.0)
        b.inputs["Mortar"].default_value = (*mortar, 1.0)
        nt.links.new(mp.outputs["Vector"], b.inputs["Vector"])
        self._surface(nt, bsdf, coord, b.outputs["Color"], f, (0.2, 0.4) if tile else (0.6, 0.9), (b.outputs["Fac"], 0.5, f))
        return m

    def _tiles(self, f, base, **kw):
        return self._brick(f, base, tile=True)

    def _concrete(self, f, base, **kw):
        m, nt, bsdf, coord = self._new("concrete")
        c0 = base or self.pal.hsv(self.r.uniform(0.05, 0.15), self.r.uniform(0.0, 0.12), self.r.uniform(0.3, 0.65))
        mp = self._mapping(nt, coord, 1.0 / (2.0 * f))
        n = self._noise(nt, mp.outputs["Vector"], 1.0, 14.0, 0.75)
        ramp = self._ramp(nt, n.outputs["Fac"], [self.pal.near(c0, 0.35), c0, self.pal.near(c0, 0.25)], [0.3, 0.5, 0.7])
        self._surface(nt, bsdf, coord, ramp.outputs["Color"], f, (0.6, 0.95), (n.outputs["Fac"], 0.3, f * 0.5))
        return m

    def _fabric(self, f, base, **kw):
        m, nt, bsdf, coord = self._new("fabric")
        c0 = base or self.pal.hsv(self.r.uniform(0, 1), self.r.uniform(0.2, 0.8), self.r.uniform(0.15, 0.7))
        thread = self.r.uniform(0.6, 1.2) * f
        waves = []
        for axis in ("X", "Y"):
            mp = self._mapping(nt, coord, 1.0 / thread, rotate=False)
            w = nt.nodes.new("ShaderNodeTexWave")
            w.bands_direction = axis
            w.inputs["Scale"].default_value = 1.0
            w.inputs["Distortion"].default_value = 0.5
            nt.links.new(mp.outputs["Vector"], w.inputs["Vector"])
            waves.append(w)
        weave = self._mix(nt, 0.5, waves[0].outputs["Color"], waves[1].outputs["Color"], "MULTIPLY")
        pattern = self._mapping(nt, coord, 1.0 / (self.r.uniform(8, 20) * f))
        checks = nt.nodes.new("ShaderNodeTexChecker")
        checks.inputs["Scale"].default_value = 1.0
        checks.inputs["Color1"].default_value = (*c0, 1.0)
        checks.inputs["Color2"].default_value = (*self.pal.near(c0, 0.5), 1.0)
        nt.links.new(pattern.outputs["Vector"], checks.inputs["Vector"])
        col = self._mix(nt, self.r.uniform(0.3, 0.6), checks.outputs["Color"], weave.outputs["Color"], "MULTIPLY")
        self._finish(nt, bsdf, col.outputs["Color"], (0.7, 1.0))
        bsdf.inputs["Sheen"].default_value = 0.5
        self._bump(nt, bsdf, weave.outputs["Color"], 0.3, thread * 0.3)
        return m

    def _leather(self, f, base, **kw):
        m, nt, bsdf, coord = self._new("leather")
        c0 = base or self.pal.hsv(self.r.uniform(0.0, 0.1), self.r.uniform(0.3, 0.8), self.r.uniform(0.08, 0.4))
        mp = self._mapping(nt, coord, 1.0 / f)
        v = nt.nodes.new("ShaderNodeTexVoronoi")
        v.feature = "DISTANCE_TO_EDGE"
        v.inputs["Scale"].default_value = 1.0
        nt.links.new(mp.outputs["Vector"], v.inputs["Vector"])
        big = self._noise(nt, self._mapping(nt, coord, 1.0 / (10 * f)).outputs["Vector"], 1.0, 4.0, 0.5)
        ramp = self._ramp(nt, v.outputs["Distance"], [self.pal.near(c0, 0.4), c0], [0.0, 0.15])
        col = self._mix(nt, 0.4, ramp.outputs["Color"], big.outputs["Color"], "OVERLAY")
        self._finish(nt, bsdf, col.outputs["Color"], (0.3, 0.6))
        self._bump(nt, bsdf, v.outputs["Distance"], 0.4, f * 0.3)
        return m

    def _bark(self, f, base, **kw):
        m, nt, bsdf, coord = self._new("bark")
        c0 = base or self.pal.hsv(self.r.uniform(0.05, 0.1), self.r.uniform(0.2, 0.5), self.r.uniform(0.1, 0.3))
        mp = self._mapping(nt, coord, 1.0 / (2 * f), stretch=(1.0, 1.0, 0.2), rotate=False)
        n = self._noise(nt, mp.outputs["Vector"], 1.0, 10.0, 0.7, distortion=1.5)
        v = nt.nodes.new("ShaderNodeTexVoronoi")
        v.feature = "DISTANCE_TO_EDGE"
        v.inputs["Scale"].default_value = 0.5
        nt.links.new(mp.outputs["Vector"], v.inputs["Vector"])
        mix = self._mix(nt, 0.5, n.outputs["Color"], v.outputs["Distance"], "MULTIPLY")
        ramp = self._ramp(nt, mix.outputs["Color"], [self.pal.near(c0, 0.5), c0, self.pal.near(c0, 0.3)], [0.0, 0.15, 0.4])
        self._finish(nt, bsdf, ramp.outputs["Color"], (0.7, 1.0))
        self._bump(nt, bsdf, mix.outputs["Color"], 0.8, 2 * f)
        return m

    def _foliage(self, f, base, **kw):
        m, nt, bsdf, coord = self._new("foliage")
        c0 = base or self.pal.hsv(self.r.uniform(0.2, 0.38), self.r.uniform(0.4, 0.8), self.r.uniform(0.12, 0.45))
        mp = self._mapping(nt, coord, 1.0 / (self.r.uniform(1.5, 3) * f))
        v = nt.nodes.new("ShaderNodeTexVoronoi")
        v.inputs["Scale"].default_value = 1.0
        nt.links.new(mp.outputs["Vector"], v.inputs["Vector"])
        ramp = self._ramp(nt, v.outputs["Color"], [self.pal.near(c0, 0.5), c0, self.pal.near(c0, 0.4)], [0.0, 0.5, 1.0])
        self._surface(nt, bsdf, coord, ramp.outputs["Color"], f, (0.4, 0.7), (v.outputs["Distance"], 0.5, f))
        return m

    def _soil(self, f, base, grass=False, gravel=False, **kw):
        m, nt, bsdf, coord = self._new("grass" if grass else "gravel" if gravel else "soil")
        c0 = base or (self.pal.hsv(self.r.uniform(0.2, 0.33), self.r.uniform(0.45, 0.8), self.r.uniform(0.12, 0.4)) if grass
                      else self.pal.hsv(self.r.uniform(0.04, 0.12), self.r.uniform(0.1, 0.5), self.r.uniform(0.12, 0.45)))
        mp = self._mapping(nt, coord, 1.0 / ((self.r.uniform(1.5, 3) if gravel else 1.0) * f))
        v = nt.nodes.new("ShaderNodeTexVoronoi")
        v.inputs["Scale"].default_value = 1.0
        nt.links.new(mp.outputs["Vector"], v.inputs["Vector"])
        n = self._noise(nt, self._mapping(nt, coord, 1.0 / (12 * f)).outputs["Vector"], 1.0, 8.0, 0.6)
        mix = self._mix(nt, 0.5, v.outputs["Color"], n.outputs["Fac"])
        ramp = self._ramp(nt, mix.outputs["Color"], [self.pal.near(c0, 0.6), c0, self.pal.near(c0, 0.5)], [0.2, 0.5, 0.8])
        self._surface(nt, bsdf, coord, ramp.outputs["Color"], f, (0.7, 1.0), (v.outputs["Distance"], 0.6, 1.5 * f))
        return m

    def _grass(self, f, base, **kw):
        return self._soil(f, base, grass=True)

    def _gravel(self, f, base, **kw):
        return self._soil(f, base, gravel=True)

    def _painted(self, f, base, worn=None, **kw):
        m, nt, bsdf, coord = self._new("painted")
        c0 = base or self.pal.hsv(self.r.uniform(0, 1), self.r.uniform(0.05, 0.5), self.r.uniform(0.35, 0.8))
        mp = self._mapping(nt, coord, 1.0 / (1.5 * f))
        stipple = self._noise(nt, mp.outputs["Vector"], 1.0, 6.0, 0.7)  # roller stipple
        ramp = self._ramp(nt, stipple.outputs["Fac"], [self.pal.near(c0, 0.12), c0, self.pal.near(c0, 0.08)], [0.3, 0.5, 0.7])
        col = ramp.outputs["Color"]
        if worn if worn is not None else self.r.random() < 0.5:  # wear exposes what is under the paint
            under = self.pal.hsv(self.r.uniform(0, 1), self.r.uniform(0.1, 0.5), self.r.uniform(0.2, 0.6))
            wear = self._noise(nt, self._mapping(nt, coord, 1.0 / (15 * f)).outputs["Vector"], 1.0, 10.0, 0.7)
            mask = self._ramp(nt, wear.outputs["Fac"], [(0, 0, 0), (1, 1, 1)], [0.58, 0.64])
            col = self._mix(nt, mask.outputs["Color"], col, under).outputs["Color"]
        self._surface(nt, bsdf, coord, col, f, (0.3, 0.8), (stipple.outputs["Fac"], 0.15, f * 0.2))
        return m

    def _metal(self, f, base, **kw):
        m, nt, bsdf, coord = self._new("metal")
        c0 = base or self.pal.hsv(self.r.uniform(0.05, 0.15), self.r.uniform(0.0, 0.4), self.r.uniform(0.45, 0.8))
        mp = self._mapping(nt, coord, 1.0 / f, stretch=(1.0, 0.05, 1.0))  # brushed along one axis
        n = self._noise(nt, mp.outputs["Vector"], 1.0, 8.0, 0.7)
        smudge = self._noise(nt, self._mapping(nt, coord, 1.0 / (8 * f)).outputs["Vector"], 1.0, 6.0, 0.6)
        mix = self._mix(nt, 0.5, n.outputs["Fac"], smudge.outputs["Fac"])
        ramp = self._ramp(nt, mix.outputs["Color"], [self.pal.near(c0, 0.25), c0, self.pal.near(c0, 0.1)], [0.3, 0.5, 0.7])
        self._surface(nt, bsdf, coord, ramp.outputs["Color"], f, (0.3, 0.55), metallic=1.0)
        return m

    def _plastic(self, f, base, **kw):
        m, nt, bsdf, coord = self._new("plastic")
        c0 = base or self.pal.hsv(self.r.uniform(0, 1), self.r.uniform(0.4, 0.9), self.r.uniform(0.2, 0.8))
        mp = self._mapping(nt, coord, 1.0 / f)
        n = self._noise(nt, mp.outputs["Vector"], 1.0, 6.0, 0.6)
        spots = self._noise(nt, self._mapping(nt, coord, 1.0 / (6 * f)).outputs["Vector"], 1.0, 3.0, 0.5)
        mix = self._mix(nt, 0.5, n.outputs["Fac"], spots.outputs["Fac"])
        ramp = self._ramp(nt, mix.outputs["Color"], [self.pal.near(c0, 0.15), c0, self.pal.near(c0, 0.1)], [0.3, 0.5, 0.7])
        self._surface(nt, bsdf, coord, ramp.outputs["Color"], f, (0.25, 0.6), (n.outputs["Fac"], 0.05, f * 0.1))
        return m

    def _paper(self, f, base, **kw):
        m, nt, bsdf, coord = self._new("paper")
        c0 = base or self.pal.hsv(self.r.uniform(0.08, 0.15), self.r.uniform(0.02, 0.2), self.r.uniform(0.6, 0.82))
        mp = self._mapping(nt, coord, 1.0 / f)
        n = self._noise(nt, mp.outputs["Vector"], 1.0, 10.0, 0.75)
        # Printed lines (book pages, labels): bands a few features apart.
        lines = nt.nodes.new("ShaderNodeTexWave")
        lines.inputs["Scale"].default_value = 1.0 / (self.r.uniform(2, 4) * f)
        lines.inputs["Distortion"].default_value = 0.0
        nt.links.new(coord.outputs["Object"], lines.inputs["Vector"])
        ramp = self._ramp(nt, n.outputs["Fac"], [self.pal.near(c0, 0.2), c0], [0.3, 0.7])
        ink = self._ramp(nt, lines.outputs["Fac"], [(0.35, 0.35, 0.35), (1, 1, 1)], [0.1, 0.4])
        col = self._mix(nt, self.r.uniform(0.0, 0.6), ramp.outputs["Color"], ink.outputs["Color"], "MULTIPLY")
        self._surface(nt, bsdf, coord, col.outputs["Color"], f, (0.7, 0.95))
        return m

    def _photo(self, f, base, **kw):
        """A photograph or pattern box-projected in object space: one texel spans 0.6-2 px at the
        reference depth (the scale rule in texels), with random offset, rotation and hue jitter."""
        if not self.photos:
            return self._painted(f, base)
        m, nt, bsdf, coord = self._new("photo")
        path = self.r.choice(self.photos)
        if path not in self._images:
            self._images[path] = _load_pat(path) if path.endswith(".pat") else bpy.data.images.load(path)
        img = self._images[path]
        texel_m = f / self.r.uniform(FEATURE_PX_MIN, FEATURE_PX_MAX) * self.r.uniform(0.6, 2.0)
        mp = self._mapping(nt, coord, 1.0 / (texel_m * max(img.size[0], 1)))
        tex = nt.nodes.new("ShaderNodeTexImage")
        tex.image = img
        tex.projection = "BOX"
        tex.projection_blend = 0.2
        tex.extension = "REPEAT"
        tex.interpolation = "Cubic"
        nt.links.new(mp.outputs["Vector"], tex.inputs["Vector"])
        hsv = nt.nodes.new("ShaderNodeHueSaturation")
        hsv.inputs["Hue"].default_value = 0.5 + self.r.uniform(-0.08, 0.08)
        hsv.inputs["Saturation"].default_value = self.r.uniform(0.7, 1.0)  # above 1 can push a channel below 0
        hsv.inputs["Value"].default_value = self.r.uniform(0.6, 1.0)
        nt.links.new(tex.outputs["Color"], hsv.inputs["Color"])
        self._finish(nt, bsdf, hsv.outputs["Color"], (0.4, 0.9))
        self._bump(nt, bsdf, tex.outputs["Color"], 0.1, texel_m)
        self.log.append({"photo": os.path.basename(path)})
        return m

    def emission(self, rgb, strength):
        m = bpy.data.materials.new("emission")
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

    def checker(self, scale_per_m):
        """Test material: a plain checker of the given frequency (the analytic depth tests)."""
        m = bpy.data.materials.new("checker")
        m.use_nodes = True
        nt = m.node_tree
        c = nt.nodes.new("ShaderNodeTexChecker")
        c.inputs["Scale"].default_value = scale_per_m
        coord = nt.nodes.new("ShaderNodeTexCoord")
        nt.links.new(coord.outputs["Object"], c.inputs["Vector"])
        nt.links.new(c.outputs["Color"], nt.nodes["Principled BSDF"].inputs["Base Color"])
        return m


OBJECT_FAMILIES = ["wood", "marble", "stone", "fabric", "leather", "painted", "metal", "plastic", "paper", "photo", "concrete", "tiles"]
