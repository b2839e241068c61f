// A take being written: frames streamed, other files whole or in pieces, then the commit
// (MANIFEST, fsyncs, one rename into takes/; docs/take-store.md).
#include "easecam/common/take_writer.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>

#include "easecam/common/fd.h"
#include "easecam/common/io_fault.h"
#include "easecam/common/take_manifest.h"
#include "take_files.h"

namespace easecam::store {

using namespace detail;

namespace {

Status sync_path(const std::string& path) {
    UniqueFd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
    if (!fd) return errno_error("cannot open", path);
    return sync_file(fd.get(), path);
}

}  // namespace

TakeWriter::TakeWriter(TakeWriter&& o) noexcept
    : used_bytes_(std::move(o.used_bytes_)), id_(o.id_), tmp_dir_(std::move(o.tmp_dir_)), final_dir_(std::move(o.final_dir_)),
      takes_dir_(std::move(o.takes_dir_)), reserve_bytes_(o.reserve_bytes_),
      bytes_written_(o.bytes_written_), frame_bytes_(o.frame_bytes_),
      frames_written_(o.frames_written_), frames_(std::move(o.frames_)),
      frames_finished_(o.frames_finished_), done_(o.done_) {
    o.done_ = true;
}

TakeWriter& TakeWriter::operator=(TakeWriter&& o) noexcept {
    if (this != &o) {
        abandon();
        used_bytes_ = std::move(o.used_bytes_);
        id_ = o.id_;
        tmp_dir_ = std::move(o.tmp_dir_);
        final_dir_ = std::move(o.final_dir_);
        takes_dir_ = std::move(o.takes_dir_);
        reserve_bytes_ = o.reserve_bytes_;
        bytes_written_ = o.bytes_written_;
        frame_bytes_ = o.frame_bytes_;
        frames_written_ = o.frames_written_;
        frames_ = std::move(o.frames_);
        frames_finished_ = o.frames_finished_;
        done_ = o.done_;
        o.done_ = true;
    }
    return *this;
}

TakeWriter::~TakeWriter() { abandon(); }

void TakeWriter::abandon() {
    if (done_) return;
    done_ = true;
    frames_.reset();
    (void)remove_tree(tmp_dir_);
    settle(path_bytes(tmp_dir_));  // 0 unless the removal failed (repair finishes it at the next open)
}

void TakeWriter::settle(uint64_t on_disk_bytes) {
    if (!used_bytes_) return;
    used_bytes_->fetch_add(on_disk_bytes - bytes_written_);  // modular: less on disk subtracts
    used_bytes_.reset();
}

Status TakeWriter::charge(uint64_t bytes) {
    if (reserve_bytes_ > 0 && bytes_written_ + bytes > reserve_bytes_)
        return make_error(take_dir_name(id_) + ": the take has used up its reserved " +
                          megabytes(reserve_bytes_));
    bytes_written_ += bytes;
    if (used_bytes_) used_bytes_->fetch_add(bytes);  // counted as written until the take settles
    return {};
}

std::string TakeWriter::frames_path() const { return join(tmp_dir_, kFramesFile); }

Status TakeWriter::start_frames(const media::Y4mInfo& info) {
    if (done_) return make_error("take writer is spent");
    if (frames_ || path_exists(frames_path())) return make_error(frames_path() + " exists already");
    auto w = media::Y4mWriter::create(frames_path(), info);
    if (!w) return w.error();
    frames_.emplace(std::move(w.value()));
    frame_bytes_ = 6 + frames_->info().luma_bytes() + frames_->info().chroma_bytes();
    return charge(64);  // the stream header
}

Status TakeWriter::write_frame(std::span<const uint8_t> luma) {
    if (!frames_ || frames_finished_) return make_error("take writer: frames are not open");
    if (Status s = charge(frame_bytes_); !s) return s;
    if (Status s = frames_->write_frame(luma); !s) return s;
    ++frames_written_;
    return {};
}

Status TakeWriter::finish_frames() {
    if (!frames_) return make_error("take writer: no frames were started");
    if (frames_finished_) return {};
    frames_finished_ = true;
    return frames_->close(/*sync=*/true);
}

Status TakeWriter::write_file(std::string_view name, std::string_view bytes) {
    return put_file(name, bytes, O_TRUNC);
}

Status TakeWriter::append_file(std::string_view name, std::string_view bytes) {
    return put_file(name, bytes, O_APPEND);
}

Status TakeWriter::put_file(std::string_view name, std::string_view bytes, int open_flag) {
    if (done_) return make_error("take writer is spent");
    if (!valid_file_name(name) || name == kManifestFile || (frames_ && name == kFramesFile))
        return make_error("cannot store a file named '" + std::string(name) + "' in a take");
    if (Status s = charge(bytes.size()); !s) return s;
    const std::string path = join(tmp_dir_, name);
    UniqueFd fd(create_file(path, open_flag));
    if (!fd) return errno_error(open_flag == O_APPEND ? "cannot open" : "cannot create", path);
    return write_all(fd.get(), bytes, path);
}

Expected<TakeId> TakeWriter::commit() {
    if (done_) return make_error("take writer is spent");
    if (frames_ && !frames_finished_)
        if (Status s = finish_frames(); !s) return s.error();
    Manifest manifest;
    manifest.id = id_;
    for (const std::string& name : dir_names(tmp_dir_)) {
        if (name == kManifestFile) continue;
        if (!valid_file_name(name)) return make_error(join(tmp_dir_, name) + ": not a take file name");
        const std::string path = join(tmp_dir_, name);
        auto e = checksum_file(path, name);
        if (!e) return e.error();
        if (Status s = sync_path(path); !s) return s.error();
        manifest.files.push_back(std::move(e.value()));
    }
    if (!manifest.find(kAnalysisFile))
        return make_error(take_dir_name(id_) + ": cannot commit a take without analysis.json");
    {
        const std::string path = join(tmp_dir_, kManifestFile);
        UniqueFd fd(create_file(path, O_TRUNC));
        if (!fd) return errno_error("cannot create", path);
        if (Status s = write_all(fd.get(), format_manifest(manifest), path); !s) return s.error();
        if (Status s = sync_file(fd.get(), path); !s) return s.error();
    }
    if (Status s = fsync_dir(tmp_dir_); !s) return s.error();
    // The commit point: one rename moves the complete folder into takes/.
    if (!io_fault::proceed(io_fault::Op::kRename, final_dir_.c_str()) ||
        ::rename(tmp_dir_.c_str(), final_dir_.c_str()) != 0)
        return errno_error("cannot commit take into", final_dir_);
    done_ = true;
    settle(path_bytes(final_dir_));
    if (Status s = fsync_dir(takes_dir_); !s) return s.error();
    const std::size_t slash = tmp_dir_.find_last_of('/');
    if (Status s = fsync_dir(tmp_dir_.substr(0, slash)); !s) return s.error();
    return id_;
}

}  // namespace easecam::store
