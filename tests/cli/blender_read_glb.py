# Reads glTF/GLB files with Blender's own glTF importer and prints, on one line starting with
# PARTASM_JSON, each file's mesh objects: name, triangle count, world bounds (Blender's Z-up
# space) and the number of materials Blender created. Used by tests/cli/glb_reread_test.cpp:
#
#   blender -b --factory-startup --python tests/cli/blender_read_glb.py -- a.glb b.glb ...
import json
import sys

import bpy
import numpy

# Debian 12's Blender 3.4.1 glTF importer still uses numpy.bool, which numpy 1.24 removed.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

files = []
for path in sys.argv[sys.argv.index("--") + 1:]:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    result = bpy.ops.import_scene.gltf(filepath=path)
    parts = []
    for o in bpy.context.scene.objects:
        if o.type != "MESH":
            continue
        mesh = o.data
        world = [o.matrix_world @ v.co for v in mesh.vertices]
        parts.append({
            "name": o.name,
            "triangles": sum(len(p.vertices) - 2 for p in mesh.polygons),
            "min": [min(w[i] for w in world) for i in range(3)] if world else [0, 0, 0],
            "max": [max(w[i] for w in world) for i in range(3)] if world else [0, 0, 0],
        })
    files.append({"file": path, "imported": "FINISHED" in result, "parts": parts,
                  "materials": len(bpy.data.materials)})
print("PARTASM_JSON " + json.dumps(files), flush=True)
