"""Places for the phasebench scenes (run inside Blender 3.4): furnished indoor corners and outdoor
ground, built from Blender's own primitives and modifiers, at real-world sizes in metres.

Layout rule, the same for every camera: the camera looks down at a supporting surface (table top or
ground) at a pitch chosen so that the bottom of the view meets the surface at the near end of the
working range and the view spans about `span` times that in depth; a backdrop (wall, bookcase, fence,
façade, hedge) closes the view near the far end. Props rest on their support: each is dropped by a
ray cast onto the support's evaluated mesh (displaced ground included) and keeps a disc of its own
on that support, so nothing floats and nothing interpenetrates.
"""
import math

import bpy
from mathutils import Vector

from pb_materials import OBJECT_FAMILIES


class Builder:
    def __init__(self, rng, mats, cam, spec, tan_half_h, tan_half_v, info):
        self.r = rng
        self.m = mats
        self.cam = cam
        self.spec = spec
        self.tx = tan_half_h
        self.tz = tan_half_v
        self.info = info
        self.n = 0
        self.scale = 1.0
        self.rested = []  # (support, x, y, part names) of every prop dropped onto a support

    def rest_gaps(self):
        """After the whole scene is built: for every prop, its lowest point minus the support's
        surface under its drop point (a fresh ray cast): about -0.5 mm when it rests, more when
        something moved it off its support."""
        c = self.cam.location
        gaps = []
        for support, x, y, names in self.rested:
            x, y = c.x + self.scale * (x - c.x), c.y + self.scale * (y - c.y)  # the drop point after apply_scale
            parts = [bpy.data.objects[n] for n in names if n in bpy.data.objects]
            z = self.surface_z(support, x, y) if parts else None
            if z is not None:
                gaps.append(min(self.lowest_z(p) for p in parts) - z)
        return gaps

    # ------------------------------------------------------------ camera geometry
    def place_camera(self, near, tilt_deg, support_z):
        """Height over the support plane z = support_z and a pitch of half the vertical view plus
        `tilt_deg`, so that the lowest ray meets the support at planar depth `near` and the upper
        part of the frame looks over it at the backdrop."""
        v = math.atan(self.tz)
        pitch = min(v + math.radians(max(tilt_deg, 0.5)), math.radians(35))
        h = near * math.sin(pitch + v) / math.cos(v)
        self.pitch = pitch
        self.cam.location = (0.0, 0.0, support_z + h)
        self.cam.rotation_euler = (math.radians(90.0) - pitch, 0.0, 0.0)
        self.forward = Vector((0.0, math.cos(pitch), -math.sin(pitch)))
        self.info["camera"] = {"pitch_deg": math.degrees(pitch), "height_m": support_z + h, "height_over_support_m": h}
        return h

    def scaled_camera(self, near, camera_height_m, tilt_deg, support_z):
        """The "dataset" view: the place is built at real size with the camera at a person's
        height over the support, then the whole world is scaled about the camera (apply_scale) so
        that the lowest ray meets the support at planar depth `near`. The image is unchanged by
        the scaling (a dollhouse photographed from the same point looks the same); only the depths
        shrink into the coded camera's working range, as TAUAgent's movie scenes were. Returns the
        scale; the layout then works in real metres (near / scale ... far / scale)."""
        v = math.atan(self.tz)
        pitch = min(v + math.radians(max(tilt_deg, 0.5)), math.radians(35))
        near_real = camera_height_m * math.cos(v) / math.sin(pitch + v)
        self.scale = near / near_real
        self.place_camera(near_real, tilt_deg, support_z)
        self.info["camera"]["scene_scale"] = self.scale
        return self.scale

    def apply_scale(self, lights):
        """Scales every object but the camera about the camera by self.scale; area lamps keep the
        irradiance they give at the scaled distances (energy x scale^2)."""
        if self.scale == 1.0:
            return
        bpy.context.view_layer.update()
        pivot = bpy.data.objects.new("scene_scale", None)
        bpy.context.scene.collection.objects.link(pivot)
        pivot.location = self.cam.location
        bpy.context.view_layer.update()
        inv = pivot.matrix_world.inverted()
        for o in list(bpy.context.scene.objects):
            if o is self.cam or o is pivot or o.parent is not None:
                continue
            o.parent = pivot
            o.matrix_parent_inverse = inv
        pivot.scale = (self.scale, self.scale, self.scale)
        for o in lights:
            if o.data.type != "SUN":
                o.data.energy *= self.scale ** 2
        for rec in self.info["objects"]:
            rec["depth_m"] = round(rec["depth_m"] * self.scale, 3)
        bpy.context.view_layer.update()

    def depth(self, p):
        return max((Vector(p) - self.cam.location).dot(self.forward), 0.05)

    def ground_y(self, planar_depth, z):
        """The y at which a point of height z lies at the given planar depth (x = 0)."""
        c = self.cam.location
        return (planar_depth + (z - c.z) * self.forward.z) / self.forward.y

    def half_width(self, y, z=0.0):
        return self.tx * self.depth((0, y, z))

    # ------------------------------------------------------------ primitives
    def _name(self, kind):
        self.n += 1
        return "%s_%03d" % (kind, self.n)

    def finish(self, o, mat, kind, smooth=False):
        o.name = self._name(kind)
        if mat is not None:
            o.data.materials.clear()
            o.data.materials.append(mat)
        if smooth:
            for p in o.data.polygons:
                p.use_smooth = True
        self.info["objects"].append({"kind": kind, "depth_m": round(self.depth(o.location), 3)})
        return o

    def mat(self, family, at, base=None, **kw):
        return self.m.make(family, self.depth(at), base, **kw)

    def cube(self, kind, centre, size, family=None, rot_z=0.0, bevel=0.0, mat=None):
        bpy.ops.mesh.primitive_cube_add(size=1.0, location=centre, rotation=(0, 0, rot_z))
        o = bpy.context.active_object
        o.scale = size
        bpy.ops.object.transform_apply(location=False, rotation=False, scale=True)
        if bevel > 0:
            b = o.modifiers.new("bevel", "BEVEL")
            b.width = bevel
            b.segments = 2
        return self.finish(o, mat or (self.mat(family, centre) if family else None), kind)

    def cylinder(self, kind, centre, radius, height, family=None, rot=(0, 0, 0), verts=32, mat=None, r2=None):
        if r2 is None:
            bpy.ops.mesh.primitive_cylinder_add(vertices=verts, radius=radius, depth=height, location=centre, rotation=rot)
        else:
            bpy.ops.mesh.primitive_cone_add(vertices=verts, radius1=radius, radius2=r2, depth=height, location=centre, rotation=rot)
        o = bpy.context.active_object
        return self.finish(o, mat or (self.mat(family, centre) if family else None), kind, smooth=True)

    def lathe(self, kind, profile, centre, family, steps=40, base=None):
        """A solid of revolution about z from (radius, height) points, closed at the axis: cups,
        bottles, bowls, vases, pots, lamp parts."""
        me = bpy.data.meshes.new(kind)
        verts = [(r, 0.0, z) for r, z in profile]
        me.from_pydata(verts, [(i, i + 1) for i in range(len(verts) - 1)], [])
        o = bpy.data.objects.new(kind, me)
        bpy.context.scene.collection.objects.link(o)
        o.location = centre
        s = o.modifiers.new("screw", "SCREW")
        s.steps = steps
        s.render_steps = steps
        s.use_merge_vertices = True
        s.use_normal_calculate = True
        for p in me.polygons:
            p.use_smooth = True
        bpy.context.view_layer.objects.active = o
        return self.finish(o, self.mat(family, centre, base), kind, smooth=True)

    def blob(self, kind, centre, radius, stretch_yz, relief, family, at):
        """A displaced, squashed ico-sphere (rocks, shrubs): `relief` = (strength, noise scale) as
        fractions of the radius, texture kind, subdivision levels; the material is built for `at`."""
        bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3, radius=radius, location=centre)
        o = bpy.context.active_object
        o.scale = (1.0, stretch_yz[0], stretch_yz[1])
        bpy.ops.object.transform_apply(location=False, rotation=False, scale=True)
        self.displaced(o, radius * relief[0], radius * relief[1], relief[2], subdivide=relief[3])
        return self.finish(o, self.mat(family, at), kind, smooth=True)

    def displaced(self, o, strength, scale, kind="CLOUDS", subdivide=2, coords="LOCAL"):
        """Displacement in the object's own coordinates (LOCAL) so that dropping it onto its support
        afterwards does not change its shape; the ground, which never moves, may use GLOBAL."""
        if subdivide:
            sub = o.modifiers.new("subdivide", "SUBSURF")
            sub.levels = subdivide
            sub.render_levels = subdivide
        t = bpy.data.textures.new(o.name + "_d", kind)
        t.noise_scale = scale
        d = o.modifiers.new("displace", "DISPLACE")
        d.texture = t
        d.texture_coords = coords
        d.strength = strength
        d.mid_level = 0.5
        return o

    # ------------------------------------------------------------ resting on supports
    def lowest_z(self, o):
        """The lowest world z of `o` as rendered (modifiers applied)."""
        bpy.context.view_layer.update()
        ev = o.evaluated_get(bpy.context.evaluated_depsgraph_get())
        return min((ev.matrix_world @ Vector(c)).z for c in ev.bound_box)

    def surface_z(self, support, x, y):
        """Height of `support`'s evaluated surface (displacement included) under (x, y), by a ray
        cast straight down; None where the ray misses it."""
        bpy.context.view_layer.update()
        dg = bpy.context.evaluated_depsgraph_get()
        inv = support.matrix_world.inverted()
        hit, loc, _n, _i = support.evaluated_get(dg).ray_cast(inv @ Vector((x, y, 50.0)),
                                                               (inv.to_3x3() @ Vector((0, 0, -1))).normalized(), depsgraph=dg)
        return (support.matrix_world @ loc).z if hit else None

    # ------------------------------------------------------------ props (real sizes, metres)
    def prop(self, kind, x, y, z):
        R = self.r
        at = (x, y, z)
        parts = []
        if kind == "book":
            w, d, h = R.uniform(0.13, 0.24), R.uniform(0.17, 0.3), R.uniform(0.015, 0.06)
            parts.append(self.cube("book", at, (w, d, h), R.choice(["paper", "leather", "fabric", "photo", "painted"]),
                                   R.uniform(0, 6.3), bevel=0.002))
        elif kind == "book_stack":
            zz, rot = z, R.uniform(0, 6.3)
            for k in range(R.randint(2, 5)):
                w, d, h = R.uniform(0.13, 0.24), R.uniform(0.17, 0.3), R.uniform(0.015, 0.05)
                parts.append(self.cube("book", (x, y, zz + h / 2), (w, d, h), R.choice(["paper", "leather", "fabric", "photo"]),
                                       rot + R.uniform(-0.3, 0.3), bevel=0.002))
                zz += h
            return parts
        elif kind == "mug":
            r, h, t = R.uniform(0.035, 0.045), R.uniform(0.08, 0.11), 0.004
            parts.append(self.lathe("mug", [(0, 0), (r, 0), (r, h), (r - t, h), (r - t, t), (0, t)], at,
                                    R.choice(["plastic", "painted", "marble", "photo"])))
        elif kind == "bottle":
            r, h = R.uniform(0.03, 0.045), R.uniform(0.18, 0.32)
            rn = r * R.uniform(0.3, 0.45)
            parts.append(self.lathe("bottle", [(0, 0), (r, 0), (r, h * 0.62), (rn, h * 0.82), (rn, h), (0, h)], at,
                                    R.choice(["plastic", "metal", "painted", "photo"])))
        elif kind in ("bowl", "pot"):
            r, h = (R.uniform(0.07, 0.13), R.uniform(0.05, 0.08)) if kind == "bowl" else (R.uniform(0.06, 0.16), R.uniform(0.1, 0.25))
            pts = [(0, 0), (r * 0.55, 0)] + [(r * (0.55 + 0.45 * math.sin(a * math.pi / 2)), h * a) for a in (0.25, 0.5, 0.75, 1.0)]
            pts += [(r * 0.92, h), (r * 0.5, h * 0.15), (0, h * 0.15)]
            parts.append(self.lathe(kind, pts, at, R.choice(["marble", "painted", "concrete", "stone", "plastic"])))
            if kind == "pot" or R.random() < 0.5:
                parts += self.plant(x, y, z + h * 0.85, R.uniform(0.6, 1.4) * r * 2.5)
            elif kind == "bowl":
                for k in range(R.randint(2, 5)):  # fruit
                    a = R.uniform(0, 6.3)
                    bpy.ops.mesh.primitive_uv_sphere_add(radius=R.uniform(0.025, 0.04),
                                                         location=(x + 0.4 * r * math.cos(a), y + 0.4 * r * math.sin(a), z + h * 0.6))
                    parts.append(self.finish(bpy.context.active_object, self.mat("plastic", at), "fruit", smooth=True))
        elif kind == "vase":
            r, h = R.uniform(0.04, 0.08), R.uniform(0.15, 0.35)
            parts.append(self.lathe("vase", [(0, 0), (r * 0.7, 0), (r, h * 0.3), (r * 0.45, h * 0.8), (r * 0.6, h), (0, h)], at,
                                    R.choice(["marble", "painted", "photo", "stone"])))
        elif kind == "box":
            w, d, h = R.uniform(0.06, 0.3), R.uniform(0.06, 0.25), R.uniform(0.04, 0.2)
            parts.append(self.cube("box", (x, y, z + h / 2), (w, d, h), R.choice(OBJECT_FAMILIES), R.uniform(0, 6.3), bevel=0.003))
        elif kind == "lamp":
            hb, hs = R.uniform(0.25, 0.45), R.uniform(0.1, 0.18)
            parts.append(self.lathe("lamp_base", [(0, 0), (0.07, 0), (0.06, 0.02), (0.012, 0.03), (0.012, hb), (0, hb)], at,
                                    R.choice(["metal", "marble", "painted"])))
            parts.append(self.lathe("lamp_shade", [(0.0, hb + hs), (0.05, hb + hs), (0.11, hb), (0.105, hb), (0.0, hb + hs - 0.005)],
                                    at, R.choice(["fabric", "paper"])))
        elif kind == "keyboard":
            w, d = R.uniform(0.35, 0.45), R.uniform(0.12, 0.15)
            rot = R.uniform(-0.4, 0.4)
            parts.append(self.cube("keyboard", (x, y, z + 0.01), (w, d, 0.02), "plastic", rot, bevel=0.003))
            key = self.cube("keys", (0, 0, 0), (0.016, 0.016, 0.008), "plastic", 0.0, bevel=0.001)
            for axis, count, step in ((0, int(w / 0.019) - 1, 0.019), (1, int(d / 0.019) - 1, 0.019)):
                a = key.modifiers.new("array%d" % axis, "ARRAY")
                a.count = count
                a.use_relative_offset = False
                a.use_constant_offset = True
                a.constant_offset_displace = (step, 0, 0) if axis == 0 else (0, step, 0)
            key.rotation_euler = (0, 0, rot)
            ox, oy = -(w / 2 - 0.018), -(d / 2 - 0.018)
            key.location = (x + ox * math.cos(rot) - oy * math.sin(rot), y + ox * math.sin(rot) + oy * math.cos(rot), z + 0.024)
            parts.append(key)
        elif kind == "cloth":
            bpy.ops.mesh.primitive_grid_add(x_subdivisions=48, y_subdivisions=48, size=1.0, location=(x, y, z + 0.004),
                                            rotation=(0, 0, R.uniform(0, 6.3)))
            o = bpy.context.active_object
            o.scale = (R.uniform(0.25, 0.5), R.uniform(0.2, 0.4), 1.0)
            bpy.ops.object.transform_apply(location=False, rotation=False, scale=True)
            self.displaced(o, R.uniform(0.004, 0.01), R.uniform(0.03, 0.08), subdivide=0)
            sol = o.modifiers.new("solidify", "SOLIDIFY")
            sol.thickness = 0.002
            parts.append(self.finish(o, self.mat("fabric", at), "cloth", smooth=True))
        elif kind == "toy":
            c = R.choice(["monkey", "torus", "ico"])
            s = R.uniform(0.03, 0.07)
            if c == "monkey":
                bpy.ops.mesh.primitive_monkey_add(size=2 * s, location=(x, y, z + s), rotation=(0, 0, R.uniform(-1, 1) + math.pi))
            elif c == "torus":
                bpy.ops.mesh.primitive_torus_add(major_radius=s, minor_radius=s * 0.35, location=(x, y, z + s * 0.35))
            else:
                bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2, radius=s, location=(x, y, z + s))
            o = bpy.context.active_object
            o.modifiers.new("sub", "SUBSURF").levels = 1
            parts.append(self.finish(o, self.mat(R.choice(["plastic", "painted", "fabric"]), at), "toy", smooth=True))
        elif kind == "rock":
            s = R.uniform(0.04, 0.35)
            parts.append(self.blob("rock", at, s, (R.uniform(0.6, 1.3), R.uniform(0.35, 0.8)), (0.35, 0.6, "VORONOI", 1), "stone", at))
        elif kind == "shrub":
            s = R.uniform(0.15, 0.5)
            parts.append(self.blob("shrub", (x, y, z + s * 0.6), s, (R.uniform(0.7, 1.2), R.uniform(0.6, 1.1)), (0.5, 0.15, "CLOUDS", 2),
                                   "foliage", at))
        elif kind == "tuft":
            blade = self.mat("foliage", at)
            for k in range(R.randint(8, 20)):
                h = R.uniform(0.08, 0.3)
                a, rr = R.uniform(0, 6.3), R.uniform(0, 0.03)
                parts.append(self.cylinder("blade", (x + rr * math.cos(a), y + rr * math.sin(a), z + h / 2), 0.004, h, None,
                                           rot=(R.uniform(-0.4, 0.4), R.uniform(-0.4, 0.4), 0), verts=6, mat=blade, r2=0.0))
        elif kind == "log":
            r, l = R.uniform(0.04, 0.1), R.uniform(0.3, 0.8)
            parts.append(self.cylinder("log", (x, y, z + r), r, l, "bark", rot=(0, math.pi / 2, R.uniform(0, 6.3))))
        elif kind == "plant":
            parts += self.plant(x, y, z, R.uniform(0.1, 0.3))
        elif kind in ("chair", "stool"):
            seat_h, w = R.uniform(0.42, 0.48) if kind == "chair" else R.uniform(0.5, 0.7), R.uniform(0.38, 0.48)
            rot = R.uniform(0, 6.3)
            fam = R.choice(["wood", "painted", "metal", "plastic"])
            m = self.mat(fam, at)
            ca, sa = math.cos(rot), math.sin(rot)
            def put(dx, dy, zc, size):  # a part at an offset in the chair's own frame
                parts.append(self.cube(kind, (x + dx * ca - dy * sa, y + dx * sa + dy * ca, z + zc), size, rot_z=rot, mat=m, bevel=0.004))
            for dx in (-w / 2 + 0.025, w / 2 - 0.025):
                for dy in (-w / 2 + 0.025, w / 2 - 0.025):
                    put(dx, dy, (seat_h - 0.03) / 2, (0.035, 0.035, seat_h - 0.03))
            put(0, 0, seat_h - 0.015, (w, w, 0.03))
            if kind == "chair":
                put(0, w / 2 - 0.015, seat_h + 0.22, (w, 0.025, 0.4))
                seat = self.mat("fabric", at)
                parts.append(self.cube("cushion", (x, y, z + seat_h + 0.015), (w * 0.9, w * 0.9, 0.03), rot_z=rot, mat=seat, bevel=0.01))
        return parts

    def plant(self, x, y, z, size):
        """Leaves: flattened, bent ellipsoids fanned around a stem point."""
        R = self.r
        leaf_mat = self.mat("foliage", (x, y, z))
        out = []
        for k in range(R.randint(6, 14)):
            a = k * 2.4 + R.uniform(-0.3, 0.3)  # golden-angle phyllotaxis
            tilt = R.uniform(0.3, 1.1)
            length = size * R.uniform(0.4, 0.8)
            c = (x + 0.5 * length * math.sin(tilt) * math.cos(a), y + 0.5 * length * math.sin(tilt) * math.sin(a),
                 z + 0.5 * length * math.cos(tilt))
            bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8, radius=1.0, location=c)
            o = bpy.context.active_object
            o.scale = (length * 0.5, length * R.uniform(0.1, 0.2), 0.003)
            o.rotation_mode = "ZYX"  # tilt the leaf's long axis (x) up from the horizontal, then turn it about z
            o.rotation_euler = (0.0, tilt - math.pi / 2, a)
            out.append(self.finish(o, leaf_mat, "leaf", smooth=True))
        return out


class Spots:
    """Discs already taken on one support: placement never overlaps them (no interpenetration)."""

    def __init__(self):
        self.discs = []

    def free(self, x, y, r):
        return all((x - a) ** 2 + (y - b) ** 2 >= (r + c) ** 2 for a, b, c in self.discs)

    def take(self, x, y, r):
        self.discs.append((x, y, r))


PROP_RADIUS = {"book": 0.17, "book_stack": 0.17, "mug": 0.06, "bottle": 0.05, "bowl": 0.13, "pot": 0.16, "vase": 0.08,
               "box": 0.17, "lamp": 0.12, "keyboard": 0.24, "cloth": 0.28, "toy": 0.07, "plant": 0.15, "rock": 0.15,
               "shrub": 0.45, "tuft": 0.06, "log": 0.35, "chair": 0.35, "stool": 0.3}
# Props taller than the camera's height over their support block the view near by: they stand at
# least this many camera heights away (planar depth).
FAR_ONLY = {"shrub": 1.5, "lamp": 3.0, "pot": 1.5, "vase": 2.0, "bottle": 1.5}
INDOOR_PROPS = ["book", "book_stack", "mug", "bottle", "bowl", "vase", "box", "lamp", "keyboard", "cloth", "toy", "plant", "pot"]
FLOOR_PROPS = ["chair", "stool", "pot", "box", "vase", "book_stack"]
OUTDOOR_PROPS = ["rock", "rock", "rock", "shrub", "shrub", "tuft", "tuft", "log", "pot", "plant"]


def scatter(b, support, props, count, y_range, z_top, spots):
    """Props over the visible part of a support, nearest first in inverse depth (so Psi is covered
    evenly), each resting on the support by ray cast."""
    placed = 0
    for attempt in range(count * 12):
        if placed >= count:
            break
        kind = b.r.choice(props)
        r = PROP_RADIUS[kind]
        inv = b.r.uniform(1.0 / y_range[1], 1.0 / y_range[0])
        y = 1.0 / inv
        if kind in FAR_ONLY and b.depth((0, y, z_top)) < FAR_ONLY[kind] * (b.cam.location.z - z_top):
            continue  # the camera is low (the near limit at the frame's bottom): tall props stand back
        hw = b.half_width(y, z_top)
        x = b.r.uniform(-hw, hw) * 0.95
        if not spots.free(x, y, r * 0.8):
            continue
        records = len(b.info["objects"])
        parts = b.prop(kind, x, y, z_top)
        z = b.surface_z(support, x, y) if parts else None
        if z is None:  # nothing built, or the support is not under this point
            for o in parts:
                bpy.data.objects.remove(o, do_unlink=True)
            del b.info["objects"][records:]
            continue
        # Drop the whole prop (all its parts) by the same amount: its lowest point sinks 0.5 mm into
        # the support (contact, not a gap).
        dz = z - 0.0005 - min(b.lowest_z(o) for o in parts)
        for o in parts:
            o.location.z += dz
        spots.take(x, y, r * 0.8)
        b.rested.append((support, x, y, [o.name for o in parts]))
        placed += 1
    return placed


def backdrop_wall(b, y_wall, floor_z, top_z, width, kind):
    """The wall that closes an indoor view, with skirting and what hangs on it."""
    R = b.r
    at = (0, y_wall, (floor_z + top_z) / 2)
    fam = {"pictures": R.choice(["painted", "painted", "photo", "concrete"]), "kitchen": "tiles",
           "bookcase": R.choice(["painted", "photo"]), "window": "painted"}[kind]
    b.cube("wall", (0, y_wall + 0.05, (floor_z + top_z) / 2), (width, 0.1, top_z - floor_z), fam)
    b.cube("skirting", (0, y_wall - 0.008, floor_z + 0.05), (width, 0.016, 0.1), R.choice(["painted", "wood"]), bevel=0.003)
    hw = b.half_width(y_wall, (floor_z + top_z) / 2)
    spots = []
    if kind == "bookcase":
        cw, ch, cd = min(2 * hw * R.uniform(0.7, 1.1), 2.4), top_z - floor_z, 0.32
        wood = b.mat(R.choice(["wood", "painted"]), at)
        y0 = y_wall - cd / 2
        for sx in (-cw / 2, cw / 2):
            b.cube("bookcase_side", (sx, y0, floor_z + ch / 2), (0.02, cd, ch), mat=wood)
        zb = floor_z + 0.08
        while zb < top_z - 0.1:
            b.cube("shelf", (0, y0, zb), (cw, cd, 0.02), mat=wood)
            xb = -cw / 2 + 0.03
            while xb < cw / 2 - 0.05:  # a row of books, some leaning, gaps and small props
                if R.random() < 0.12:
                    xb += R.uniform(0.04, 0.15)
                    continue
                t, hh, dd = R.uniform(0.015, 0.05), R.uniform(0.16, 0.3), R.uniform(0.14, 0.24)
                b.cube("book", (xb + t / 2, y0 + (cd - dd) / 2 - 0.02, zb + 0.01 + hh / 2), (t, dd, hh),
                       R.choice(["paper", "leather", "fabric", "painted", "photo"]), bevel=0.001)
                xb += t + R.uniform(0.0, 0.004)
            zb += R.uniform(0.3, 0.38)
        return
    if kind == "kitchen":
        b.cube("cabinet", (0, y_wall - 0.17, top_z - 0.35), (2 * hw * 1.2, 0.34, 0.7), R.choice(["wood", "painted"]), bevel=0.004)
    if kind == "window":
        wx, wz = R.uniform(-0.5, 0.5) * hw, R.uniform(0.3, 0.6) * (top_z - floor_z) + floor_z
        ww, wh = R.uniform(0.6, 1.2), R.uniform(0.6, 1.0)
        b.cube("window_sky", (wx, y_wall + 0.02, wz), (ww, 0.01, wh), mat=b.m.emission(R.choice([(0.6, 0.75, 1.0), (1.0, 0.95, 0.85)]), R.uniform(1.5, 4)))
        fm = b.mat(R.choice(["painted", "wood"]), at)
        for dx, dz, sx, sz in ((0, wh / 2, ww + 0.08, 0.05), (0, -wh / 2, ww + 0.08, 0.05), (-ww / 2, 0, 0.05, wh), (ww / 2, 0, 0.05, wh),
                               (0, 0, 0.03, wh), (0, 0, ww, 0.03)):
            b.cube("window_frame", (wx + dx, y_wall - 0.02, wz + dz), (sx, 0.05, sz), mat=fm, bevel=0.004)
        spots.append((wx, wz, ww / 2 + 0.1, wh / 2 + 0.1))
    if R.random() < 0.4:  # a door at one side
        dx = R.choice([-1, 1]) * R.uniform(0.5, 0.9) * hw
        b.cube("door", (dx, y_wall - 0.02, floor_z + 1.0), (0.8, 0.04, 2.0), R.choice(["wood", "painted"]), bevel=0.005)
        b.cylinder("door_handle", (dx + 0.3, y_wall - 0.06, floor_z + 1.0), 0.01, 0.12, "metal", rot=(0, math.pi / 2, 0))
        spots.append((dx, floor_z + 1.0, 0.45, 1.05))
    for k in range(R.randint(1, 4)):  # pictures in frames
        pw, ph = R.uniform(0.2, 0.6), R.uniform(0.15, 0.5)
        px, pz = R.uniform(-0.9, 0.9) * hw, R.uniform(floor_z + 0.9, top_z - 0.2)
        if any(abs(px - a) < pw / 2 + c and abs(pz - bb) < ph / 2 + d for a, bb, c, d in spots):
            continue
        spots.append((px, pz, pw / 2, ph / 2))
        b.cube("frame", (px, y_wall - 0.012, pz), (pw + 0.04, 0.02, ph + 0.04), R.choice(["wood", "metal", "painted"]), bevel=0.004)
        b.cube("picture", (px, y_wall - 0.023, pz), (pw, 0.002, ph), "photo")


def indoor(b, near, far):
    R = b.r
    layout = b.spec.get("layout") or R.choice(["pictures", "bookcase", "kitchen", "window"])
    b.info["layout"] = layout
    table_z = 0.9 if layout == "kitchen" else R.uniform(0.7, 0.78)
    # near is 0.9 x the camera's near limit (Psi = 10): the frame's bottom sits just inside the limit.
    scale = b.scaled_camera(near * R.uniform(1.12, 1.25), R.uniform(1.15, 1.7) - table_z, R.uniform(1.0, 6.0), table_z)
    near, far = near / scale, far / scale  # real metres from here on
    h = b.cam.location.z - table_z
    c = b.cam.location
    # Table from just before the lowest ray's hit to well into the view; wall near the far end.
    y_front = (h / math.tan(b.pitch + math.atan(b.tz))) * 0.85
    y_wall = b.ground_y(R.uniform(0.6, 0.85) * far, c.z)  # far is 1.2 x the far limit (Psi = -4)
    y_back = min(y_wall - 0.25, y_front + R.uniform(0.6, 1.3))
    width = R.uniform(1.6, 2.6)
    top_fam = R.choice(["wood", "wood", "marble", "tiles", "painted", "concrete", "stone", "photo"]) if layout != "kitchen" else \
        R.choice(["marble", "stone", "tiles", "wood"])
    top = b.cube("table_top", (0, (y_front + y_back) / 2, table_z - 0.02), (width, y_back - y_front, 0.04), top_fam, bevel=0.004)
    for sx in (-1, 1):
        for y in (y_front + 0.05, y_back - 0.05):
            b.cube("table_leg", (sx * (width / 2 - 0.05), y, (table_z - 0.04) / 2), (0.05, 0.05, table_z - 0.04), "wood")
    ceiling = R.uniform(2.4, 3.0)
    # Side walls at the edges of the view or just inside it: the room's corners show.
    room_half = max(width / 2 + 0.3, b.tx * b.depth((0, y_wall, 1.0)) * R.uniform(0.75, 1.15))
    floor = b.cube("floor", (0, (y_front + y_wall) / 2, -0.01), (2 * room_half + 1, y_wall - y_front + 4, 0.02),
                   R.choice(["wood", "tiles", "concrete", "stone"]))
    if R.random() < 0.6:
        b.cube("rug", (R.uniform(-0.5, 0.5), (y_back + y_wall) / 2, 0.004), (R.uniform(1.2, 2.4), R.uniform(1.0, 2.0), 0.008), "fabric")
    backdrop_wall(b, y_wall, 0.0, ceiling, 2 * room_half + 1, layout)
    for sx in (-1, 1):
        b.cube("side_wall", (sx * (room_half + 0.05), y_wall / 2, ceiling / 2), (0.1, y_wall + 4, ceiling),
               R.choice(["painted", "painted", "photo", "concrete"]))
        b.cube("skirting", (sx * (room_half - 0.008), y_wall / 2, 0.05), (0.016, y_wall + 4, 0.1), "painted", bevel=0.003)
    b.cube("ceiling", (0, y_wall / 2, ceiling), (2 * room_half + 1, y_wall + 4, 0.05), "painted")
    n = int(b.spec.get("objects", 12))
    scatter(b, top, INDOOR_PROPS, n, (max(near, b.depth((0, y_front + 0.1, table_z))), b.depth((0, y_back - 0.1, table_z))),
            table_z, Spots())
    # Furniture and things standing on the floor between the table and the wall.
    if y_wall - y_back > 0.8:
        floor_spots = Spots()
        floor_spots.take(0.0, (y_front + y_back) / 2, max(width, y_back - y_front) / 2)  # the table's own footprint
        scatter(b, floor, FLOOR_PROPS, max(2, n // 3), (b.depth((0, y_back + 0.3, 0.0)), b.depth((0, y_wall - 0.4, 0.0))), 0.0,
                floor_spots)
    return {"support": "table_top", "wall_y_m": y_wall, "ceiling_z_m": ceiling}


def outdoor(b, near, far):
    R = b.r
    layout = b.spec.get("layout") or R.choice(["garden", "street", "woodland", "yard"])
    b.info["layout"] = layout
    scale = b.scaled_camera(near * R.uniform(1.12, 1.25), R.uniform(0.6, 1.6), R.uniform(1.0, 6.0), 0.0)
    near, far = near / scale, far / scale  # real metres from here on
    h = b.cam.location.z
    y_front = (h / math.tan(b.pitch + math.atan(b.tz))) * 0.7
    y_back = b.ground_y(R.uniform(0.6, 0.85) * far, 0.0)
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=200, y_subdivisions=200, size=1.0, location=(0, (y_front + y_back) / 2 + 1, 0))
    ground = bpy.context.active_object
    ground.scale = (max(8.0, 2.5 * b.tx * y_back), y_back - y_front + 6, 1.0)
    bpy.ops.object.transform_apply(location=False, rotation=False, scale=True)
    b.displaced(ground, R.uniform(0.02, 0.08), R.uniform(0.5, 1.5), subdivide=0)
    gfam = {"garden": R.choice(["grass", "soil"]), "street": R.choice(["tiles", "brick", "concrete"]),
            "woodland": R.choice(["soil", "gravel"]), "yard": R.choice(["gravel", "concrete", "soil"])}[layout]
    b.finish(ground, b.m.make(gfam, b.depth((0, (y_front + y_back) / 2, 0))), "ground")
    wall_h = R.uniform(1.5, 3.0) + h
    at = (0, y_back, wall_h / 2)
    if layout == "street":  # a façade with windows and a door
        b.cube("facade", (0, y_back + 0.15, wall_h / 2), (12, 0.3, wall_h + 3), R.choice(["brick", "concrete", "painted", "stone"]))
        hw = b.half_width(y_back, wall_h / 2)
        for k in range(R.randint(1, 3)):
            wx, wz = R.uniform(-0.8, 0.8) * hw, R.uniform(0.7, 1.4)
            b.cube("window", (wx, y_back + 0.02, wz), (R.uniform(0.5, 0.9), 0.04, R.uniform(0.6, 1.0)), mat=b.mat("metal", at))
            b.cube("sill", (wx, y_back - 0.03, wz - 0.55), (1.0, 0.1, 0.04), "stone", bevel=0.005)
        if R.random() < 0.6:
            bx = R.uniform(-0.5, 0.5) * hw
            for dx in (-0.6, 0.6):
                b.cube("bench_leg", (bx + dx, y_back - 0.5, 0.2), (0.05, 0.35, 0.4), "metal")
            for k in range(3):
                b.cube("bench_slat", (bx, y_back - 0.62 + k * 0.12, 0.42), (1.5, 0.1, 0.03), "wood", bevel=0.004)
    elif layout == "garden":  # a fence of boards, or a brick or stone wall
        if R.random() < 0.5:
            board = b.cube("fence", (-6, y_back, wall_h / 2), (R.uniform(0.09, 0.15), 0.02, wall_h), R.choice(["wood", "painted"]), bevel=0.003)
            a = board.modifiers.new("array", "ARRAY")
            a.count = 80
            a.use_relative_offset = True
            a.relative_offset_displace = (R.uniform(1.05, 1.3), 0, 0)
            b.cube("fence_back", (0, y_back + 0.3, wall_h / 2), (14, 0.05, wall_h), "foliage")
        else:
            b.cube("garden_wall", (0, y_back + 0.1, wall_h / 2), (14, 0.2, wall_h), R.choice(["brick", "stone", "concrete"]))
    elif layout == "woodland":  # trunks and a hedge of foliage
        for k in range(R.randint(3, 7)):
            y = R.uniform(y_front + 0.4, y_back)
            x = R.uniform(-1, 1) * b.half_width(y, 0.5)
            b.cylinder("trunk", (x, y, 2.0), R.uniform(0.05, 0.2), 4.0, "bark", r2=None, verts=24)
        hedge = b.cube("hedge", (0, y_back + 0.4, wall_h / 2), (14, 0.8, wall_h + 1), "foliage")
        b.displaced(hedge, 0.15, 0.2, subdivide=4)
    else:  # yard: a wall and stacked crates
        b.cube("yard_wall", (0, y_back + 0.1, wall_h / 2), (14, 0.2, wall_h), R.choice(["concrete", "brick", "painted"]))
        for k in range(R.randint(1, 3)):
            s = R.uniform(0.3, 0.5)
            b.cube("crate", (R.uniform(-1, 1) * b.half_width(y_back - 0.5, s), y_back - 0.4, s / 2), (s, s, s), "wood", R.uniform(-0.3, 0.3), bevel=0.01)
    n = 2 * int(b.spec.get("objects", 14))  # a ground at a person's scale holds more than a table top
    scatter(b, ground, OUTDOOR_PROPS, n, (max(near, b.depth((0, y_front + 0.1, 0))), b.depth((0, y_back - 0.3, 0))), 0.0, Spots())
    return {"support": "ground", "backdrop_y_m": y_back}
