#include "take_library.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <set>

#include "easecam/common/fd.h"
#include "library_edit.h"

namespace easecam::host {

namespace fs = std::filesystem;
namespace proto = easecam::protocol;

namespace {

constexpr uint16_t kMinChunk = 128;
constexpr int kChunkWindow = 16;

std::string take_name(uint32_t id) { return store::take_dir_name(id); }

}  // namespace

Expected<TakeLibrary> TakeLibrary::open(const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) return make_error("cannot create the library '" + dir + "': " + ec.message());
    auto s = store::TakeStore::open(dir, {});
    if (!s) return make_error("library: " + s.error().message);  // the store's messages name the folder
    return TakeLibrary(dir, std::move(s.value()));
}

std::string TakeLibrary::partial_dir(uint32_t id) const { return dir_ + "/partial/" + take_name(id); }

LocalCheck TakeLibrary::check(const TakeDetails& remote, bool want_frames) const {
    LocalCheck c;
    auto wanted = [&](const RemoteFile& f) { return want_frames || f.name != store::kFramesFile; };
    if (!store_.contains(remote.row.id())) {
        c.state = LocalCheck::State::kMissing;
        for (const auto& f : remote.files)
            if (wanted(f)) c.fetch.push_back(f.name);
        return c;
    }
    auto local = store_.read(remote.row.id(), store::Verify::kAll);
    if (!local) {
        c.state = LocalCheck::State::kCorrupt;
        c.why = local.error().message;
        for (const auto& f : remote.files)
            if (wanted(f)) c.fetch.push_back(f.name);
        return c;
    }
    if (local->meta.time_utc != remote.row.time_utc) {
        c.state = LocalCheck::State::kDifferentTake;
        c.why = "the library's " + take_name(remote.row.id()) + " was recorded at " + local->meta.time_utc +
                ", the device's at " + remote.row.time_utc + " (another appliance?)";
        return c;
    }
    for (const auto& f : remote.files) {
        const store::ManifestEntry* mine = local->manifest.find(f.name);
        // a file the local copy holds is kept in step even when not asked for (frames pulled before)
        if (!mine && !wanted(f)) continue;
        // A take re-cut in the library (easecam cut) keeps its analysis while the device's is the
        // one it was cut from.
        if (mine && f.name == store::kAnalysisFile && is_recorded_analysis(local->document, f.size, f.crc32)) continue;
        if (!mine || mine->size != f.size || mine->crc32 != f.crc32) c.fetch.push_back(f.name);
    }
    c.state = c.fetch.empty() ? LocalCheck::State::kComplete : LocalCheck::State::kNeedsFiles;
    return c;
}

Status TakeLibrary::fetch_file(Client& client, const TakeDetails& remote, const RemoteFile& file,
                               PullProgress& progress, const PullOptions& options, uint64_t& fetched) {
    // The name comes from the device: it becomes a path only if it is a take file's name (no
    // '/', no '..'), as the store allows (found by the link security tests).
    if (!store::valid_file_name(file.name) || file.name == store::kManifestFile)
        return make_error(take_name(remote.row.id()) + ": the device lists a file named '" + file.name +
                          "', which is not a take file's name; nothing pulled");
    const std::string dir = partial_dir(remote.row.id());
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) return make_error("cannot create '" + dir + "': " + ec.message());
    const std::string path = dir + "/" + file.name;
    const std::string what = take_name(remote.row.id()) + "/" + file.name;
    for (int round = 0; round < 2; ++round) {
        UniqueFd fd(::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644));
        if (!fd) return errno_error("cannot write", path);
        struct stat st {};
        ::fstat(fd.get(), &st);
        uint64_t have = static_cast<uint64_t>(st.st_size);
        if (have > file.size) {  // not a prefix of this file: start again
            if (::ftruncate(fd.get(), 0) != 0) return errno_error("cannot truncate", path);
            have = 0;
        }
        progress.file = file.name;
        progress.file_size = file.size;
        progress.file_done = have;
        if (options.progress) options.progress(progress);
        while (have < file.size) {
            const uint16_t len = std::min<uint16_t>(chunk_, client.max_read_len());
            auto chunk = client.read_file(remote.row.id(), file.name, have, len);
            if (!chunk && client.last_failure() == Client::Failure::kNoAnswer && len > kMinChunk) {
                // Too long for this line: every try was damaged. Ask for less.
                chunk_ = std::max<uint16_t>(kMinChunk, static_cast<uint16_t>(len / 2));
                window_reads_ = window_clean_ = 0;
                continue;
            }
            if (!chunk) return make_error(what + " at byte " + std::to_string(have) + ": " + chunk.error().message);
            if (chunk->total_size != file.size)
                return make_error(what + " changed on the device while being pulled (" + std::to_string(file.size) +
                                  " bytes, now " + std::to_string(chunk->total_size) + ")");
            if (chunk->data.empty()) return make_error(what + ": the device sent no bytes at " + std::to_string(have));
            const std::string_view bytes(reinterpret_cast<const char*>(chunk->data.data()), chunk->data.size());
            if (Status s = write_all(fd.get(), bytes, path); !s) return s;
            have += chunk->data.size();
            fetched += chunk->data.size();
            progress.file_done = have;
            progress.bytes_done += chunk->data.size();
            if (options.progress) options.progress(progress);
            ++window_reads_;
            window_clean_ += client.last_attempts() == 1;
            if (window_reads_ >= kChunkWindow) {
                if (window_clean_ * 2 < window_reads_)
                    chunk_ = std::max<uint16_t>(kMinChunk, static_cast<uint16_t>(chunk_ / 2));
                else if (window_clean_ * 10 >= window_reads_ * 9)
                    chunk_ = static_cast<uint16_t>(std::min<uint32_t>(client.max_read_len(), uint32_t(chunk_) * 2));
                window_reads_ = window_clean_ = 0;
            }
        }
        if (::fsync(fd.get()) != 0) return errno_error("cannot sync", path);
        fd.reset();
        auto sum = store::checksum_file(path, file.name);
        if (!sum) return sum.error();
        if (sum->size == file.size && sum->crc32 == file.crc32) return {};
        // Every frame is CRC-checked, so this is a damaged partial file on our side: refetch.
        if (options.note)
            options.note(what + ": the downloaded copy does not match the device's CRC-32; fetching it again");
        progress.bytes_total += file.size;
        ::unlink(path.c_str());
    }
    return make_error(what + ": the downloaded copy does not match the device's CRC-32 twice");
}

Status TakeLibrary::install(const TakeDetails& remote, const LocalCheck& local) {
    const uint32_t id = remote.row.id();
    const std::string dir = partial_dir(id);
    if (local.state == LocalCheck::State::kNeedsFiles) {
        std::vector<std::pair<std::string, std::string>> sources;  // streamed, not read whole
        for (const auto& name : local.fetch) sources.emplace_back(name, dir + "/" + name);
        if (Status s = store_.replace_files_from(id, sources); !s) return s;
    } else {
        if (local.state == LocalCheck::State::kCorrupt)
            if (Status s = store_.remove(id); !s) return s;
        uint64_t reserve = 64 << 10;
        for (const auto& name : local.fetch)
            if (const RemoteFile* f = remote.file(name)) reserve += f->size;
        auto writer = store_.begin_import(id, reserve);
        if (!writer) return writer.error();
        std::vector<char> buf(1 << 20);
        for (const auto& name : local.fetch) {
            const std::string path = dir + "/" + name;
            auto opened = open_regular_file(path);
            if (!opened) return opened.error();
            const UniqueFd fd = std::move(opened.value());
            if (Status s = writer->write_file(name, {}); !s) return s;
            for (;;) {
                const ssize_t n = ::read(fd.get(), buf.data(), buf.size());
                if (n < 0 && errno == EINTR) continue;
                if (n < 0) return errno_error("cannot read", path);
                if (n == 0) break;
                if (Status s = writer->append_file(name, {buf.data(), static_cast<std::size_t>(n)}); !s) return s;
            }
        }
        auto committed = writer->commit();
        if (!committed) return committed.error();
    }
    // The store's own check, then the device's checksums once more.
    auto stored = store_.read(id, store::Verify::kAll);
    if (!stored) return make_error("the pulled " + take_name(id) + " does not verify: " + stored.error().message);
    for (const auto& name : local.fetch) {
        const store::ManifestEntry* mine = stored->manifest.find(name);
        const RemoteFile* theirs = remote.file(name);
        if (!mine || !theirs || mine->crc32 != theirs->crc32 || mine->size != theirs->size)
            return make_error("the pulled " + take_name(id) + "/" + name + " differs from the device's");
    }
    std::error_code ec;
    fs::remove_all(dir, ec);
    return {};
}

Expected<PullReport> TakeLibrary::pull(Client& client, const PullOptions& options) {
    PullReport report;
    auto rows = client.list_takes();
    if (!rows) return rows.error();
    std::vector<uint32_t> ids;
    if (!options.ids.empty()) {
        std::set<uint32_t> on_device;
        for (const auto& r : *rows) on_device.insert(r.id());
        for (uint32_t id : options.ids) {
            if (!on_device.count(id)) return make_error("no " + take_name(id) + " on the device");
            ids.push_back(id);
        }
    } else {
        for (const auto& r : *rows) {
            // A take the library already holds is kept in step even once rejected (its flag).
            if (r.rejected() && !options.include_rejected && !store_.contains(r.id())) {
                report.skipped_rejected.push_back(r.id());
                continue;
            }
            ids.push_back(r.id());
        }
    }
    // First what each take needs, so the progress bar knows the whole size.
    std::vector<std::pair<TakeDetails, LocalCheck>> work;
    PullProgress progress;
    for (uint32_t id : ids) {
        auto details = client.take(id);
        if (!details) return make_error(take_name(id) + ": " + details.error().message);
        LocalCheck local = check(*details, options.frames);
        if (local.state == LocalCheck::State::kDifferentTake) return make_error(local.why + "; pull into another library with -o");
        if (local.state == LocalCheck::State::kComplete) {
            report.up_to_date.push_back(id);
            continue;
        }
        for (const auto& name : local.fetch)
            if (const RemoteFile* f = details->file(name)) progress.bytes_total += f->size;
        work.emplace_back(std::move(details.value()), std::move(local));
    }
    if (Status s = clean_partial(client, *rows, work, options); !s) return s.error();
    // Bytes already in LIBRARY/partial/ from an earlier run are not this run's to fetch.
    uint64_t install_bytes = 0, largest_download = 0;
    for (const auto& [remote, local] : work) {
        uint64_t download = 0;
        for (const auto& name : local.fetch) {
            struct stat st {};
            const RemoteFile* f = remote.file(name);
            if (!f) continue;
            uint64_t have = 0;
            if (::stat((partial_dir(remote.row.id()) + "/" + name).c_str(), &st) == 0)
                have = std::min<uint64_t>(static_cast<uint64_t>(st.st_size), f->size);
            progress.bytes_total -= have;
            download += f->size - have;
            install_bytes += f->size;
        }
        largest_download = std::max(largest_download, download);
    }
    if (!work.empty())
        if (Status s = check_free_space(install_bytes, largest_download); !s) return s.error();
    progress.take_count = work.size();
    for (std::size_t i = 0; i < work.size(); ++i) {
        auto& [remote, local] = work[i];
        progress.take_id = remote.row.id();
        progress.take_index = i;
        if (local.state == LocalCheck::State::kCorrupt && options.note)
            options.note(take_name(remote.row.id()) + ": the library's copy is damaged (" + local.why + "); pulling it again");
        for (const auto& name : local.fetch) {
            const RemoteFile* f = remote.file(name);
            if (!f) return make_error(take_name(remote.row.id()) + ": the device lists no " + name);
            if (Status s = fetch_file(client, remote, *f, progress, options, report.bytes); !s) return s.error();
        }
        if (Status s = install(remote, local); !s) return make_error(take_name(remote.row.id()) + ": " + s.error().message);
        (local.state == LocalCheck::State::kCorrupt ? report.repaired : report.pulled).push_back(remote.row.id());
        if (options.note) {
            std::string files;
            for (const auto& name : local.fetch) files += (files.empty() ? "" : ", ") + name;
            options.note("pulled " + take_name(remote.row.id()) + " (" + files + ")");
        }
    }
    return report;
}

Status TakeLibrary::check_free_space(uint64_t install_bytes, uint64_t largest_download) const {
    // Each take is downloaded into partial/, then copied into takes/, then its download removed:
    // at most every take's copy plus one take's download at once, and the store's reserve.
    const uint64_t need = install_bytes + largest_download + store_.options().min_free_bytes;
    auto space = store_.space();
    if (!space) return space.error();
    if (space->fs_free_bytes >= need) return {};
    return make_error("not enough free space in " + dir_ + ": this pull needs " + human_bytes(need) + " (" +
                      human_bytes(install_bytes) + " for the takes, " + human_bytes(largest_download) +
                      " for one take's download beside them, " + human_bytes(store_.options().min_free_bytes) +
                      " kept free) and the disk has " + human_bytes(space->fs_free_bytes) +
                      "; free some space or pull fewer takes (easecam pull ID)");
}

Status TakeLibrary::clean_partial(Client& client, const std::vector<TakeRow>& rows,
                                  const std::vector<std::pair<TakeDetails, LocalCheck>>& work,
                                  const PullOptions& options) {
    // Downloads of takes this pull does not resume are kept only while some later pull could:
    // one of a take no longer on the device, or already complete here (frames too), goes.
    const std::string root = dir_ + "/partial";
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(root, ec)) {
        const auto id = store::parse_take_dir_name(entry.path().filename().string());
        if (!id) continue;  // not ours: left alone
        if (std::any_of(work.begin(), work.end(), [&](const auto& w) { return w.first.row.id() == *id; })) continue;
        bool stale = std::none_of(rows.begin(), rows.end(), [&](const TakeRow& r) { return r.id() == *id; });
        if (!stale) {
            auto details = client.take(*id);
            if (!details) return make_error(take_name(*id) + ": " + details.error().message);
            stale = check(*details, true).state == LocalCheck::State::kComplete;
        }
        if (!stale) continue;
        std::error_code rm;
        fs::remove_all(entry.path(), rm);
        if (rm) return make_error("cannot remove the leftover download '" + entry.path().string() + "': " + rm.message());
        if (options.note) options.note("removed the leftover download of " + take_name(*id) + " from partial/");
    }
    return {};
}

LibraryState library_state(const std::string& library_dir, const TakeRow& row) {
    const std::string dir = library_dir + "/takes/" + store::take_dir_name(row.id());
    struct stat st {};
    if (::lstat(dir.c_str(), &st) != 0) return LibraryState::kAbsent;
    auto local = store::read_take_dir(dir, store::Verify::kMetadata);
    if (!local) return LibraryState::kDamaged;
    if (!row.time_utc.empty() && local->meta.time_utc != row.time_utc) return LibraryState::kOtherTake;
    if ((row.summary.flags & proto::kTakeFramesStored) && !local->has_frames()) return LibraryState::kPulledWithoutFrames;
    return LibraryState::kPulled;
}

const char* library_state_name(LibraryState state) {
    switch (state) {
        case LibraryState::kAbsent: return "absent";
        case LibraryState::kPulled: return "pulled";
        case LibraryState::kPulledWithoutFrames: return "pulled-without-frames";
        case LibraryState::kDamaged: return "library-copy-damaged";
        case LibraryState::kOtherTake: return "library-has-other-take";
    }
    return "absent";
}

}  // namespace easecam::host
