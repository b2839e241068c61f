# Blender side of Readers.BlenderScriptChangesNothingButTheChannelItKeys (test_readers.cpp):
# builds an operator's shot, runs an easecam bpy script in it, and reports the scene and every
# key before and after, in ONE Blender run.
# Usage: blender -b --factory-startup --python-exit-code 1 --python blender_shot.py -- IN.json OUT.json
# IN:  {"scripts": [{"id", "file"} ...], "frames": [f ...]}
# OUT: {"blender": version, id: {"before": STATE, "after": STATE} ...}
#      STATE: {"fps", "fps_base", "frame_start", "frame_end", "objects": [names], "active",
#              "fcurves": {"location[0]": [[frame, value, interpolation, easing, left type,
#                          left x, left y, right type, right x, right y] ...]},
#              "x": [location.x per frame], "y": [location.y per frame]}
import json
import sys

import bpy


def build_shot():
    """The issue-20 shot: 24 fps, frames 1001-1100, X keys 4 -> 5 -> 9 -> 3 at 1001, 1010, 1040,
    1080 (the move 5 -> 9 between 1010 and 1040), and a Y channel keyed 1 -> 2 over the shot."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 24, 1.0
    scene.frame_start, scene.frame_end = 1001, 1100
    ob = bpy.data.objects.new("Shot", None)
    scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    ob.select_set(True)
    for frame, x in ((1001, 4.0), (1010, 5.0), (1040, 9.0), (1080, 3.0)):
        ob.location.x = x
        ob.keyframe_insert("location", index=0, frame=frame)
    for frame, y in ((1001, 1.0), (1100, 2.0)):
        ob.location.y = y
        ob.keyframe_insert("location", index=1, frame=frame)
    return scene, ob


def state(scene, ob, frames):
    fcurves = {}
    for fc in ob.animation_data.action.fcurves:
        fcurves["%s[%d]" % (fc.data_path, fc.array_index)] = [
            [kp.co[0], kp.co[1], kp.interpolation, kp.easing, kp.handle_left_type, kp.handle_left[0],
             kp.handle_left[1], kp.handle_right_type, kp.handle_right[0], kp.handle_right[1]]
            for kp in fc.keyframe_points]
    xs, ys = [], []
    for f in frames:
        scene.frame_set(f)
        xs.append(ob.location.x)
        ys.append(ob.location.y)
    scene.frame_set(scene.frame_start)
    return {
        "fps": scene.render.fps, "fps_base": scene.render.fps_base,
        "frame_start": scene.frame_start, "frame_end": scene.frame_end,
        "objects": sorted(o.name for o in bpy.data.objects),
        "active": bpy.context.view_layer.objects.active.name,
        "fcurves": fcurves, "x": xs, "y": ys,
    }


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    with open(argv[0]) as f:
        manifest = json.load(f)
    frames = manifest["frames"]
    results = {"blender": bpy.app.version_string}
    for job in manifest["scripts"]:
        scene, ob = build_shot()
        before = state(scene, ob, frames)
        with open(job["file"]) as f:
            code = compile(f.read(), job["file"], "exec")
        exec(code, {"__name__": "__main__"})
        results[job["id"]] = {"before": before, "after": state(scene, ob, frames)}
    with open(argv[1], "w") as f:
        json.dump(results, f)


main()
