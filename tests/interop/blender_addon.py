# Blender side of BlenderAddon (test_blender_addon.cpp): installs the easecam add-on from its zip,
# builds a keyed shot, runs "Apply easecam timing" in it and reports every key and every frame
# before and after, in ONE Blender run.
# Usage: blender -b --factory-startup --python-exit-code 1 --python blender_addon.py -- IN.json OUT.json
# IN:  {"zip", "easecam", "frames": [f ...], "runs": [{"id", "take", "mode", "tolerance",
#       "source" (TAKE|PULL), "easecam" (optional: another binary), "twin" (optional: a second
#       selected object shares the action), "lock" (optional: channels to lock), "then" (optional: a second run
#       on the same shot after selecting only the first span's end keys again)}]}
# OUT: {"blender": version, "addon": bl_info version, "menus": [menu ids with the entry],
#       id: {"result": operator result or null, "error": the report raised or null,
#            "before"/"after": {"fcurves": {"path[i]": [[frame, value, interpolation, easing,
#            left type, lx, ly, right type, rx, ry, selected] ...]}, "values": {"path[i]": [value per frame]}}}}
import json
import sys

import bpy

# The shot (24 fps, frames 1001-1100): the move on location.x between the selected keys 1010 and
# 1040 (unselected keys at 1001 and 1080 outside it), a custom property "dial" keyed over the same
# pair with a third key at 1080, rotation_euler.z selected over 1020..1032 (12 frames, another
# curve length) with a key at 1050, and location.y keyed but not selected.
CHANNELS = [
    ("location", 0, [(1001, 4.0, False), (1010, 5.0, True), (1040, 9.0, True), (1080, 3.0, False)]),
    ('["dial"]', 0, [(1010, 0.0, True), (1040, 10.0, True), (1080, -2.0, False)]),
    ("rotation_euler", 2, [(1001, 0.5, False), (1020, 0.0, True), (1032, 1.5, True), (1050, 1.0, False)]),
    ("location", 1, [(1001, 1.0, False), (1100, 2.0, True)]),
]


SMOOTHING = "CONT_ACCEL"


def build_shot(twin=False):
    """With `twin`, a second selected object shares the shot's action."""
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 24, 1.0
    scene.frame_start, scene.frame_end = 1001, 1100
    ob = bpy.data.objects.new("Shot", None)
    scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    ob.select_set(True)
    ob["dial"] = 0.0
    for path, index, keys in CHANNELS:
        for frame, value, _ in keys:
            if path.startswith('["'):
                ob[path[2:-2]] = value
                ob.keyframe_insert(path, frame=frame)
            else:
                getattr(ob, path)[index] = value
                ob.keyframe_insert(path, index=index, frame=frame)
    for fc in ob.animation_data.action.fcurves:
        fc.auto_smoothing = SMOOTHING
        fc.update()
        selected = {f for p, i, keys in CHANNELS if (p, i) == (fc.data_path, fc.array_index)
                    for f, _, s in keys if s}
        for kp in fc.keyframe_points:
            kp.select_control_point = kp.co[0] in selected
            kp.select_left_handle = kp.select_right_handle = False
    if twin:
        other = bpy.data.objects.new("Twin", None)
        scene.collection.objects.link(other)
        other.animation_data_create()
        other.animation_data.action = ob.animation_data.action
        other.select_set(True)
    return scene, ob


def state(scene, ob, frames):
    fcurves, values = {}, {}
    for fc in ob.animation_data.action.fcurves:
        name = "%s[%d]" % (fc.data_path, fc.array_index)
        fcurves[name] = [
            [kp.co[0], kp.co[1], kp.interpolation, kp.easing, kp.handle_left_type, kp.handle_left[0],
             kp.handle_left[1], kp.handle_right_type, kp.handle_right[0], kp.handle_right[1],
             kp.select_control_point] for kp in fc.keyframe_points]
        values[name] = []
    for f in frames:
        scene.frame_set(f)
        for fc in ob.animation_data.action.fcurves:
            name = "%s[%d]" % (fc.data_path, fc.array_index)
            if fc.data_path.startswith('["'):
                values[name].append(float(ob[fc.data_path[2:-2]]))
            else:
                values[name].append(getattr(ob, fc.data_path)[fc.array_index])
    scene.frame_set(scene.frame_start)
    return {"fcurves": fcurves, "values": values, "fps": scene.render.fps, "frame_start": scene.frame_start,
            "frame_end": scene.frame_end}


def operate(run, prefs, easecam):
    prefs.easecam_binary = run.get("easecam", easecam)
    try:
        result = bpy.ops.anim.easecam_apply_timing(source=run.get("source", "TAKE"), take=run.get("take", ""),
                                                   mode=run["mode"], tolerance=run.get("tolerance", 0.001))
        return sorted(result), None
    except RuntimeError as e:  # an operator's ERROR report reaches Python as a RuntimeError
        return None, str(e)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    with open(argv[0]) as f:
        manifest = json.load(f)
    bpy.ops.preferences.addon_install(filepath=manifest["zip"], overwrite=True)
    bpy.ops.preferences.addon_enable(module="easecam_timing")
    import easecam_timing
    results = {"blender": bpy.app.version_string, "addon": list(easecam_timing.bl_info["version"])}
    results["menus"] = [m.__name__ for m in (bpy.types.GRAPH_MT_key, bpy.types.DOPESHEET_MT_key)
                        if easecam_timing._menu in m._dyn_ui_initialize()]
    frames = manifest["frames"]
    for run in manifest["runs"]:
        prefs = bpy.context.preferences.addons["easecam_timing"].preferences
        scene, ob = build_shot(run.get("twin", False))
        for fc in ob.animation_data.action.fcurves:
            fc.lock = "%s[%d]" % (fc.data_path, fc.array_index) in run.get("lock", [])
        before = state(scene, ob, frames)
        result, error = operate(run, prefs, manifest["easecam"])
        if result is not None and "then" in run:
            # Select the end keys of every span again (not the in-betweens) and retime once more.
            for fc in ob.animation_data.action.fcurves:
                wanted = {f for p, i, keys in CHANNELS if (p, i) == (fc.data_path, fc.array_index)
                          for f, _, s in keys if s}
                for kp in fc.keyframe_points:
                    kp.select_control_point = kp.co[0] in wanted
            result, error = operate(dict(run, **run["then"]), prefs, manifest["easecam"])
        # Any later edit recomputes the curves' automatic handles: what the operator left must
        # survive that too.
        for fc in ob.animation_data.action.fcurves:
            fc.update()
        results[run["id"]] = {"result": result, "error": error, "before": before, "after": state(scene, ob, frames),
                              "smoothing": sorted({fc.auto_smoothing for fc in ob.animation_data.action.fcurves})}
    with open(argv[1], "w") as f:
        json.dump(results, f)


main()
