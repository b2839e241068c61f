# easecam timing: retime the keys a shot already has with a designer's gesture. The operator
# asks the `easecam` program for the take's curve (its maths, not a second one here) and rewrites
# only the in-betweens of the selected key pairs (host_tool/blender/README.md).
import os
import traceback

import bpy

from . import easecam_cli, retime

bl_info = {
    "name": "easecam timing",
    "author": "easecam",
    "version": (1, 0, 0),
    "blender": (3, 4, 0),
    "location": "Graph Editor and Dope Sheet > Key > Apply easecam timing",
    "description": "Retime the motion between selected keys with an easecam take's timing curve",
    "category": "Animation",
}


class EasecamTimingPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    easecam_binary: bpy.props.StringProperty(
        name="easecam program", default="easecam", subtype="FILE_PATH",
        description="The easecam host tool: a name looked up on PATH, or a full path")
    library: bpy.props.StringProperty(
        name="Take library", default="", subtype="DIR_PATH",
        description="Where pulled takes are kept (empty: easecam's default, $EASECAM_LIBRARY or "
                    "~/.local/share/easecam/takes)")
    port: bpy.props.StringProperty(
        name="Appliance port", default="",
        description="The appliance's serial port (empty: $EASECAM_PORT, else the one attached)")

    def draw(self, context):
        for name in ("easecam_binary", "library", "port"):
            self.layout.prop(self, name)


def _preferences(context):
    addon = context.preferences.addons.get(__package__)
    return addon.preferences if addon else None


def _locked_note(locked):
    return "; %d locked channel(s) left alone" % locked if locked else ""


def _take_argument(text):
    """What the user typed, made absolute when it is a path (Blender's // is the .blend's
    folder); anything else, e.g. a take id, goes to easecam as it is."""
    text = text.strip()
    if text.startswith("//"):
        return bpy.path.abspath(text)
    expanded = os.path.expanduser(text)
    return os.path.abspath(expanded) if os.path.exists(expanded) else text


class EASECAM_OT_apply_timing(bpy.types.Operator):
    """Retime the motion between each pair of selected keys with an easecam take's timing curve"""
    bl_idname = "anim.easecam_apply_timing"
    bl_label = "Apply easecam timing"
    bl_options = {"REGISTER", "UNDO"}

    source: bpy.props.EnumProperty(
        name="Take", default="TAKE",
        items=[("TAKE", "From the library", "A take id (take-000001, 1) or a path: take folder, "
                "analysis JSON or curve JSON"),
               ("PULL", "Newest from the appliance", "Pull the newest take the designer kept from "
                "the appliance (easecam pull), then use it")])
    take: bpy.props.StringProperty(
        name="Take id or path", default="",
        description="A take id looked up in the library (take-000001), or a take folder, analysis "
                    "JSON or curve JSON")
    mode: bpy.props.EnumProperty(
        name="Keys", default=retime.BAKED,
        items=[(retime.BAKED, "Baked", "One linear key a frame between the pair: plays the curve exactly"),
               (retime.BEZIER, "Bezier", "The fewest Bezier keys, with handles, within the tolerance "
                "(editable)")])
    tolerance: bpy.props.FloatProperty(
        name="Tolerance", default=0.001, min=1e-6, max=0.5, precision=4,
        description="Largest difference of the Bezier keys from the curve, as a fraction of the move")

    def invoke(self, context, event):
        return context.window_manager.invoke_props_dialog(self, width=420)

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "source", expand=True)
        if self.source == "TAKE":
            layout.prop(self, "take")
        layout.prop(self, "mode", expand=True)
        if self.mode == retime.BEZIER:
            layout.prop(self, "tolerance")

    def execute(self, context):
        try:
            return self._apply(context)
        except easecam_cli.EasecamError as e:
            self.report({"ERROR"}, str(e))
        except Exception as e:  # a bug of ours: say so plainly, keep the details in the console
            traceback.print_exc()
            self.report({"ERROR"}, "easecam timing failed unexpectedly (%s: %s); details in the system "
                                   "console" % (type(e).__name__, e))
        return {"CANCELLED"}

    def _apply(self, context):
        spans, locked = self._spans(context)
        odd = [s for s in spans if not s.whole()]
        if odd:
            raise easecam_cli.EasecamError(
                "the selected keys %s are not a whole number of frames apart (move them onto frames); "
                "nothing was changed" % odd[0].describe())
        prefs = _preferences(context)
        binary = prefs.easecam_binary.strip() if prefs else "easecam"
        binary = bpy.path.abspath(binary) if binary.startswith("//") else os.path.expanduser(binary or "easecam")
        library = bpy.path.abspath(prefs.library) if prefs and prefs.library else ""
        port = prefs.port.strip() if prefs else ""
        if self.source == "PULL":
            # From here on the pulled take is the operator's take: redoing it (F9, another mode)
            # retimes with the same take instead of pulling again.
            self.take = easecam_cli.pull_newest(binary, library, port)
            self.source = "TAKE"
        take = _take_argument(self.take)
        if not take:
            raise easecam_cli.EasecamError("give a take: a take id (take-000001) or a take folder, analysis "
                                           "JSON or curve JSON")
        scene = context.scene
        fps = scene.render.fps / scene.render.fps_base
        # Every curve first: a failing easecam leaves the shot untouched.
        curves = {}
        for n in sorted({s.frames for s in spans}):
            curves[n] = easecam_cli.curve(binary, take, n, fps, self.tolerance, library)
        removed = added = channels = 0
        by_fcurve = {}
        for s in spans:
            by_fcurve.setdefault(s.fcurve.as_pointer(), (s.fcurve, []))[1].append(s)
        for fcurve, its in by_fcurve.values():
            r, a = retime.retime_fcurve(fcurve, its, curves, self.mode)
            removed, added, channels = removed + r, added + a, channels + 1
        name = next(iter(curves.values())).name
        self.report({"INFO"}, "easecam timing of %s (%s): %d span(s) on %d channel(s), %d key(s) added, %d "
                              "replaced%s" % (name, self.mode.lower(), len(spans), channels, added, removed,
                                              _locked_note(locked)))
        return {"FINISHED"}

    @staticmethod
    def _spans(context):
        objects = list(context.selected_objects or [])
        if not objects:
            raise easecam_cli.EasecamError("select the objects whose keys to retime")
        spans, locked = [], 0
        # Objects may share an action: each of its F-curves is retimed once.
        actions = {}
        for ob in objects:
            action = ob.animation_data.action if ob.animation_data else None
            if action is not None:
                actions.setdefault(action.as_pointer(), action)
        for action in actions.values():
            for fcurve in action.fcurves:
                found = retime.selected_spans(fcurve)
                if found and fcurve.lock:
                    locked += 1
                    continue
                spans.extend(found)
        if not spans:
            raise easecam_cli.EasecamError(
                "select two keys on each channel to retime (Graph Editor or Dope Sheet): the motion between "
                "them follows the take%s" % _locked_note(locked))
        return spans, locked


def _menu(self, context):
    layout = self.layout
    layout.separator()
    layout.operator(EASECAM_OT_apply_timing.bl_idname, text="Apply easecam timing...")
    pull = layout.operator(EASECAM_OT_apply_timing.bl_idname, text="Apply easecam timing (newest take)...")
    pull.source = "PULL"


_classes = (EasecamTimingPreferences, EASECAM_OT_apply_timing)
_menus = (bpy.types.GRAPH_MT_key, bpy.types.DOPESHEET_MT_key)


def register():
    for cls in _classes:
        bpy.utils.register_class(cls)
    for menu in _menus:
        menu.append(_menu)


def unregister():
    for menu in _menus:
        menu.remove(_menu)
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
