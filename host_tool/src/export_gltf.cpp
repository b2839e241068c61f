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
    extras["easecam"] = tinygltf::Value(std::string(
        "Node translation in metres, glTF axes (+Y up), values as given to --from/--to. Input times in "
        "seconds: scene frame = seconds * " + fmt::format("{}", c.fps) + " fps."));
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

    std::vector<float> times, outputs;
    std::string interpolation = "LINEAR";
    if (req.fit) {
        interpolation = "CUBICSPLINE";
        std::vector<std::vector<ChannelKey>> keys;
        for (int ch = 0; ch < c.channels(); ++ch) keys.push_back(channel_keys(req, ch));
        const std::size_t n = keys[0].size();
        if (n < 2) return make_error("glTF CUBICSPLINE needs at least two keys");
        for (std::size_t i = 0; i < n; ++i) {
            times.push_back(static_cast<float>(keys[0][i].frame / c.fps));
            std::array<float, 3> value{0, 0, 0}, tangent{0, 0, 0};
            for (int ch = 0; ch < c.channels(); ++ch) {
                const auto axis = static_cast<std::size_t>(req.axes[static_cast<std::size_t>(ch)]);
                value[axis] = static_cast<float>(keys[static_cast<std::size_t>(ch)][i].value);
                tangent[axis] = static_cast<float>(keys[static_cast<std::size_t>(ch)][i].slope * c.fps);
            }
            for (const auto* part : {&tangent, &value, &tangent})  // in-tangent, value, out-tangent
                outputs.insert(outputs.end(), part->begin(), part->end());
        }
    } else {
        for (int k = 0; k < c.samples(); ++k) {
            times.push_back(static_cast<float>(c.seconds(k)));
            std::array<float, 3> value{0, 0, 0};
            for (int ch = 0; ch < c.channels(); ++ch)
                value[static_cast<std::size_t>(req.axes[static_cast<std::size_t>(ch)])] =
                    static_cast<float>(c.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(ch)]);
            outputs.insert(outputs.end(), value.begin(), value.end());
        }
    }
    for (std::size_t i = 1; i < times.size(); ++i)
        if (!(times[i] > times[i - 1]))
            return make_error("glTF key times must increase strictly; the frame rate is too high for float32 seconds");
    const int input = add_accessor(m, times, TINYGLTF_TYPE_SCALAR, times.size(), true);
    const int output = add_accessor(m, outputs, TINYGLTF_TYPE_VEC3, outputs.size() / 3, false);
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
    channel.target_path = "translation";
    anim.channels.push_back(channel);
    m.animations.push_back(anim);

    std::ostringstream out;
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&m, out, !binary, binary))
        return make_error("tinygltf could not serialise the glTF model");
    return out.str();
}

}  // namespace easecam::host
