# Retiming F-curves between selected keys: value(f0 + k) = v0 + (v1 - v0) * P_k, the curve's
# values taken as easecam computed them (easecam_cli.Curve). The keys of each selected pair stay
# exactly where they are, with their outer sides; keys outside the pairs stay as they were.
EPS_FRAMES = 1e-3  # a pair of keys this close to a whole number of frames apart counts as whole

BAKED, BEZIER = "BAKED", "BEZIER"


class Span:
    """Two selected keys of one F-curve that follow each other among its selected keys."""

    def __init__(self, fcurve, first, last):
        self.fcurve = fcurve
        self.first, self.last = first, last   # keyframe indices
        a, b = fcurve.keyframe_points[first], fcurve.keyframe_points[last]
        self.f0, self.v0 = a.co[0], a.co[1]
        self.f1, self.v1 = b.co[0], b.co[1]
        self.frames = int(round(self.f1 - self.f0))

    def whole(self):
        return self.frames >= 1 and abs(self.f1 - self.f0 - self.frames) <= EPS_FRAMES

    def describe(self):
        fc = self.fcurve
        return "%s[%d] frames %g..%g" % (fc.data_path, fc.array_index, self.f0, self.f1)


def selected_spans(fcurve):
    """Each pair of selected keys with no other selected key between them; the keys between
    them (unselected ones, e.g. a previous retiming's in-betweens) are what gets replaced."""
    points = fcurve.keyframe_points
    chosen = [i for i, kp in enumerate(points) if kp.select_control_point]
    return [Span(fcurve, a, b) for a, b in zip(chosen, chosen[1:])]


def _freeze(kp, side):
    """Keeps one side's handle where it is: automatic and aligned handles follow their
    neighbours (or the other side), which are about to change, so they become FREE. This also
    keeps the keys outside: Blender's auto smoothing solves each run of automatic keys up to
    the first fixed handle, and this one is fixed where the old solution had it."""
    kind = getattr(kp, "handle_%s_type" % side)
    if kind in ("AUTO", "AUTO_CLAMPED", "ALIGNED"):
        where = tuple(getattr(kp, "handle_" + side))
        setattr(kp, "handle_%s_type" % side, "FREE")
        setattr(kp, "handle_" + side, where)


def _new_keys(span, curve, mode):
    """(frame, value, left handle, right handle) of the keys between the span's ends, and the
    handles the ends get on their inner sides (None = vector handles, baked keys)."""
    dv = span.v1 - span.v0

    def value(p):
        return span.v0 + dv * p

    if mode == BAKED:
        keys = [(span.f0 + k, value(curve.cumulative[k]), None, None) for k in range(1, curve.frames)]
        return keys, None, None
    fit = curve.fit_keys
    handles = []
    for i, (k, p, slope) in enumerate(fit):
        # Handles at 1/3 of each span: the Bezier is then exactly easecam's cubic Hermite.
        left = (k - fit[i - 1][0]) / 3.0 if i > 0 else 0.0
        right = (fit[i + 1][0] - k) / 3.0 if i + 1 < len(fit) else 0.0
        f, v, s = span.f0 + k, value(p), dv * slope
        handles.append((f, v, (f - left, v - s * left), (f + right, v + s * right)))
    # The end keys keep their own values: their handles are placed relative to them.
    first_out = (handles[0][3][0], span.v0 + (handles[0][3][1] - handles[0][1]))
    last_in = (handles[-1][2][0], span.v1 + (handles[-1][2][1] - handles[-1][1]))
    return handles[1:-1], first_out, last_in


def retime_fcurve(fcurve, spans, curves, mode):
    """Retimes the given spans of one F-curve; `curves[frames]` is the take's curve for a span of
    that many frames. Returns (keys removed, keys added)."""
    points = fcurve.keyframe_points
    starts = {s.first for s in spans}
    ends = {s.last for s in spans}
    between = set()
    for s in spans:
        between.update(range(s.first + 1, s.last))
    plans = [(s,) + _new_keys(s, curves[s.frames], mode) for s in spans]
    # The ends' outer sides stay; their inner sides (and the first key's interpolation) carry
    # the new timing. A key that ends one span and starts the next has two inner sides.
    for i in starts | ends:
        if i not in ends:
            _freeze(points[i], "left")
        if i not in starts:
            _freeze(points[i], "right")
    for s, inner, first_out, last_in in plans:
        a, b = points[s.first], points[s.last]
        a.interpolation = "LINEAR" if mode == BAKED else "BEZIER"
        if mode == BAKED:
            a.handle_right_type = b.handle_left_type = "VECTOR"
        else:
            a.handle_right_type = b.handle_left_type = "FREE"
            a.handle_right, b.handle_left = first_out, last_in
    for i in sorted(between, reverse=True):
        points.remove(points[i], fast=True)
    added = 0
    for s, inner, _, _ in plans:
        base = len(points)
        points.add(len(inner))
        for j, (f, v, left, right) in enumerate(inner):
            kp = points[base + j]
            kp.co = (f, v)
            kp.select_control_point = kp.select_left_handle = kp.select_right_handle = False
            if mode == BAKED:
                # Vector handles are not automatic: they neither move with nor move other keys.
                kp.interpolation = "LINEAR"
                kp.handle_left_type = kp.handle_right_type = "VECTOR"
            else:
                kp.interpolation = "BEZIER"
                kp.handle_left_type = kp.handle_right_type = "FREE"
                kp.handle_left, kp.handle_right = left, right
        added += len(inner)
    # Sorts the keys and recomputes automatic handles. The ends' outer sides are FREE or VECTOR
    # now, so the keys outside keep the handles they had (auto smoothing included): the frozen
    # handle is where the old solution put it (tests/interop/blender_addon.py checks it).
    fcurve.update()
    return len(between), added
