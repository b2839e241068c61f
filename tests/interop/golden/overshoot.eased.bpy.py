# easecam timing curve of take overshoot: translate x from (0) to (2), frames 0..24 at 24 fps
# Run in Blender (Scripting > Run Script, or blender --python FILE): keys location of the
# active object (an Empty named 'Mover' is made when none is active). Times are
# scene frames. On each keyed location channel only the keys inside the written frames are
# replaced; keys outside them, other channels and the scene (rate, frame range) stay as they
# are. A scene rate other than the curve's is reported, not changed. Values go into
# location[x/y/z] as given (Blender is Z-up, metres).
import bpy

FPS = 24
FRAME_START, FRAME_END = 0, 24
CHANNELS = [
    (0, [(0, 0, -4, 2.0291908858272096e-08, 4, -2.0291908858272096e-08), (12, 1, 8, -0.864969811450117, 16, 2.864969811450117), (24, 2, 20, 2.000000020291909, 28, 1.9999999797080912), ]),
]
FITTED = True
NODE = "Mover"

scene = bpy.context.scene
scene_fps = scene.render.fps / scene.render.fps_base
if abs(scene_fps - FPS) > 1e-6 * FPS:
    print("easecam: warning: the scene plays %.6g fps but these keys were made for %.6g fps: frames "
          "%g..%g last %.4g s here, not %.4g s (the scene rate is left as it is; export with --fps %.6g "
          "to match it)" % (scene_fps, FPS, FRAME_START, FRAME_END, (FRAME_END - FRAME_START) / scene_fps,
                            (FRAME_END - FRAME_START) / FPS, scene_fps))
ob = bpy.context.view_layer.objects.active
if ob is None:
    ob = bpy.data.objects.new(NODE, None)
    scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
if ob.animation_data is None:
    ob.animation_data_create()
if ob.animation_data.action is None:
    ob.animation_data.action = bpy.data.actions.new(ob.name + "_easecam")
action = ob.animation_data.action
EPS = 1e-4


def handles(kp):
    return (kp.interpolation, kp.easing, kp.handle_left_type, tuple(kp.handle_left - kp.co),
            kp.handle_right_type, tuple(kp.handle_right - kp.co))


for index, keys in CHANNELS:
    first, last = keys[0][0], keys[-1][0]
    fc = action.fcurves.find("location", index=index)
    if fc is None:
        fc = action.fcurves.new(data_path="location", index=index, action_group="Object Transforms")
        fc.extrapolation = 'CONSTANT'
    points = fc.keyframe_points
    # The keys inside [first, last] make way. A user's key at either end lends the new end key
    # its outer side (left of the first, right of the last: interpolation, easing, handle) so the
    # motion into and out of the move stays what it was; an automatic handle is frozen where it
    # was (FREE), as Blender would otherwise recompute it from the new in-between keys.
    inside = [i for i, kp in enumerate(points) if first - EPS <= kp.co[0] <= last + EPS]
    # Blender recomputes automatic handles from their neighbours (and, with auto smoothing, along
    # the whole curve) when keys are added: the keys outside keep theirs exactly as they were.
    skip = set(inside)
    kept = {round(kp.co[0], 4): (tuple(kp.handle_left), tuple(kp.handle_right))
            for i, kp in enumerate(points) if i not in skip}
    at_first = next((handles(points[i]) for i in inside if abs(points[i].co[0] - first) <= EPS), None)
    at_last = next((handles(points[i]) for i in inside if abs(points[i].co[0] - last) <= EPS), None)
    for i in reversed(inside):
        points.remove(points[i], fast=True)
    base = len(points)
    points.add(len(keys))
    new = [points[base + j] for j in range(len(keys))]
    for kp, key in zip(new, keys):
        kp.co = (key[0], key[1])
        if FITTED:
            kp.interpolation = 'BEZIER'
            kp.handle_left_type = kp.handle_right_type = 'FREE'
            kp.handle_left = (key[2], key[3])
            kp.handle_right = (key[4], key[5])
        else:
            # Vector handles: not automatic, so they neither move with nor move the user's keys.
            kp.interpolation = 'LINEAR'
            kp.handle_left_type = kp.handle_right_type = 'VECTOR'
    if at_first is not None:
        new[0].handle_left_type = 'VECTOR' if at_first[2] == 'VECTOR' else 'FREE'
        new[0].handle_left = (new[0].co[0] + at_first[3][0], new[0].co[1] + at_first[3][1])
    if at_last is not None:
        new[-1].interpolation, new[-1].easing = at_last[0], at_last[1]
        new[-1].handle_right_type = 'VECTOR' if at_last[4] == 'VECTOR' else 'FREE'
        new[-1].handle_right = (new[-1].co[0] + at_last[5][0], new[-1].co[1] + at_last[5][1])
    fc.update()
    for kp in points:
        old = kept.get(round(kp.co[0], 4))
        if old is not None:
            kp.handle_left, kp.handle_right = old

ALIGNED = [
    (0, [12, ]),
]
for index, frames in ALIGNED:
    fc = action.fcurves.find("location", index=index)
    for kp in fc.keyframe_points:
        if any(abs(kp.co[0] - f) <= EPS for f in frames):
            kp.handle_left_type = kp.handle_right_type = 'ALIGNED'
