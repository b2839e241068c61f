# easecam timing curve of take golden: translate yz from (0,1) to (7,-2), frames 0..6 at 30 fps
# Run in Blender (Scripting > Run Script, or blender --python FILE): keys location of the
# active object (an Empty named 'Mover' is made when none is active). Times are
# scene frames; the scene frame rate is set to the curve's. Values go into location[x/y/z]
# as given (Blender is Z-up, metres).
import bpy

FPS, FPS_BASE = 30, 1
FRAME_START, FRAME_END = 0, 6
CHANNELS = [
    (1, [(0, 0, -0.3333333333333333, -0.038888801392137566, 1, 0.1166664041764127), (3, 3.5, 2, 0.7583348426974803, 4, 6.24166515730252), (6, 7, 5, 6.88333359582359, 6.333333333333333, 7.038888801392137), ]),
    (2, [(0, 1, -0.3333333333333333, 1.016666629168059, 1, 0.9500001124958232), (3, -0.5, 2, 0.6749993531296514, 4, -1.6749993531296514), (6, -2, 5, -1.9500001124958242, 6.333333333333333, -2.016666629168059), ]),
]
FITTED = True
NODE = "Mover"

scene = bpy.context.scene
scene.render.fps, scene.render.fps_base = FPS, FPS_BASE
scene.frame_start, scene.frame_end = FRAME_START, FRAME_END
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
for index, keys in CHANNELS:
    old = action.fcurves.find("location", index=index)
    if old is not None:
        action.fcurves.remove(old)
    fc = action.fcurves.new(data_path="location", index=index, action_group="Object Transforms")
    fc.keyframe_points.add(len(keys))
    for kp, key in zip(fc.keyframe_points, keys):
        kp.co = (key[0], key[1])
        if FITTED:
            kp.interpolation = 'BEZIER'
            kp.handle_left_type = kp.handle_right_type = 'FREE'
            kp.handle_left = (key[2], key[3])
            kp.handle_right = (key[4], key[5])
        else:
            kp.interpolation = 'LINEAR'
    fc.extrapolation = 'CONSTANT'
    fc.update()
