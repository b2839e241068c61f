// glTF 2.0 writer (formats.md §5) through tinygltf: one node whose translation is animated by
// one sampler. Baked keys: LINEAR, one key per frame. Fitted keys: CUBICSPLINE with in/out
// tangents in units per second. Input times in seconds (float32) from the first written frame.
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <cstring>
#include <fmt/format.h>
#include <sstream>

#include "export_formats.h"

namespace easecam::host {

namespace {

void append_floats(std::vector<unsigned char>& bytes, const std::vector<float>& v) {
    const std::size_t at = bytes.size();
    bytes.resize(at + v.size() * sizeof(float));
    std::memcpy(bytes.data() + at, v.data(), v.size() * sizeof(float));
}

int add_accessor(tinygltf::Model& m, const std::vector<float>& data, int type, std::size_t count,
                 bool bounds) {
    tinygltf::Buffer& buf = m.buffers[0];
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buf.data.size();
    append_floats(buf.data, data);
    view.byteLength = buf.data.size() - view.byteOffset;
    m.bufferViews.push_back(view);
    tinygltf::Accessor acc;
    acc.bufferView = static_cast<int>(m.bufferViews.size()) - 1;
    acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    acc.type = type;
    acc.count = count;
    if (bounds) {
        // min/max from the float32 values themselves (the validator compares them exactly).
        const std::size_t width = data.size() / count;
        acc.minValues.assign(width, 0);
        acc.maxValues.assign(width, 0);
        for (std::size_t c = 0; c < width; ++c) {
            float lo = data[c], hi = data[c];
            for (std::size_t i = 0; i < count; ++i) {
                lo = std::min(lo, data[i * width + c]);
                hi = std::max(hi, data[i * width + c]);
            }
            acc.minValues[c] = lo;
            acc.maxValues[c] = hi;
        }
    }
    m.accessors.push_back(acc);
    return static_cast<int>(m.accessors.size()) - 1;
}

}  // namespace

Expected<std::string> render_gltf(const ExportRequest& req, bool binary) {
    const ParameterCurve& c = req.curve;
    if (c.frames() < 1) return make_error("glTF needs at least two keys (a move of one frame or more)");
    // Absolute times (frame / fps), so a reader puts the keys on the same frames as every other
    // format; glTF times may not be negative.
    if (c.start_frame < 0) return make_error("glTF key times cannot be negative: use --start 0 or later");
    tinygltf::Model m;
    m.asset.version = "2.0";
    m.asset.generator = "easecam export";
    tinygltf::Value::Object extras;
    const std::string what = req.target.property == ChannelTarget::Property::location
                                 ? "Node translation in metres"
                             : req.target.property == ChannelTarget::Property::rotation
                                 ? "Node rotation (quaternions of Euler XYZ angles given in degrees)"
                                 : "Node scale";
    extras["easecam"] = tinygltf::Value(what + ", glTF axes (+Y up), values as given to --from/--to. Input times in "
                                               "seconds: scene frame = seconds * " + fmt::format("{}", c.fps) + " fps.");
    if (!req.take_name.empty()) extras["take"] = tinygltf::Value(req.take_name);
    m.asset.extras = tinygltf::Value(extras);
    m.buffers.emplace_back();

    tinygltf::Node node;
    node.name = req.node;
    m.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes.push_back(0);
    m.scenes.push_back(scene);
    m.defaultScene = 0;

    // The node property the channels drive; components not keyed rest (0, or 1 for scale).
    using Property = ChannelTarget::Property;
    const Property property = req.target.property;
    const float rest = property == Property::scale ? 1.0F : 0.0F;
    std::vector<float> times, outputs;
    std::string interpolation = "LINEAR";
    if (req.fit || req.eased) {
        // CUBICSPLINE: per key (in-tangent, value, out-tangent), tangents in units per second; the
        // spec's Hermite formula multiplies them by the key interval. Eased keys have their
        // handles at 1/3 of each span (HandleLength::third_of_span), i.e. exactly this spline.
        interpolation = "CUBICSPLINE";
        std::vector<std::vector<EasedChannelKey>> keys;
        for (int ch = 0; ch < c.channels(); ++ch) {
            if (req.eased) {
                keys.push_back(eased_channel_keys(req, ch));
            } else {
                keys.emplace_back();
                for (const ChannelKey& k : channel_keys(req, ch))
                    keys.back().push_back({k.frame, k.value, 0, k.slope, 0, k.slope});
            }
        }
        const std::size_t n = keys[0].size();
        if (n < 2) return make_error("glTF CUBICSPLINE needs at least two keys");
        for (std::size_t i = 0; i < n; ++i) {
            times.push_back(static_cast<float>(keys[0][i].frame / c.fps));
            std::array<float, 3> value{rest, rest, rest}, in{0, 0, 0}, out{0, 0, 0};
            for (int ch = 0; ch < c.channels(); ++ch) {
                const auto axis = static_cast<std::size_t>(req.axes[static_cast<std::size_t>(ch)]);
                const EasedChannelKey& k = keys[static_cast<std::size_t>(ch)][i];
                value[axis] = static_cast<float>(k.value);
                in[axis] = static_cast<float>(k.in_slope * c.fps);
                out[axis] = static_cast<float>(k.out_slope * c.fps);
            }
            for (const auto* part : {&in, &value, &out})  // in-tangent, value, out-tangent
                outputs.insert(outputs.end(), part->begin(), part->end());
        }
    } else {
        std::array<double, 4> previous{0, 0, 0, 1};
        for (int k = 0; k < c.samples(); ++k) {
            times.push_back(static_cast<float>(c.seconds(k)));
            std::array<double, 3> value{rest, rest, rest};
            for (int ch = 0; ch < c.channels(); ++ch)
                value[static_cast<std::size_t>(req.axes[static_cast<std::size_t>(ch)])] =
                    c.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(ch)];
            if (property == Property::rotation) {
                // Euler XYZ in degrees (x applied first, as Blender's XYZ mode) to a unit quaternion
                // (x, y, z, w); its sign follows the previous key so LINEAR (slerp) takes the short way.
                auto half = [&](std::size_t a) { return value[a] * 3.14159265358979323846 / 360; };
                const double cx = std::cos(half(0)), sx = std::sin(half(0)), cy = std::cos(half(1)),
                             sy = std::sin(half(1)), cz = std::cos(half(2)), sz = std::sin(half(2));
                std::array<double, 4> q{sx * cy * cz - cx * sy * sz, cx * sy * cz + sx * cy * sz,
                                        cx * cy * sz - sx * sy * cz, cx * cy * cz + sx * sy * sz};
                double dot = 0;
                for (std::size_t i = 0; i < 4; ++i) dot += q[i] * previous[i];
                if (dot < 0)
                    for (double& v : q) v = -v;
                previous = q;
                for (const double v : q) outputs.push_back(static_cast<float>(v));
            } else {
                for (const double v : value) outputs.push_back(static_cast<float>(v));
            }
        }
    }
    for (std::size_t i = 1; i < times.size(); ++i)
        if (!(times[i] > times[i - 1]))
            return make_error("glTF key times must increase strictly; the frame rate is too high for float32 seconds");
    const int input = add_accessor(m, times, TINYGLTF_TYPE_SCALAR, times.size(), true);
    const bool quaternions = property == Property::rotation;
    const int output = add_accessor(m, outputs, quaternions ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3,
                                    outputs.size() / (quaternions ? 4 : 3), false);
    m.buffers[0].name = "easecam_keys";

    tinygltf::Animation anim;
    anim.name = req.take_name.empty() ? "easecam" : req.take_name;
    tinygltf::AnimationSampler sampler;
    sampler.input = input;
    sampler.output = output;
    sampler.interpolation = interpolation;
    anim.samplers.push_back(sampler);
    tinygltf::AnimationChannel channel;
    channel.sampler = 0;
    channel.target_node = 0;
    channel.target_path = property == Property::rotation ? "rotation" : property == Property::scale ? "scale" : "translation";
    anim.channels.push_back(channel);
    m.animations.push_back(anim);

    std::ostringstream out;
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&m, out, !binary, binary))
        return make_error("tinygltf could not serialise the glTF model");
    return out.str();
}

}  // namespace easecam::host
