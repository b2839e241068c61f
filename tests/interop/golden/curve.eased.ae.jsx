// easecam timing curve of take golden: translate yz from (0,1) to (7,-2), frames 0..6 at 30 fps
// Run in After Effects (File > Scripts > Run Script File...) with the layer to key selected in its
// composition. It keys location of that layer at the comp frames below; keys outside them,
// other properties, and the comp (frame rate, duration, work area) stay as they are. A comp rate
// other than the curve's is reported, not changed. One undo step (Edit > Undo) takes it back.
var EASECAM = {
    fps: 30,
    target: "location",  // location (Position), rotation (degrees) or scale (percent)
    eased: true,  // Bezier keys with temporal ease, else one linear key a frame
    // Per channel: [component (0 x, 1 y, 2 z), keys]. A key is [comp frame, value] and, eased,
    // [in speed, in influence %, out speed, out influence %] (speeds in units per second at fps).
    channels: [
        [1, [
            [0, 0, 3.499992125292381, 33.333333333333336, 3.499992125292381, 33.333333333333336],
            [3, 3.5, 82.24995471907559, 33.333333333333336, 82.24995471907559, 33.333333333333336],
            [6, 7, 3.4999921252923123, 33.333333333333336, 3.4999921252923123, 33.333333333333336],
        ]],
        [2, [
            [0, 1, -1.4999966251253063, 33.333333333333336, -1.4999966251253063, 33.333333333333336],
            [3, -0.5, -35.249980593889546, 33.333333333333336, -35.249980593889546, 33.333333333333336],
            [6, -2, -1.4999966251252768, 33.333333333333336, -1.4999966251252768, 33.333333333333336],
        ]],
    ],
    // Position (not separated): [in speed, in influence, out speed, out influence] along the path.
    path: [
        [3.8078779855053115, 33.333333333333336, 3.8078779855053115, 33.333333333333336],
        [89.48528472972289, 33.333333333333336, 89.48528472972289, 33.333333333333336],
        [3.8078779855052365, 33.333333333333336, 3.8078779855052365, 33.333333333333336],
    ]
};

(function (E) {
    function fail(message) {
        alert("easecam: " + message + "\nNothing was changed.");
    }
    var comp = app.project.activeItem;
    if (!(comp instanceof CompItem)) return fail("open the composition and select the layer to key.");
    if (comp.selectedLayers.length !== 1)
        return fail("select exactly one layer (" + comp.selectedLayers.length + " are selected).");
    var layer = comp.selectedLayers[0];
    var transform = layer.property("ADBE Transform Group");
    // The properties to key (match names, the same in every language): each with the
    // [dimension, channel] pairs it takes; a 1-D property has dimension -1.
    var jobs = [], c;
    if (E.target === "location") {
        var position = transform.property("ADBE Position");
        if (position.dimensionsSeparated) {
            for (c = 0; c < E.channels.length; ++c)
                jobs.push({ prop: transform.property("ADBE Position_" + E.channels[c][0]), dims: [[-1, c]] });
        } else {
            var dims = [];
            for (c = 0; c < E.channels.length; ++c) dims.push([E.channels[c][0], c]);
            jobs.push({ prop: position, dims: dims });
        }
    } else if (E.target === "rotation") {
        var rotations = ["ADBE Rotate X", "ADBE Rotate Y", "ADBE Rotate Z"];
        for (c = 0; c < E.channels.length; ++c)
            jobs.push({ prop: transform.property(rotations[E.channels[c][0]]), dims: [[-1, c]] });
    } else {
        var scale = [];
        for (c = 0; c < E.channels.length; ++c) scale.push([E.channels[c][0], c]);
        jobs.push({ prop: transform.property("ADBE Scale"), dims: scale });
    }
    var j, d;
    for (j = 0; j < jobs.length; ++j) {
        var p = jobs[j].prop;
        if (!p || !p.canVaryOverTime) return fail("layer '" + layer.name + "' has no " + E.target + " to key here.");
        for (d = 0; d < jobs[j].dims.length; ++d)
            if (jobs[j].dims[d][0] >= 0 && jobs[j].dims[d][0] >= p.value.length)
                return fail("layer '" + layer.name + "' is 2D: make it 3D (or export without z) to key z.");
        if (E.eased && p.isSpatial)
            for (var k = 0; k < E.path.length; ++k)
                if (E.path[k][0] < 0 || E.path[k][2] < 0)
                    return fail("this curve overshoots, which Position's speed along its path cannot show: turn on " +
                                "Separate Dimensions for Position, or export with --keys baked.");
    }
    // Keys land on the comp frames written; speeds per second at E.fps scale to the comp's rate.
    var rate = comp.frameRate;
    function timeOf(frame) { return frame / rate - comp.displayStartTime; }
    var eps = 1e-3 / rate;

    function keyProperty(p, dims) {
        var keys = E.channels[dims[0][1]][1];
        var n = keys.length, i, k, t;
        var first = timeOf(keys[0][0]), last = timeOf(keys[n - 1][0]);
        // Components not keyed keep what the property has at each key's time (read before any change).
        var values = [];
        for (k = 0; k < n; ++k) {
            var v = p.valueAtTime(timeOf(keys[k][0]), true);
            if (v instanceof Array) v = v.slice(0);
            for (var d = 0; d < dims.length; ++d) {
                var value = E.channels[dims[d][1]][1][k][1];
                if (dims[d][0] < 0) v = value; else v[dims[d][0]] = value;
            }
            values.push(v);
        }
        // The keys inside [first, last] make way; a user's key at either end lends the new end key its
        // outer side (interpolation and ease), so the motion into and out of the move stays as it was.
        var atFirst = null, atLast = null;
        for (i = p.numKeys; i >= 1; --i) {
            t = p.keyTime(i);
            if (t < first - eps || t > last + eps) continue;
            if (Math.abs(t - first) <= eps) atFirst = [p.keyInInterpolationType(i), p.keyInTemporalEase(i)];
            if (Math.abs(t - last) <= eps) atLast = [p.keyOutInterpolationType(i), p.keyOutTemporalEase(i)];
            p.removeKey(i);
        }
        for (k = 0; k < n; ++k) p.setValueAtTime(timeOf(keys[k][0]), values[k]);
        var type = E.eased ? KeyframeInterpolationType.BEZIER : KeyframeInterpolationType.LINEAR;
        var width = p.isSpatial || !(p.value instanceof Array) ? 1 : p.value.length;
        for (k = 0; k < n; ++k) {
            i = p.nearestKeyIndex(timeOf(keys[k][0]));
            var easeIn = p.keyInTemporalEase(i), easeOut = p.keyOutTemporalEase(i);
            if (E.eased) {
                easeIn = [];
                easeOut = [];
                for (var w = 0; w < width; ++w) {
                    // Speed and influence of this dimension: the path's for Position, a keyed
                    // component's own, or none (speed 0) for a component not keyed.
                    var e = p.isSpatial ? E.path[k] : null;
                    for (var d2 = 0; d2 < dims.length && !e; ++d2)
                        if (dims[d2][0] < 0 || dims[d2][0] === w) e = E.channels[dims[d2][1]][1][k].slice(2);
                    if (!e) e = [0, 100 / 3, 0, 100 / 3];
                    var scale = rate / E.fps;
                    easeIn.push(new KeyframeEase(e[0] * scale, e[1]));
                    easeOut.push(new KeyframeEase(e[2] * scale, e[3]));
                }
            }
            var typeIn = type, typeOut = type;
            if (k === 0 && atFirst) { typeIn = atFirst[0]; easeIn = atFirst[1]; }
            if (k === n - 1 && atLast) { typeOut = atLast[0]; easeOut = atLast[1]; }
            p.setInterpolationTypeAtKey(i, typeIn, typeOut);
            p.setTemporalEaseAtKey(i, easeIn, easeOut);
            if (p.isSpatial) {
                // A straight path between the keys, so the speed along it is the move's.
                var zero = [];
                for (var z = 0; z < p.value.length; ++z) zero.push(0);
                p.setSpatialAutoBezierAtKey(i, false);
                p.setSpatialTangentsAtKey(i, zero, zero);
            }
        }
    }

    app.beginUndoGroup("easecam: key " + E.target);
    try {
        for (j = 0; j < jobs.length; ++j) keyProperty(jobs[j].prop, jobs[j].dims);
    } finally {
        app.endUndoGroup();
    }
    if (Math.abs(rate - E.fps) > 1e-6 * E.fps) {
        var keys0 = E.channels[0][1], frames = keys0[keys0.length - 1][0] - keys0[0][0];
        alert("easecam: warning: the comp plays " + rate + " fps but these keys were made for " + E.fps +
              " fps: frames " + keys0[0][0] + ".." + keys0[keys0.length - 1][0] + " last " + frames / rate +
              " s here, not " + frames / E.fps + " s (the comp rate is left as it is; export with --fps " + rate +
              " to match it).");
    }
})(EASECAM);
