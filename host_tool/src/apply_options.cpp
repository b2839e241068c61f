#include "apply_options.h"

#include "host_io.h"

namespace easecam::host {

int default_start_frame(const std::string& format) {
    return format == "ae" || format == "ae-jsx" || format == "gltf" || format == "glb" ? 0 : 1;
}

void add_apply_options(CLI::App& cmd, ApplyArgs& a) {
    cmd.add_option("--from", a.from, "Value(s) at the start key XS: one number or a comma list per channel")
        ->required()
        ->group("Keys");
    cmd.add_option("--to", a.to, "Value(s) at the end key XE, same count as --from")->required()->group("Keys");
    cmd.add_option("--start", a.start,
                   "Scene frame of the first key (default 1, where Blender, Maya, Houdini and Nuke start; "
                   "0 for ae, ae-jsx, gltf and glb)")
        ->group("Keys");
    cmd.add_option("--axis", a.axis, "Component per channel, e.g. y or x,z (default: x, y, z in order)")
        ->group("Keys");
    cmd.add_option("--channel", a.channel,
                   "What the keys drive: location, rotation (degrees) or scale, optionally .x/.y/.z, or a custom "
                   "property name")
        ->capture_default_str()
        ->group("Keys");
    cmd.add_option("--keys", a.keys,
                   "baked: one key per frame; fit: fewest Hermite keys within --tolerance; eased: two keys whose "
                   "handles carry the ease where one cubic Bezier fits, else the fewest that do")
        ->check(CLI::IsMember({"baked", "fit", "eased"}))
        ->capture_default_str()
        ->group("Keys");
    cmd.add_option("--tolerance", a.tolerance, "Fit tolerance for --keys fit, fraction of the move (xe - xs)")
        ->check(positive_number())
        ->capture_default_str()
        ->group("Keys");
    cmd.add_option("--node", a.node, "Name of the animated node/object/prim in the file")
        ->capture_default_str()
        ->group("Keys");
}

Expected<ExportRequest> build_request(const DerivedCurve& curve, const ApplyArgs& a, const std::string& format,
                                      HandleLength handles) {
    auto from = parse_value_list(a.from, "--from");
    if (!from) return from.error();
    auto to = parse_value_list(a.to, "--to");
    if (!to) return to.error();
    auto applied = apply_timing(curve.p, KeyValues{*from, *to}, curve.fps, a.start.value_or(default_start_frame(format)));
    if (!applied) return applied.error();
    auto channel = parse_channel(a.channel, a.axis, applied->channels());
    if (!channel) return channel.error();
    if (a.node.empty() || a.node.find_first_of("\"\\\n\t ") != std::string::npos)
        return make_error("--node '" + a.node + "' must be a plain name (no spaces, quotes or backslashes)");
    ExportRequest r;
    r.curve = std::move(*applied);
    r.target = std::move(channel->target);
    r.axes = std::move(channel->axes);
    r.node = a.node;
    r.take_name = curve.name;
    if (a.keys == "fit") r.fit = fit_keys(r.curve.cumulative, a.tolerance);
    if (a.keys == "eased") r.eased = fit_eased_keys(r.curve.cumulative, a.tolerance, handles);
    return r;
}

}  // namespace easecam::host
