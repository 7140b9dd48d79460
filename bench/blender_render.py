"""Blender's side of bench/render_vs_blender.sh: the same renders as `partasm render`, with
Blender's Workbench engine, headless.

  blender -b --factory-startup --python bench/blender_render.py -- thumb FILE.glb OUT.png SIZE
  blender -b --factory-startup --python bench/blender_render.py -- sheet DIR OUT_DIR CELL

thumb: one SIZE x SIZE 3/4 view of FILE. sheet: one CELL x CELL view of every DIR/*.glb
(Blender has no contact-sheet compositor; each view is written to OUT_DIR). Settings chosen
to match partasm's defaults: perspective camera, 30 degrees vertical field of view, 3/4 view
(45 degrees azimuth, 30 up), white background, studio lighting, a colour per object, 5-sample
anti-aliasing (Workbench's lowest multi-sample setting; partasm uses 4x MSAA).
Prints one JSON line with the in-process seconds of import, render (including writing the
PNG) and the whole job.
"""
import glob
import json
import math
import os
import sys
import time

import bpy
import numpy
from mathutils import Vector

# Debian's Blender 3.4 glTF importer still uses np.bool, which NumPy 1.24 removed.
if not hasattr(numpy, "bool"):
    numpy.bool = bool


def setup_scene(size):
    s = bpy.context.scene
    s.render.engine = "BLENDER_WORKBENCH"
    s.render.resolution_x = s.render.resolution_y = size
    s.render.resolution_percentage = 100
    s.render.film_transparent = False
    s.render.image_settings.file_format = "PNG"
    s.render.image_settings.color_mode = "RGBA"
    s.display.render_aa = "5"
    sh = s.display.shading
    sh.light = "STUDIO"
    sh.color_type = "RANDOM"
    sh.show_object_outline = False
    sh.show_cavity = False
    sh.show_shadows = False
    s.world.color = (1.0, 1.0, 1.0)
    s.view_settings.view_transform = "Standard"
    cam_data = bpy.data.cameras.new("bench_camera")
    cam_data.sensor_fit = "VERTICAL"
    cam_data.angle_y = math.radians(30.0)
    cam = bpy.data.objects.new("bench_camera", cam_data)
    s.collection.objects.link(cam)
    s.camera = cam
    return s, cam


def clear_meshes():
    for o in list(bpy.data.objects):
        if o.type != "CAMERA":
            bpy.data.objects.remove(o, do_unlink=True)
    for m in list(bpy.data.meshes):
        bpy.data.meshes.remove(m)


def fit_camera(cam):
    # Blender is Z up; glTF Y-up files are rotated on import, so the 3/4 view is taken from
    # front-right-above in Blender's frame: front = -Y, right = +X.
    lo = Vector((1e30, 1e30, 1e30))
    hi = Vector((-1e30, -1e30, -1e30))
    for o in bpy.data.objects:
        if o.type != "MESH":
            continue
        for c in o.bound_box:
            w = o.matrix_world @ Vector(c)
            lo = Vector(map(min, lo, w))
            hi = Vector(map(max, hi, w))
    centre = (lo + hi) / 2
    radius = (hi - lo).length / 2
    az, el = math.radians(45.0), math.radians(30.0)
    d = Vector((math.sin(az) * math.cos(el), -math.cos(az) * math.cos(el), math.sin(el)))
    dist = radius / math.sin(math.radians(15.0)) * 1.02
    cam.location = centre + d * dist
    cam.rotation_euler = (-d).to_track_quat("-Z", "Y").to_euler()
    cam.data.clip_start = max(dist - 2 * radius, dist * 1e-3)
    cam.data.clip_end = dist + 2 * radius


def render_one(scene, cam, path, out):
    t0 = time.perf_counter()
    clear_meshes()
    bpy.ops.import_scene.gltf(filepath=path)
    # The glTF importer switches any engine other than Cycles to EEVEE: set Workbench again.
    scene.render.engine = "BLENDER_WORKBENCH"
    fit_camera(cam)
    t1 = time.perf_counter()
    scene.render.filepath = out
    bpy.ops.render.render(write_still=True)
    t2 = time.perf_counter()
    return t1 - t0, t2 - t1


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    job, src, dst, size = argv[0], argv[1], argv[2], int(argv[3])
    scene, cam = setup_scene(size)
    t0 = time.perf_counter()
    t_import = t_render = 0.0
    if job == "thumb":
        files = [src]
        outs = [dst]
    elif job == "sheet":
        files = sorted(glob.glob(os.path.join(src, "*.glb")))
        os.makedirs(dst, exist_ok=True)
        outs = [os.path.join(dst, os.path.basename(f)[:-4] + ".png") for f in files]
    else:
        raise SystemExit("blender_render.py: job must be thumb or sheet")
    for f, o in zip(files, outs):
        a, b = render_one(scene, cam, f, o)
        t_import += a
        t_render += b
    print("BENCH_JSON " + json.dumps({
        "tool": f"blender {bpy.app.version_string} workbench",
        "job": job, "files": len(files), "size": size,
        "import_s": t_import, "render_s": t_render, "job_s": time.perf_counter() - t0}))


main()
