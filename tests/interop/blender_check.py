# Blender side of tests/interop/test_readers.cpp: loads every file of a manifest the way an
# operator would and samples what Blender then plays, in ONE Blender run (start-up is slow).
# Usage: blender -b --factory-startup --python-exit-code 1 --python blender_check.py -- IN.json OUT.json
# IN:  {"jobs": [{"id", "kind": gltf|chan|bpy|ease, "file", "fps", "node", "frames": [..]} ...]}
#      ease jobs: {"id", "kind": "ease", "interpolation", "easing", "frames": N}
# OUT: {id: {"location": [[x, y, z] per frame], "fps": scene rate, "fcurves": {...}} ...}
import json
import sys

import addon_utils
import bpy


def fresh_scene(fps):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    # A factory reset also disables add-ons: the .chan importer is bundled but off by default.
    addon_utils.enable("io_anim_nuke_chan", default_set=True)
    scene = bpy.context.scene
    # Blender's rate is fps / fps_base; set it before a glTF import (seconds -> frames).
    whole = max(1, round(fps + 0.4999999))
    scene.render.fps, scene.render.fps_base = whole, whole / fps
    return scene


def empty_active(scene, name):
    ob = bpy.data.objects.new(name, None)
    scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    ob.select_set(True)
    return ob


def sample(scene, ob, frames):
    out = []
    for f in frames:
        scene.frame_set(f)
        out.append(list(ob.matrix_world.translation))
    return out


def describe_fcurves(ob):
    info = {}
    ad = ob.animation_data
    if ad and ad.action:
        for fc in ad.action.fcurves:
            info["%s[%d]" % (fc.data_path, fc.array_index)] = {
                "keys": len(fc.keyframe_points),
                "interpolation": sorted({k.interpolation for k in fc.keyframe_points}),
            }
    return info


def run_ease(job):
    scene = fresh_scene(30)
    ob = empty_active(scene, "ease")
    ob.animation_data_create()
    ob.animation_data.action = bpy.data.actions.new("ease")
    fc = ob.animation_data.action.fcurves.new("location", index=0)
    n = job["frames"]
    fc.keyframe_points.add(2)
    fc.keyframe_points[0].co = (0, 0)
    fc.keyframe_points[1].co = (n, 1)
    for kp in fc.keyframe_points:
        kp.interpolation = job["interpolation"]
        if job.get("easing"):
            kp.easing = job["easing"]
        if "back" in job:
            kp.back = job["back"]  # keyframe_points.add() leaves it 0, not the UI's 1.70158
    fc.update()
    return {"values": [fc.evaluate(f) for f in range(n + 1)]}


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    with open(argv[0]) as f:
        manifest = json.load(f)
    results = {"blender": bpy.app.version_string}
    for job in manifest["jobs"]:
        kind = job["kind"]
        if kind == "ease":
            results[job["id"]] = run_ease(job)
            continue
        scene = fresh_scene(job["fps"])
        if kind == "gltf":
            bpy.ops.import_scene.gltf(filepath=job["file"])
            ob = bpy.data.objects[job["node"]]
        elif kind == "chan":
            if not hasattr(bpy.ops.import_scene, "import_chan"):
                raise RuntimeError("the io_anim_nuke_chan add-on is not available")
            ob = empty_active(scene, job["node"])
            bpy.ops.import_scene.import_chan(filepath=job["file"])
        elif kind == "bpy":
            with open(job["file"]) as f:
                code = compile(f.read(), job["file"], "exec")
            exec(code, {"__name__": "__main__"})
            ob = bpy.context.view_layer.objects.active
        else:
            raise RuntimeError("unknown job kind " + kind)
        results[job["id"]] = {
            "object": ob.name,
            "fps": scene.render.fps / scene.render.fps_base,
            "location": sample(scene, ob, job["frames"]),
            "fcurves": describe_fcurves(ob),
        }
    with open(argv[1], "w") as f:
        json.dump(results, f)


main()
