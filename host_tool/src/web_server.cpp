#include "web_server.h"

#include <httplib.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "curve_compare.h"
#include "curve_ease.h"
#include "curve_fit.h"
#include "curve_options.h"
#include "easecam/algo/fixed_point.h"
#include "easecam/common/take_store.h"
#include "easecam/common/y4m.h"
#include "export_file.h"
#include "library_edit.h"
#include "link_client.h"
#include "sparkline.h"
#include "take_input.h"
#include "web_assets.h"

namespace easecam::host {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// An error the page shows as it is: an HTTP status and a sentence naming what was wrong.
struct HttpError {
    int status = 400;
    std::string message;
};

void send_json(httplib::Response& res, const json& body, int status = 200) {
    res.status = status;
    res.set_header("Cache-Control", "no-store");
    // Replacement characters for bytes that are not UTF-8 (a file name, a device's string).
    res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace), "application/json");
}

void send_error(httplib::Response& res, const HttpError& e) {
    send_json(res, {{"error", e.message}, {"status", e.status}}, e.status);
}

// "42" or "take-000042" from the URL; anything else (a path, "..", a number past 32 bits) is
// refused before it reaches a file name.
Expected<store::TakeId> take_id_at(const httplib::Request& req, std::size_t group) {
    const std::string text = req.matches.size() > group ? req.matches[static_cast<int>(group)].str() : "";
    const auto id = parse_take_id(text);
    if (!id) return make_error("'" + text + "' is not a take id (take-000001 or 1)");
    return *id;
}

json span_json(const std::optional<FrameSpan>& s) {
    return s ? json{{"ts", s->ts}, {"te", s->te}} : json(nullptr);
}

double round_to(double v, double step) { return std::round(v / step) * step; }

// P(u) of a curve on a grid of normalised time, for the page to draw over the take's own.
std::vector<double> sample_ease(const std::function<double(double)>& ease, int points) {
    std::vector<double> out;
    for (int k = 0; k <= points; ++k) out.push_back(round_to(ease(static_cast<double>(k) / points), 1e-6));
    return out;
}

std::optional<std::size_t> named_ease_index(const std::string& name) {
    const auto& all = named_eases();
    for (std::size_t i = 0; i < all.size(); ++i)
        if (all[i].name == name) return i;
    return std::nullopt;
}

// The curve part of the take view: what `easecam curve` prints, with what a graph editor
// draws (the fitted keys' Bezier handles, the nearest named eases sampled).
json curve_view(const DerivedCurve& d) {
    const std::vector<double> cum = cumulative(d.p);
    const CurveFigures fig = describe_curve(d.p);
    const CurveFit fit = fit_keys(cum, 0.002);  // `easecam curve`'s default tolerance
    json keys = json::array(), handles = json::array();
    for (const FitKey& k : fit.keys) keys.push_back({{"frame", k.frame}, {"P", k.value}, {"slope", k.slope}});
    for (std::size_t i = 0; i + 1 < fit.keys.size(); ++i) {
        const SpanHandles h = span_handles(fit.keys[i], fit.keys[i + 1]);
        handles.push_back({{"out_frame", h.out_frame}, {"out_value", h.out_value}, {"in_frame", h.in_frame},
                           {"in_value", h.in_value}});
    }
    constexpr int kEasePoints = 100;
    json eases = json::array();
    const std::vector<EaseMatch> matches = match_named_eases(cum);
    for (std::size_t i = 0; i < matches.size() && eases.size() < 3; ++i) {
        const auto index = named_ease_index(matches[i].name);
        if (!index) continue;
        eases.push_back({{"name", matches[i].name},
                         {"blender", matches[i].blender},
                         {"max_error", matches[i].max_error},
                         {"samples", sample_ease([&](double u) { return evaluate_named(*index, u); }, kEasePoints)}});
    }
    const EaseMatch bezier = fit_cubic_bezier(cum);
    json bezier_json = nullptr;
    if (bezier.bezier) {
        const CubicBezier b = *bezier.bezier;
        bezier_json = {{"css", css_text(b)}, {"max_error", bezier.max_error},
                       {"samples", sample_ease([&](double u) { return evaluate(b, u); }, kEasePoints)}};
    }
    return {{"fps", d.fps},
            {"frames", d.p.size()},
            {"p", d.p},
            {"cumulative", cum},
            {"figures", {{"shape", fig.shape}, {"peak_frame", fig.peak_frame}, {"peak", fig.peak},
                         {"centroid", fig.centroid}, {"half_time", fig.half_time}}},
            {"fit", {{"tolerance", fit.tolerance}, {"max_error", fit.max_error}, {"keys", keys}, {"handles", handles}}},
            {"named_eases", eases},
            {"cubic_bezier", bezier_json}};
}

std::vector<double> speeds_or_zero(const TakeInput& t) {
    std::vector<double> v;
    for (const auto& s : t.speed_px_per_frame) v.push_back(s.value_or(0.0));
    return v;
}

// Request bodies: a JSON object, or an error naming what is wrong with it.
Expected<json> body_object(const httplib::Request& req) {
    json j = json::parse(req.body, nullptr, false);
    if (j.is_discarded()) return make_error("the request body is not valid JSON");
    if (!j.is_object()) return make_error("the request body is not a JSON object");
    return j;
}

Expected<int> int_field(const json& j, const char* key) {
    if (!j.contains(key)) return make_error(std::string("'") + key + "' is missing");
    if (!j[key].is_number_integer()) return make_error(std::string("'") + key + "' is not a whole number");
    const auto v = j[key].get<int64_t>();
    if (v < INT32_MIN || v > INT32_MAX) return make_error(std::string("'") + key + "' is out of range");
    return static_cast<int>(v);
}

// A field that may be a string or a number ("--from 0,1,2" or 3): as the command line's text.
Expected<std::optional<std::string>> text_field(const json& j, const char* key) {
    if (!j.contains(key) || j[key].is_null()) return std::optional<std::string>{};
    const json& v = j[key];
    if (v.is_string()) return std::optional<std::string>{v.get<std::string>()};
    if (v.is_number()) return std::optional<std::string>{v.dump()};
    return make_error(std::string("'") + key + "' is neither text nor a number");
}

// The export form's fields, named as export's options (without the dashes).
Expected<ExportOptions> export_options_from(const json& j) {
    ExportOptions o;
    static const char* kKnown[] = {"format", "from", "to", "start", "axis", "channel", "keys", "tolerance", "node",
                                   "frames", "fps", "smooth", "retime", "ts", "te", "offset", "gesture",
                                   "ae_size", "maya_linear_unit"};
    for (const auto& [key, value] : j.items())
        if (std::find(std::begin(kKnown), std::end(kKnown), key) == std::end(kKnown))
            return make_error("unknown export option '" + key + "'");
    for (auto [key, target] : {std::pair{"format", &o.format}, std::pair{"from", &o.apply.from},
                               std::pair{"to", &o.apply.to}, std::pair{"channel", &o.apply.channel},
                               std::pair{"keys", &o.apply.keys}, std::pair{"node", &o.apply.node},
                               std::pair{"smooth", &o.choices.smooth}, std::pair{"retime", &o.choices.retime},
                               std::pair{"ae_size", &o.ae_size}, std::pair{"maya_linear_unit", &o.maya_linear_unit}}) {
        auto v = text_field(j, key);
        if (!v) return v.error();
        if (*v) *target = **v;
    }
    if (o.format.empty()) return make_error("'format' is missing");
    if (o.apply.from.empty() || o.apply.to.empty()) return make_error("'from' and 'to' are required");
    auto axis = text_field(j, "axis");
    if (!axis) return axis.error();
    if (*axis && !(*axis)->empty()) o.apply.axis = **axis;
    auto offset = text_field(j, "offset");
    if (!offset) return offset.error();
    if (*offset && !(*offset)->empty()) o.choices.offset = **offset;
    for (auto [key, target] : {std::pair{"start", &o.apply.start}, std::pair{"frames", &o.choices.frames},
                               std::pair{"ts", &o.choices.ts}, std::pair{"te", &o.choices.te},
                               std::pair{"gesture", &o.choices.gesture}}) {
        if (!j.contains(key) || j[key].is_null()) continue;
        auto v = int_field(j, key);
        if (!v) return v.error();
        *target = *v;
    }
    if (o.choices.frames && *o.choices.frames < 1) return make_error("'frames' must be at least 1");
    if (j.contains("tolerance") && !j["tolerance"].is_null()) {
        if (!j["tolerance"].is_number()) return make_error("'tolerance' is not a number");
        o.apply.tolerance = j["tolerance"].get<double>();
    }
    auto fps = text_field(j, "fps");
    if (!fps) return fps.error();
    if (*fps && !(*fps)->empty()) {
        auto rate = parse_frame_rate(**fps, "fps");
        if (!rate) return rate.error();
        o.choices.fps = *rate;
    }
    return o;
}

std::string content_type_for(const std::string& format) {
    if (format == "gltf") return "model/gltf+json";
    if (format == "glb") return "model/gltf-binary";
    if (format == "json") return "application/json";
    if (format == "csv") return "text/csv";
    return "text/plain; charset=utf-8";
}

int http_status(EditFailure failure) {
    switch (failure) {
        case EditFailure::bad_input: return 400;
        case EditFailure::not_found: return 404;
        case EditFailure::busy: return 409;  // another easecam (a pull) holds the library
        case EditFailure::none:
        case EditFailure::failed: break;
    }
    return 500;
}

json live_event_json(const LiveEvent& ev, double t_s) {
    const bool defined = ev.speed_q8 != protocol::kUndefinedSpeed;
    json j = {{"t_s", round_to(t_s, 0.001)}, {"seq", ev.seq}, {"state", protocol::device_state_name(ev.state)},
              {"frame", ev.frame}};
    j["take"] = ev.take_id ? json(ev.take_id) : json(nullptr);
    j["speed"] = defined ? json(static_cast<double>(ev.speed_q8) / algo::kOneQ8) : json(nullptr);
    j["marker"] = ev.has_marker() ? json{{"x", static_cast<double>(ev.marker_x_q8) / algo::kOneQ8},
                                         {"y", static_cast<double>(ev.marker_y_q8) / algo::kOneQ8}}
                                  : json(nullptr);
    j["reliable"] = ev.version >= 2 && defined ? json(ev.reliable_permille / 1000.0) : json(nullptr);
    return j;
}

}  // namespace

// The live view's link session: one thread that holds the appliance's port only while the page
// asks for it (another easecam, `pull` say, may use the port the rest of the time).
class LiveSession {
public:
    explicit LiveSession(LinkOptions link) : link_(std::move(link)) {}
    ~LiveSession() { stop(); }

    void start() {
        std::lock_guard lock(m_);
        if (thread_.joinable() && !done_) return;
        if (thread_.joinable()) thread_.join();
        stop_ = false;
        done_ = false;
        state_ = "connecting";
        error_.clear();
        picture_.reset();
        thread_ = std::thread([this] { loop(); });
    }

    void stop() {
        stop_ = true;
        std::thread t;
        {
            std::lock_guard lock(m_);
            t = std::move(thread_);
        }
        if (t.joinable()) t.join();
        std::lock_guard lock(m_);
        if (state_ != "error") state_ = "off";
    }

    json status(uint32_t since_seq) {
        std::lock_guard lock(m_);
        json events = json::array();
        for (const json& e : events_)
            if (e["seq"].get<uint32_t>() >= since_seq) events.push_back(e);
        return {{"state", state_}, {"error", error_.empty() ? json(nullptr) : json(error_)},
                {"port", port_.empty() ? json(nullptr) : json(port_)},
                {"missed", missed_},
                {"frame_size", width_ > 0 ? json{{"width", width_}, {"height", height_}} : json(nullptr)},
                {"picture", picture_ ? json{{"seq", picture_->seq}, {"take", picture_->take_id ? json(picture_->take_id) : json(nullptr)},
                                            {"frame", picture_->frame}, {"width", picture_->width},
                                            {"height", picture_->height}}
                                     : json(nullptr)},
                {"events", events}};
    }

    // The newest live picture, if one came in this session.
    std::optional<LivePictureEvent> picture() {
        std::lock_guard lock(m_);
        return picture_;
    }

private:
    void fail(const std::string& message) {
        std::lock_guard lock(m_);
        state_ = "error";
        error_ = message;
        done_ = true;
    }

    void loop() {
        auto c = connect_device(link_, "serve");
        if (!c) return fail(c.error().message);
        constexpr uint16_t kLeaseMs = 3000;
        if (auto s = c->client->subscribe(kLeaseMs); !s) return fail(c->port + ": " + s.error().message);
        int width = 0, height = 0;
        if (auto config = c->client->config()) {  // the camera's size, to draw the marker on
            for (const ConfigItem& item : *config) {
                if (item.key == "camera.width") width = std::atoi(item.value.c_str());
                if (item.key == "camera.height") height = std::atoi(item.value.c_str());
            }
        }
        {
            std::lock_guard lock(m_);
            state_ = "on";
            port_ = c->port;
            width_ = width;
            height_ = height;
        }
        using clock = std::chrono::steady_clock;
        const auto start = clock::now();
        auto renewed = start;
        std::optional<uint32_t> expected_seq;
        while (!stop_) {
            if (clock::now() - renewed > std::chrono::milliseconds(1000)) {  // keep the lease alive
                if (auto s = c->client->subscribe(kLeaseMs); !s) return fail(c->port + ": " + s.error().message);
                renewed = clock::now();
            }
            auto e = c->client->next_live(200);
            if (!e) return fail(c->port + ": " + e.error().message);
            if (auto picture = c->client->take_picture()) {
                std::lock_guard lock(m_);
                picture_ = std::move(picture);
            }
            if (!e->has_value()) continue;
            const LiveEvent& ev = **e;
            std::lock_guard lock(m_);
            if (expected_seq && ev.seq != *expected_seq) missed_ += ev.seq - *expected_seq;
            expected_seq = ev.seq + 1;
            events_.push_back(live_event_json(ev, std::chrono::duration<double>(clock::now() - start).count()));
            while (events_.size() > 200) events_.pop_front();
        }
        (void)c->client->subscribe(0);  // stop LIVE at once rather than at the end of the lease
        std::lock_guard lock(m_);
        done_ = true;
    }

    LinkOptions link_;
    std::mutex m_;
    std::thread thread_;
    std::atomic<bool> stop_{false};
    bool done_ = true;
    std::string state_ = "off";
    std::string error_;
    std::string port_;
    int width_ = 0, height_ = 0;
    uint32_t missed_ = 0;
    std::deque<json> events_;
    std::optional<LivePictureEvent> picture_;
};

struct WebServer::Impl {
    explicit Impl(ServeOptions o) : options(std::move(o)), live(options.link) {}

    ServeOptions options;
    httplib::Server server;
    int port = 0;
    std::atomic<bool> stop_requested{false};
    std::atomic<bool> running{false};  // run() is in (or about to enter) httplib's listen loop
    // Writes to the library (cut, remove) one at a time: the store's own lock is per open file
    // description, so two requests of this process would refuse each other rather than wait.
    std::mutex write_mutex;
    LiveSession live;

    // A read-only view of the library (no lock: `easecam pull` may run beside the page).
    Expected<store::TakeStore> open_library() const {
        store::StoreOptions o;
        o.read_only = true;
        return store::TakeStore::open(options.library, o);
    }

    Expected<store::StoredTake> read_take(store::TakeId id, HttpError& why) const {
        auto lib = open_library();
        if (!lib) {
            why = {404, "no library at " + options.library + " yet (easecam pull -L " + options.library + " fills it)"};
            return lib.error();
        }
        if (!lib->contains(id)) {
            why = {404, "the library " + options.library + " has no " + store::take_dir_name(id)};
            return make_error(why.message);
        }
        auto t = lib->read(id, store::Verify::kMetadata);
        if (!t) why = {500, t.error().message};
        return t;
    }

    void install_routes();
    void library(httplib::Response& res);
    void take_view(const httplib::Request& req, httplib::Response& res);
    void frame(const httplib::Request& req, httplib::Response& res);
    void cut(const httplib::Request& req, httplib::Response& res);
    void remove(const httplib::Request& req, httplib::Response& res);
    void compare(const httplib::Request& req, httplib::Response& res);
    void export_file(const httplib::Request& req, httplib::Response& res);
    void live_status(const httplib::Request& req, httplib::Response& res);
    void live_switch(const httplib::Request& req, httplib::Response& res);
    void live_picture(const httplib::Request& req, httplib::Response& res);
    // Checks every request before routing: Host (a DNS-rebinding page names another host), and
    // for changes a JSON body from this page (a cross-site form cannot send one).
    bool refuse_foreign(const httplib::Request& req, httplib::Response& res) const;
};

namespace {

// One row of the library view.
json library_row(const store::StoredTake& t) {
    const store::TakeMeta& m = t.meta;
    json row = {{"id", m.id},
                {"name", store::take_dir_name(m.id)},
                {"time", m.time_utc},
                {"frames", m.frames},
                {"width", m.width},
                {"height", m.height},
                {"rejected", m.rejected},
                {"has_frames", t.has_frames()}};
    const double fps = m.fps_den > 0 ? static_cast<double>(m.fps_num) / m.fps_den : 0;
    row["fps"] = fps;
    row["duration_s"] = fps > 0 ? m.frames / fps : 0.0;
    auto take = take_from_analysis(t.document, t.file_path(store::kAnalysisFile));
    if (!take) {
        row["error"] = take.error().message;
        return row;
    }
    const std::vector<double> speeds = speeds_or_zero(*take);
    row["segment"] = span_json(take->segment);
    row["move_s"] = take->segment && take->fps > 0 ? json(take->segment->frames() / take->fps) : json(nullptr);
    row["offset"] = take->offset_px_per_frame;
    row["gestures"] = take->gestures.size();
    row["peak_speed"] = speeds.empty() ? 0.0 : *std::max_element(speeds.begin(), speeds.end());
    row["sparkline"] = sparkline_bins(speeds, 48);
    return row;
}

}  // namespace

void WebServer::Impl::library(httplib::Response& res) {
    json out = {{"library", options.library}, {"takes", json::array()}};
    auto lib = open_library();
    out["exists"] = lib.ok();
    if (!lib) return send_json(res, out);
    auto ids = lib->list();
    if (!ids) return send_error(res, {500, ids.error().message});
    for (store::TakeId id : *ids) {
        auto t = lib->read(id, store::Verify::kMetadata);
        if (!t) {
            // A damaged take is listed with what is wrong, not left out: it is still there.
            out["takes"].push_back({{"id", id}, {"name", store::take_dir_name(id)}, {"error", t.error().message}});
            continue;
        }
        out["takes"].push_back(library_row(*t));
    }
    send_json(res, out);
}

void WebServer::Impl::take_view(const httplib::Request& req, httplib::Response& res) {
    auto id = take_id_at(req, 1);
    if (!id) return send_error(res, {400, id.error().message});
    HttpError why;
    auto t = read_take(*id, why);
    if (!t) return send_error(res, why);
    const json& doc = t->document;
    auto take = take_from_analysis(doc, t->file_path(store::kAnalysisFile));
    if (!take) return send_error(res, {500, take.error().message});
    json out = library_row(*t);
    out["speed"] = doc.value("speed", json::array());
    out["marker"] = doc.value("marker", json::array());
    out["window"] = doc.value("window", json(nullptr));
    out["gestures"] = json::array();
    for (const FrameSpan& g : take->gestures) out["gestures"].push_back(span_json(g));
    out["timing"] = take->timing;
    out["take"] = doc.value("take", json(nullptr));
    auto derived = derive_curve(*take, CurveChoices{});
    if (derived) out["curve"] = curve_view(*derived);
    else out["curve_error"] = derived.error().message;
    send_json(res, out);
}

void WebServer::Impl::frame(const httplib::Request& req, httplib::Response& res) {
    auto id = take_id_at(req, 1);
    if (!id) return send_error(res, {400, id.error().message});
    const std::string index_text = req.matches[2].str();
    if (index_text.empty() || index_text.size() > 9 || !std::all_of(index_text.begin(), index_text.end(), ::isdigit))
        return send_error(res, {400, "'" + index_text + "' is not a frame number"});
    const int64_t index = std::stoll(index_text);
    HttpError why;
    auto t = read_take(*id, why);
    if (!t) return send_error(res, why);
    if (!t->has_frames())
        return send_error(res, {404, store::take_dir_name(*id) + " was pulled without its frames (easecam pull --frames)"});
    auto reader = media::Y4mReader::open(t->file_path(store::kFramesFile));
    if (!reader) return send_error(res, {500, reader.error().message});
    if (index >= t->meta.frames)
        return send_error(res, {404, store::take_dir_name(*id) + " has frames 0.." + std::to_string(t->meta.frames - 1) +
                                         ", not " + index_text});
    if (Status s = reader->seek(index); !s) return send_error(res, {500, s.error().message});
    std::string luma(reader->info().luma_bytes(), '\0');
    auto got = reader->read_frame({reinterpret_cast<uint8_t*>(luma.data()), luma.size()});
    if (!got) return send_error(res, {500, got.error().message});
    if (!*got) return send_error(res, {404, "frame " + index_text + " is past the end of frames.y4m"});
    // Raw 8-bit luma, row by row: the page paints it on a canvas (no image codec needed here).
    res.set_header("X-Width", std::to_string(reader->info().width));
    res.set_header("X-Height", std::to_string(reader->info().height));
    res.set_header("Cache-Control", "no-store");
    res.set_content(luma, "application/octet-stream");
}

void WebServer::Impl::cut(const httplib::Request& req, httplib::Response& res) {
    auto id = take_id_at(req, 1);
    if (!id) return send_error(res, {400, id.error().message});
    auto body = body_object(req);
    if (!body) return send_error(res, {400, body.error().message});
    auto ts = int_field(*body, "ts");
    if (!ts) return send_error(res, {400, ts.error().message});
    auto te = int_field(*body, "te");
    if (!te) return send_error(res, {400, te.error().message});
    std::lock_guard lock(write_mutex);
    HttpError why;
    if (auto t = read_take(*id, why); !t) return send_error(res, why);
    EditFailure failure = EditFailure::none;
    auto cut = cut_take(options.library, *id, FrameSpan{*ts, *te}, &failure);
    if (!cut) return send_error(res, {http_status(failure), cut.error().message});
    send_json(res, {{"id", *id}, {"before", span_json(cut->before)}, {"segment", span_json(cut->after)},
                    {"timing", cut->timing}});
}

void WebServer::Impl::remove(const httplib::Request& req, httplib::Response& res) {
    auto id = take_id_at(req, 1);
    if (!id) return send_error(res, {400, id.error().message});
    std::lock_guard lock(write_mutex);
    HttpError why;
    if (auto t = read_take(*id, why); !t && why.status == 404) return send_error(res, why);
    EditFailure failure = EditFailure::none;
    if (Status s = remove_take(options.library, *id, &failure); !s)
        return send_error(res, {http_status(failure), s.error().message});
    send_json(res, {{"removed", *id}, {"name", store::take_dir_name(*id)}});
}

void WebServer::Impl::compare(const httplib::Request& req, httplib::Response& res) {
    const std::string list = req.get_param_value("ids");
    std::vector<store::TakeId> ids;
    std::size_t start = 0;
    while (start <= list.size() && !list.empty()) {
        const std::size_t comma = std::min(list.find(',', start), list.size());
        const std::string item = list.substr(start, comma - start);
        const auto id = parse_take_id(item);
        if (!id) return send_error(res, {400, "'" + item + "' is not a take id (take-000001 or 1)"});
        if (std::find(ids.begin(), ids.end(), *id) == ids.end()) ids.push_back(*id);
        start = comma + 1;
    }
    if (ids.size() < 2 || ids.size() > 4) return send_error(res, {400, "compare takes two to four different takes (?ids=1,2)"});
    json curves = json::array();
    std::vector<TimingCurve> timing;
    for (store::TakeId id : ids) {
        HttpError why;
        auto t = read_take(id, why);
        if (!t) return send_error(res, why);
        auto take = take_from_analysis(t->document, t->file_path(store::kAnalysisFile));
        if (!take) return send_error(res, {500, take.error().message});
        auto d = derive_curve(*take, CurveChoices{});
        if (!d) return send_error(res, {400, store::take_dir_name(id) + ": " + d.error().message});
        curves.push_back({{"id", id}, {"name", store::take_dir_name(id)}, {"fps", d->fps}, {"frames", d->p.size()},
                          {"p", d->p}, {"cumulative", cumulative(d->p)}});
        timing.push_back(d->p);
    }
    json pairs = json::array();
    for (std::size_t a = 0; a < ids.size(); ++a)
        for (std::size_t b = a + 1; b < ids.size(); ++b) {
            // `easecam compare A B`'s default alignment (the paper's rule), B the reference.
            auto c = compare_curves(timing[a], timing[b], Alignment::automatic);
            json pair = {{"a", ids[a]}, {"b", ids[b]}};
            if (c) pair.update({{"r", c->r}, {"alignment", to_string(c->alignment)}, {"why", c->why}});
            else pair.update({{"r", nullptr}, {"error", c.error().message}});
            pairs.push_back(pair);
        }
    send_json(res, {{"curves", curves}, {"pairs", pairs}});
}

void WebServer::Impl::export_file(const httplib::Request& req, httplib::Response& res) {
    auto id = take_id_at(req, 1);
    if (!id) return send_error(res, {400, id.error().message});
    auto body = body_object(req);
    if (!body) return send_error(res, {400, body.error().message});
    auto chosen = export_options_from(*body);
    if (!chosen) return send_error(res, {400, chosen.error().message});
    HttpError why;
    auto t = read_take(*id, why);
    if (!t) return send_error(res, why);
    auto take = take_from_analysis(t->document, t->file_path(store::kAnalysisFile));
    if (!take) return send_error(res, {500, take.error().message});
    auto rendered = render_take_export(*take, *chosen);
    if (!rendered) return send_error(res, {400, rendered.error().message});
    const std::string name = store::take_dir_name(*id) + rendered->format->extension;
    res.set_header("Content-Disposition", "attachment; filename=\"" + name + "\"");
    res.set_header("X-Easecam-Warnings", json(rendered->warnings).dump(-1, ' ', true));
    res.set_header("Cache-Control", "no-store");
    res.set_content(rendered->bytes, content_type_for(rendered->format->name));
}

void WebServer::Impl::live_status(const httplib::Request& req, httplib::Response& res) {
    const std::string since = req.get_param_value("since");
    uint32_t since_seq = 0;
    if (!since.empty()) {
        if (since.size() > 10 || !std::all_of(since.begin(), since.end(), ::isdigit))
            return send_error(res, {400, "'since' is not a sequence number"});
        since_seq = static_cast<uint32_t>(std::min<unsigned long long>(std::stoull(since), UINT32_MAX));
    }
    send_json(res, live.status(since_seq));
}

void WebServer::Impl::live_picture(const httplib::Request&, httplib::Response& res) {
    const std::optional<LivePictureEvent> p = live.picture();
    if (!p)
        return send_error(res, {404, "no live picture yet (connect to an appliance whose protocol has them: version " +
                                         std::to_string(protocol::kLivePictureVersion) + " on)"});
    // Raw 8-bit luma as a take's frame route sends it, so the page paints both the same way.
    res.set_header("X-Width", std::to_string(p->width));
    res.set_header("X-Height", std::to_string(p->height));
    res.set_header("X-Seq", std::to_string(p->seq));
    res.set_header("X-Frame", std::to_string(p->frame));
    res.set_header("Cache-Control", "no-store");
    res.set_content(std::string(p->luma.begin(), p->luma.end()), "application/octet-stream");
}

void WebServer::Impl::live_switch(const httplib::Request& req, httplib::Response& res) {
    auto body = body_object(req);
    if (!body) return send_error(res, {400, body.error().message});
    if (!body->contains("on") || !(*body)["on"].is_boolean())
        return send_error(res, {400, "'on' must be true or false"});
    if ((*body)["on"].get<bool>()) live.start();
    else live.stop();
    send_json(res, live.status(0));
}

bool WebServer::Impl::refuse_foreign(const httplib::Request& req, httplib::Response& res) const {
    const std::string host = req.get_header_value("Host");
    const std::string suffix = ":" + std::to_string(port);
    if (host != "127.0.0.1" + suffix && host != "localhost" + suffix) {
        send_error(res, {403, "this server answers only pages of http://127.0.0.1" + suffix + "/ (Host was '" + host + "')"});
        return true;
    }
    if (req.method == "GET" || req.method == "HEAD") return false;
    const std::string origin = req.get_header_value("Origin");
    if (!origin.empty() && origin != "http://" + host) {
        send_error(res, {403, "a change from another site's page (Origin '" + origin + "') is refused"});
        return true;
    }
    if (req.method == "POST" && req.get_header_value("Content-Type").rfind("application/json", 0) != 0) {
        send_error(res, {415, "changes are sent as JSON (Content-Type: application/json)"});
        return true;
    }
    return false;
}

void WebServer::Impl::install_routes() {
    using httplib::Request;
    using httplib::Response;
    server.set_payload_max_length(options.max_body_bytes);
    // SO_REUSEADDR only: httplib's default adds SO_REUSEPORT, with which a second server (any
    // program of this user) could bind the same port and take a share of the page's requests.
    server.set_socket_options([](socket_t sock) {
        int yes = 1;
        ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    });
    const int threads = std::max(1, options.threads);
    server.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
    server.set_pre_routing_handler([this](const Request& req, Response& res) {
        return refuse_foreign(req, res) ? httplib::Server::HandlerResponse::Handled
                                        : httplib::Server::HandlerResponse::Unhandled;
    });
    // httplib's own refusals (no route, body too large, bad request line) as JSON too.
    server.set_error_handler(httplib::Server::HandlerWithResponse([this](const Request&, Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        std::string message = "no such page or API route";
        if (res.status == 413)
            message = "the request body is larger than " + std::to_string(options.max_body_bytes) + " bytes";
        else if (res.status != 404)
            message = "the request was refused (HTTP " + std::to_string(res.status) + ")";
        send_error(res, {res.status, message});
        return httplib::Server::HandlerResponse::Handled;
    }));
    server.set_exception_handler([](const Request&, Response& res, std::exception_ptr ep) {
        std::string what = "unknown error";
        try {
            if (ep) std::rethrow_exception(ep);
        } catch (const std::exception& e) {
            what = e.what();
        } catch (...) {
        }
        send_error(res, {500, "internal error: " + what});
    });
    const auto asset = [](const std::string& path) {
        return [path](const Request&, Response& res) {
            const WebAsset* a = find_web_asset(path);
            if (!a) return send_error(res, {404, "no page " + path});
            res.set_header("Cache-Control", "no-cache");
            res.set_header("Content-Security-Policy",
                           "default-src 'self'; img-src 'self' data: blob:; style-src 'self'; script-src 'self'");
            res.set_header("X-Content-Type-Options", "nosniff");
            res.set_content(std::string(a->bytes), std::string(a->content_type));
        };
    };
    server.Get("/", asset("/index.html"));
    for (const char* path : {"/index.html", "/app.js", "/style.css"}) server.Get(path, asset(path));
    server.Get("/api/library", [this](const Request&, Response& res) { library(res); });
    server.Get(R"(/api/takes/([^/]+))", [this](const Request& req, Response& res) { take_view(req, res); });
    server.Get(R"(/api/takes/([^/]+)/frames/([^/]+))", [this](const Request& req, Response& res) { frame(req, res); });
    server.Post(R"(/api/takes/([^/]+)/cut)", [this](const Request& req, Response& res) { cut(req, res); });
    server.Post(R"(/api/takes/([^/]+)/export)", [this](const Request& req, Response& res) { export_file(req, res); });
    server.Delete(R"(/api/takes/([^/]+))", [this](const Request& req, Response& res) { remove(req, res); });
    server.Get("/api/compare", [this](const Request& req, Response& res) { compare(req, res); });
    server.Get("/api/formats", [](const Request&, Response& res) {
        json out = json::array();
        for (const ExportFormat& f : export_formats())
            out.push_back({{"name", f.name}, {"extension", f.extension}, {"description", f.description},
                           {"fitted_keys", f.fitted_keys}, {"eased_keys", f.eased_handles.has_value()},
                           {"default_start", default_start_frame(f.name)}});
        send_json(res, out);
    });
    server.Get("/api/live", [this](const Request& req, Response& res) { live_status(req, res); });
    server.Post("/api/live", [this](const Request& req, Response& res) { live_switch(req, res); });
    server.Get("/api/live/picture", [this](const Request& req, Response& res) { live_picture(req, res); });
}

WebServer::WebServer(ServeOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
    impl_->install_routes();
}

WebServer::~WebServer() {
    stop();
    impl_->live.stop();
}

Expected<int> WebServer::bind(int port) {
    if (port < 0 || port > 65535) return make_error("--port-http " + std::to_string(port) + " is not a TCP port (0..65535)");
    // Loopback only: the library and the appliance are the operator's, not the network's.
    if (port == 0) {
        impl_->port = impl_->server.bind_to_any_port("127.0.0.1");
        if (impl_->port <= 0) return make_error("cannot listen on 127.0.0.1: " + std::string(std::strerror(errno)));
    } else {
        if (!impl_->server.bind_to_port("127.0.0.1", port))
            return make_error("cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(errno) +
                              " (another program may use it; try --port-http 0)");
        impl_->port = port;
    }
    return impl_->port;
}

Status WebServer::run() {
    if (impl_->port <= 0) return make_error("the server is not bound to a port");
    impl_->running = true;
    const bool served = impl_->stop_requested || impl_->server.listen_after_bind();
    impl_->running = false;
    if (!served) return make_error("the server on " + address() + " stopped: " + std::strerror(errno));
    return {};
}

void WebServer::stop() {
    impl_->stop_requested = true;
    // httplib's stop() does nothing before its loop runs: wait for the loop when run() is
    // about to enter it, so a stop never gets lost.
    while (impl_->running && !impl_->server.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    impl_->server.stop();
}

std::string WebServer::address() const { return "http://127.0.0.1:" + std::to_string(impl_->port) + "/"; }

}  // namespace easecam::host
