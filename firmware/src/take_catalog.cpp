#include "take_catalog.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "easecam/algo/analysis.h"

namespace easecam::firmware {

namespace proto = easecam::protocol;

struct StoreCatalog::Entry {
    CatalogTake take;
    std::string time_utc;
    std::vector<std::string> names;   // file names, manifest order
    std::vector<std::string> paths;   // where each file is (StoredTake::file_path)
    std::vector<proto::FileEntry> files;
    std::string manifest_path;
    struct timespec manifest_mtime {};
    off_t manifest_size = 0;
    ino_t manifest_ino = 0;
    std::vector<int32_t> speed;   // kUndefinedSpeed where undefined
    std::vector<int32_t> marker;  // x, y per frame
    std::vector<int32_t> timing;
};

namespace {

bool same_stat(const struct stat& st, const timespec& mtime, off_t size, ino_t ino) {
    return st.st_mtim.tv_sec == mtime.tv_sec && st.st_mtim.tv_nsec == mtime.tv_nsec && st.st_size == size &&
           st.st_ino == ino;
}

}  // namespace

std::size_t make_sparkline(std::span<const int32_t> speed_q8, int32_t peak_q8, std::span<uint8_t> out) {
    const std::size_t bins = std::min(out.size(), speed_q8.size());
    for (std::size_t b = 0; b < bins; ++b) {
        const std::size_t from = b * speed_q8.size() / bins;
        const std::size_t to = (b + 1) * speed_q8.size() / bins;
        int32_t top = 0;
        for (std::size_t t = from; t < to; ++t)
            if (speed_q8[t] != proto::kUndefinedSpeed) top = std::max(top, speed_q8[t]);
        out[b] = peak_q8 > 0 ? static_cast<uint8_t>(int64_t(top) * 255 / peak_q8) : 0;
    }
    return bins;
}

StoreCatalog::StoreCatalog(store::TakeStore& store)
    : store_(store), scratch_(std::make_unique<algo::TakeAnalysis>()) {}

StoreCatalog::~StoreCatalog() = default;

Expected<std::unique_ptr<StoreCatalog::Entry>> StoreCatalog::load(store::TakeId id) {
    auto stored = store_.read(id, store::Verify::kMetadata);
    if (!stored) return stored.error();
    algo::TakeAnalysis& a = *scratch_;
    if (Status s = store::analysis_from_json(stored->document, a); !s)
        return make_error(stored->dir + "/analysis.json: " + s.error().message);
    auto e = std::make_unique<Entry>();
    const store::TakeMeta& meta = stored->meta;
    e->time_utc = meta.time_utc;
    e->manifest_path = stored->dir + "/" + std::string(store::kManifestFile);
    struct stat st {};
    if (::stat(e->manifest_path.c_str(), &st) == 0) {
        e->manifest_mtime = st.st_mtim;
        e->manifest_size = st.st_size;
        e->manifest_ino = st.st_ino;
    }
    for (const store::ManifestEntry& f : stored->manifest.files) {
        e->names.push_back(f.name);
        e->paths.push_back(stored->file_path(f.name));
    }
    for (std::size_t i = 0; i < e->names.size(); ++i)
        e->files.push_back({e->names[i], stored->manifest.files[i].size, stored->manifest.files[i].crc32});

    const auto frames = static_cast<std::size_t>(a.frames);
    int32_t peak = 0;
    e->speed.resize(frames);
    e->marker.resize(2 * frames);
    for (std::size_t t = 0; t < frames; ++t) {
        e->speed[t] = a.speed_valid[t] ? a.speed_q8[t] : proto::kUndefinedSpeed;
        if (a.speed_valid[t]) peak = std::max(peak, a.speed_q8[t]);
        e->marker[2 * t] = a.marker[t].x_q8;
        e->marker[2 * t + 1] = a.marker[t].y_q8;
    }
    e->timing.assign(a.timing_q30.begin(), a.timing_q30.begin() + a.timing_count);

    proto::TakeSummary& s = e->take.summary;
    s.id = id;
    s.time_utc = e->time_utc;
    s.frames = static_cast<uint32_t>(meta.frames);
    s.duration_ms = meta.fps_num > 0
                        ? static_cast<uint32_t>(int64_t(meta.frames) * 1000 * meta.fps_den / meta.fps_num)
                        : 0;
    s.dropped_frames = static_cast<uint32_t>(meta.drops);
    s.flags = static_cast<uint8_t>((meta.rejected ? proto::kTakeRejected : 0) |
                                   (a.segment_found ? proto::kTakeSegmentFound : 0) |
                                   (stored->has_frames() ? proto::kTakeFramesStored : 0));
    s.width = static_cast<uint16_t>(meta.width);
    s.height = static_cast<uint16_t>(meta.height);
    s.fps_num = static_cast<uint16_t>(meta.fps_num);
    s.fps_den = static_cast<uint16_t>(meta.fps_den);
    s.offset_q8 = a.offset_q8;
    s.segment_ts = a.segment_found ? a.segment.ts : 0;
    s.segment_te = a.segment_found ? a.segment.te : 0;
    s.peak_speed_q8 = peak;
    s.spark_count = static_cast<uint8_t>(make_sparkline(e->speed, peak, s.spark));
    e->take.timing_count = static_cast<uint32_t>(a.timing_count);
    e->take.gesture_count = static_cast<uint32_t>(a.gesture_count);
    e->take.analysis_flags = static_cast<uint8_t>((a.offset_automatic ? proto::kOffsetAutomatic : 0) |
                                                  (a.marker_automatic ? proto::kMarkerAutomatic : 0));
    e->take.marker_frame = a.marker_frame;
    e->take.files = e->files;
    return e;
}

Status StoreCatalog::refresh() {
    auto ids = store_.list();
    if (!ids) return ids.error();
    std::vector<std::unique_ptr<Entry>> next;
    problems_.clear();
    std::size_t old = 0;  // both lists ascend: walk them together
    for (store::TakeId id : ids.value()) {
        while (old < entries_.size() && entries_[old]->take.summary.id < id) ++old;
        if (old < entries_.size() && entries_[old]->take.summary.id == id) {
            Entry& e = *entries_[old];
            struct stat st {};
            if (::stat(e.manifest_path.c_str(), &st) == 0 &&
                same_stat(st, e.manifest_mtime, e.manifest_size, e.manifest_ino)) {
                next.push_back(std::move(entries_[old++]));
                continue;
            }
        }
        auto loaded = load(id);
        if (!loaded) {
            problems_.push_back(loaded.error().message);
            continue;
        }
        next.push_back(std::move(loaded.value()));
    }
    open_fd_.reset();  // a reloaded take may have new paths: never reuse a descriptor across a refresh
    entries_ = std::move(next);
    refresh_space();
    return {};
}

void StoreCatalog::refresh_space() {
    auto space = store_.space();
    if (space) space_ = {space->used_bytes, space->available_bytes};
}

StorageSpace StoreCatalog::space() const {
    auto space = store_.space();
    return space ? StorageSpace{space->used_bytes, space->available_bytes} : space_;
}

uint32_t StoreCatalog::take_count() const { return static_cast<uint32_t>(entries_.size()); }

const CatalogTake* StoreCatalog::take_at(uint32_t index) const {
    return index < entries_.size() ? &entries_[index]->take : nullptr;
}

StoreCatalog::Entry* StoreCatalog::entry(uint32_t id) const {
    auto it = std::lower_bound(entries_.begin(), entries_.end(), id,
                               [](const auto& p, uint32_t v) { return p->take.summary.id < v; });
    return it != entries_.end() && (*it)->take.summary.id == id ? it->get() : nullptr;
}

const CatalogTake* StoreCatalog::find(uint32_t id) const {
    const Entry* e = entry(id);
    return e ? &e->take : nullptr;
}

bool StoreCatalog::series(uint32_t id, proto::SeriesKind kind, std::span<const int32_t>& values) const {
    const Entry* e = entry(id);
    if (!e) return false;
    switch (kind) {
        case proto::SeriesKind::kSpeed: values = e->speed; return true;
        case proto::SeriesKind::kMarker: values = e->marker; return true;
        case proto::SeriesKind::kTiming: values = e->timing; return true;
    }
    return false;
}

proto::ErrorCode StoreCatalog::read_file(uint32_t id, std::string_view name, uint64_t offset,
                                         std::span<uint8_t> out, uint64_t& total, std::size_t& got,
                                         ErrorText& why) {
    got = 0;
    Entry* e = entry(id);
    if (!e) {
        why.set("no take %u on the device", unsigned(id));
        return proto::ErrorCode::kNotFound;
    }
    std::size_t index = e->names.size();
    for (std::size_t i = 0; i < e->names.size(); ++i)
        if (e->names[i] == name) index = i;
    if (index == e->names.size()) {
        why.set("take %u has no file '%.*s'", unsigned(id), int(name.size()), name.data());
        return proto::ErrorCode::kNotFound;
    }
    total = e->files[index].size;
    if (offset >= total) return proto::ErrorCode::kOk;  // at the end: no bytes (past it: caller says)
    if (!open_fd_ || open_id_ != id || open_file_ != index) {
        open_fd_ = UniqueFd(::open(e->paths[index].c_str(), O_RDONLY | O_CLOEXEC));
        if (!open_fd_) {
            why.set("cannot open %s: %s", e->paths[index].c_str(), std::strerror(errno));
            return proto::ErrorCode::kIoError;
        }
        open_id_ = id;
        open_file_ = index;
    }
    const std::size_t want = static_cast<std::size_t>(std::min<uint64_t>(out.size(), total - offset));
    while (got < want) {
        const ssize_t n = ::pread(open_fd_.get(), out.data() + got, want - got, static_cast<off_t>(offset + got));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            why.set("cannot read %s at %llu: %s", e->paths[index].c_str(),
                    static_cast<unsigned long long>(offset + got), n == 0 ? "file shorter than its manifest" : std::strerror(errno));
            open_fd_.reset();
            return proto::ErrorCode::kIoError;
        }
        got += static_cast<std::size_t>(n);
    }
    return proto::ErrorCode::kOk;
}

proto::ErrorCode StoreCatalog::remove(uint32_t id, ErrorText& why) {
    if (!entry(id)) {
        why.set("no take %u on the device", unsigned(id));
        return proto::ErrorCode::kNotFound;
    }
    if (Status s = store_.remove(id); !s) {
        why.set("%s", s.error().message.c_str());
        return proto::ErrorCode::kIoError;
    }
    if (Status s = refresh(); !s) {
        why.set("%s", s.error().message.c_str());
        return proto::ErrorCode::kIoError;
    }
    return proto::ErrorCode::kOk;
}

}  // namespace easecam::firmware
