// The take store: opening, repair, listing, reading and verifying takes, replacing files of a
// committed take, removal and the space budget (docs/take-store.md).
#include "easecam/common/take_store.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <system_error>

#include "easecam/common/crc32.h"
#include "easecam/common/io_fault.h"
#include "take_files.h"

namespace easecam::store {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace detail;

namespace {

constexpr std::string_view kStoreFile = "STORE";
constexpr std::string_view kLockFile = "LOCK";
constexpr std::string_view kNextIdFile = "next-id";
constexpr std::string_view kTakesDir = "takes";
constexpr std::string_view kTmpDir = "tmp";
constexpr std::string_view kTrashDir = "trash";
constexpr std::string_view kStoreMagic = "easecam-take-store";
constexpr std::string_view kPartialSuffix = ".partial";
constexpr std::string_view kNewSuffix = ".new";

Status make_dir(const std::string& path) {
    const bool made = io_fault::proceed(io_fault::Op::kMkdir, path.c_str()) && ::mkdir(path.c_str(), 0755) == 0;
    if (!made && errno != EEXIST)
        return errno_error("cannot create directory", path);
    return {};
}

// Moves a store's running total by what `paths` (a take folder, a file and its temp) gained or
// lost from construction to destruction, whatever path the change took (errors included): the
// cost of one take's folder, not of the store.
class UsedBytesChange {
public:
    UsedBytesChange(std::atomic<uint64_t>* total, std::vector<std::string> paths)
        : total_(total), paths_(std::move(paths)), before_(total_ ? bytes() : 0) {}
    UsedBytesChange(const UsedBytesChange&) = delete;
    UsedBytesChange& operator=(const UsedBytesChange&) = delete;
    ~UsedBytesChange() {
        if (total_) total_->fetch_add(bytes() - before_);  // modular: a loss subtracts
    }

private:
    uint64_t bytes() const {
        uint64_t n = 0;
        for (const std::string& p : paths_) n += path_bytes(p);
        return n;
    }
    std::atomic<uint64_t>* total_;
    std::vector<std::string> paths_;
    uint64_t before_;
};

// next-id holds "N\n". (Its newline once made every read fail, so that ids were recomputed from
// the takes present and the id of a removed newest take came back: docs/reliability.md.)
bool parse_next_id(std::string_view text, uint64_t& out) {
    const auto words = split_words(text.substr(0, text.find('\n')));
    return words.size() == 1 && parse_u64(words[0], out);
}

std::optional<TakeId> parse_partial_name(std::string_view name) {
    if (name.size() <= kPartialSuffix.size() ||
        name.substr(name.size() - kPartialSuffix.size()) != kPartialSuffix)
        return std::nullopt;
    return parse_take_dir_name(name.substr(0, name.size() - kPartialSuffix.size()));
}

// unlink() through the seam; what repair deletes may already be gone.
void remove_file(const std::string& path) {
    if (io_fault::proceed(io_fault::Op::kRemove, path.c_str())) ::unlink(path.c_str());
}

}  // namespace

// ---- reading --------------------------------------------------------------------------------

std::string StoredTake::file_path(std::string_view name) const {
    for (const auto& [n, p] : paths)
        if (n == name) return p;
    return {};
}

Expected<StoredTake> read_take_dir(const std::string& dir, Verify verify) {
    StoredTake take;
    take.dir = dir;
    auto manifest = load_manifest(dir);
    if (!manifest) return manifest.error();
    take.manifest = std::move(manifest.value());
    if (!take.manifest.find(kAnalysisFile))
        return make_error(join(dir, kManifestFile) + ": lists no analysis.json");

    for (const ManifestEntry& want : take.manifest.files) {
        const bool full = verify == Verify::kAll || want.name == kAnalysisFile;
        const std::string path = join(dir, want.name);
        std::string found_path;
        std::string first_problem;
        for (const std::string& candidate : {path, path + std::string(kNewSuffix)}) {
            struct stat st {};
            if (::stat(candidate.c_str(), &st) != 0) {
                if (first_problem.empty()) first_problem = "missing";
                continue;
            }
            if (static_cast<uint64_t>(st.st_size) != want.size) {
                if (first_problem.empty())
                    first_problem = "size mismatch (corrupt or truncated): MANIFEST records " +
                                    std::to_string(want.size) + " bytes, the file has " +
                                    std::to_string(st.st_size);
                continue;
            }
            if (full) {
                auto got = checksum_file(candidate, want.name);
                if (!got) return got.error();
                if (got->crc32 != want.crc32) {
                    if (first_problem.empty())
                        first_problem = "checksum mismatch (corrupt): MANIFEST records crc32 " +
                                        hex32(want.crc32) + ", the file has " + hex32(got->crc32);
                    continue;
                }
            }
            found_path = candidate;
            break;
        }
        if (found_path.empty()) return make_error(path + ": " + first_problem);
        take.paths.emplace_back(want.name, found_path);
    }

    const std::string analysis_path = take.file_path(kAnalysisFile);
    auto text = read_regular_file(analysis_path, kMaxAnalysisBytes);
    if (!text) return text.error();
    try {
        take.document = json::parse(text.value());
    } catch (const json::exception& e) {
        return make_error(analysis_path + ": " + e.what());
    }
    if (!take.document.is_object() || !take.document.contains("take"))
        return make_error(analysis_path + ": has no \"take\" object");
    auto meta = meta_from_json(take.document["take"], analysis_path);
    if (!meta) return meta.error();
    take.meta = std::move(meta.value());
    if (take.meta.id != take.manifest.id)
        return make_error(dir + ": MANIFEST is for take " + std::to_string(take.manifest.id) +
                          " but analysis.json for take " + std::to_string(take.meta.id));
    return take;
}

// ---- the store ------------------------------------------------------------------------------

namespace {

// What creating a store writes before its STORE marker: a folder holding nothing else is one
// whose creation was interrupted, and may be completed.
bool is_creation_leftover(const std::string& root, const std::string& name) {
    struct stat st {};
    if (::lstat(join(root, name).c_str(), &st) != 0) return true;  // gone meanwhile
    // STORE.tmp: the marker's atomic write was cut short (write_file_atomic's temp name)
    if (name == kLockFile || name == std::string(kStoreFile) + ".tmp") return S_ISREG(st.st_mode);
    if (name == kTakesDir || name == kTmpDir || name == kTrashDir)
        return S_ISDIR(st.st_mode) && dir_names(join(root, name)).empty();
    return false;
}

Status check_new_store_root(const std::string& root) {
    struct stat st {};
    if (::stat(root.c_str(), &st) != 0) return errno_error("cannot open", root);
    if (!S_ISDIR(st.st_mode)) return make_error("'" + root + "' is not a folder");
    std::vector<std::string> foreign;
    for (const std::string& n : dir_names(root))
        if (!is_creation_leftover(root, n)) foreign.push_back(n);
    if (foreign.empty()) return {};
    std::string shown;
    for (std::size_t i = 0; i < foreign.size() && i < 3; ++i) shown += (i ? ", " : "") + foreign[i];
    if (foreign.size() > 3) shown += ", ... (" + std::to_string(foreign.size()) + " entries)";
    return make_error("'" + root + "' is not an easecam take store (no STORE file) and is not empty (it holds " +
                      shown + "); nothing was changed in it. Give a new or empty folder, or an existing store");
}

}  // namespace

Expected<TakeStore> TakeStore::open(const std::string& root, const StoreOptions& options) {
    TakeStore store;
    store.root_ = root;
    store.options_ = options;
    const std::string marker = join(root, kStoreFile);

    if (options.read_only) {
        if (!path_exists(marker)) return make_error("no take store at '" + root + "' (no STORE file)");
    } else {
        if (!path_exists(root)) {
            if (!options.create) return make_error("no take store at '" + root + "'");
            std::error_code ec;
            fs::create_directories(root, ec);
            if (ec) return make_error("cannot create take store '" + root + "': " + ec.message());
        }
        // A folder is made a store only when it is empty (or holds what an interrupted creation
        // left): the repair below deletes in tmp/ and trash/, and a user's folder is not ours.
        if (!path_exists(marker))
            if (Status s = check_new_store_root(root); !s) return s.error();
        const std::string lock_path = join(root, kLockFile);
        store.lock_.reset(::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644));
        if (!store.lock_) return errno_error("cannot open", lock_path);
        if (::flock(store.lock_.get(), LOCK_EX | LOCK_NB) != 0)
            return make_error("take store '" + root + "' is in use by another process");
        if (!path_exists(marker)) {
            if (!options.create) return make_error("no take store at '" + root + "' (no STORE file)");
            for (std::string_view d : {kTakesDir, kTmpDir, kTrashDir})
                if (Status s = make_dir(join(root, d)); !s) return s.error();
            if (Status s = write_file_atomic(marker, std::string(kStoreMagic) + " " +
                                                         std::to_string(kFormatVersion) + "\n");
                !s)
                return s.error();
        }
    }

    auto text = read_file(marker);
    if (!text) return text.error();
    const auto words = split_words(std::string_view(text.value()).substr(0, text->find('\n')));
    uint64_t version = 0;
    if (words.size() != 2 || words[0] != kStoreMagic || !parse_u64(words[1], version))
        return make_error(marker + ": not an easecam take store");
    if (version < 1 || version > kFormatVersion)
        return make_error(marker + ": store format " + std::string(words[1]) +
                          " is not supported (this build handles up to " +
                          std::to_string(kFormatVersion) + ")");

    if (!options.read_only) {
        for (std::string_view d : {kTakesDir, kTmpDir, kTrashDir})
            if (Status s = make_dir(join(root, d)); !s) return s.error();
        if (Status s = store.repair(); !s) return s.error();
        // The one walk: from here on every write, commit, removal and abort keeps the total.
        store.used_bytes_ = std::make_shared<std::atomic<uint64_t>>(store.measure_used_bytes());
    } else {
        uint64_t next = 0;
        if (auto t = read_file(join(root, kNextIdFile)); t && parse_next_id(*t, next))
            store.next_id_ = static_cast<TakeId>(std::max<uint64_t>(next, 1));
    }
    return store;
}

Status TakeStore::repair() {
    const std::string takes = join(root_, kTakesDir);
    const std::string tmp = join(root_, kTmpDir);
    const std::string trash = join(root_, kTrashDir);

    // Ids seen anywhere, before anything is removed: none of them is ever handed out again.
    uint64_t highest = 0;
    for (const std::string& n : dir_names(takes))
        if (auto id = parse_take_dir_name(n)) highest = std::max<uint64_t>(highest, *id);
    for (const std::string& n : dir_names(tmp))
        if (auto id = parse_partial_name(n)) highest = std::max<uint64_t>(highest, *id);
    for (const std::string& n : dir_names(trash))
        if (auto id = parse_take_dir_name(n)) highest = std::max<uint64_t>(highest, *id);

    // Only what the store itself puts there is removed (take-N.partial/ in tmp/, take-N/ in
    // trash/); anything else was put there by someone else and is left alone.
    for (const std::string& n : dir_names(tmp)) {
        if (!parse_partial_name(n)) continue;
        if (Status s = remove_tree(join(tmp, n)); !s) return s;
        recovery_log_.push_back("removed uncommitted " + n + " from tmp/");
    }
    for (const std::string& n : dir_names(trash)) {
        if (!parse_take_dir_name(n)) continue;
        if (Status s = remove_tree(join(trash, n)); !s) return s;
        recovery_log_.push_back("finished removing " + n);
    }

    // Interrupted replace_files(): roll forward when the MANIFEST already names the new content,
    // else back.
    for (const std::string& n : dir_names(takes)) {
        if (!parse_take_dir_name(n)) continue;
        const std::string dir = join(takes, n);
        bool changed = false;
        auto manifest = load_manifest(dir);
        for (const std::string& f : dir_names(dir)) {
            const std::string path = join(dir, f);
            if (f.size() > 4 && f.substr(f.size() - 4) == ".tmp") {
                remove_file(path);
                changed = true;
                continue;
            }
            if (f.size() <= kNewSuffix.size() || f.substr(f.size() - kNewSuffix.size()) != kNewSuffix)
                continue;
            const std::string base = f.substr(0, f.size() - kNewSuffix.size());
            const ManifestEntry* want = manifest ? manifest->find(base) : nullptr;
            auto got = checksum_file(path, base);
            if (want && got && got->size == want->size && got->crc32 == want->crc32) {
                if (Status s = rename_file(path, join(dir, base)); !s) return s;
                recovery_log_.push_back(n + ": finished an interrupted update of " + base);
            } else {
                remove_file(path);
                recovery_log_.push_back(n + ": undid an interrupted update of " + base);
            }
            changed = true;
        }
        if (changed)
            if (Status s = fsync_dir(dir); !s) return s;
        if (!manifest) recovery_log_.push_back(n + ": " + manifest.error().message);
    }
    if (!recovery_log_.empty()) {
        for (const std::string& d : {tmp, trash, takes})
            if (Status s = fsync_dir(d); !s) return s;
    }

    const std::string next_path = join(root_, kNextIdFile);
    uint64_t recorded = 0;
    if (auto t = read_file(next_path)) {
        if (!parse_next_id(*t, recorded)) {
            recorded = 0;
            recovery_log_.push_back("next-id was unreadable; recomputed from the takes present");
        }
    }
    const uint64_t next = std::max<uint64_t>({recorded, highest + 1, 1});
    if (next > UINT32_MAX) return make_error("take store '" + root_ + "': take ids exhausted");
    next_id_ = static_cast<TakeId>(next);
    if (next != recorded)
        if (Status s = write_next_id(next); !s) return s;
    return {};
}

Status TakeStore::write_next_id(uint64_t next) {
    const std::string path = join(root_, kNextIdFile);
    UsedBytesChange change(used_bytes_.get(), {path, path + ".tmp"});
    return write_file_atomic(path, std::to_string(next) + "\n");
}

uint64_t TakeStore::measure_used_bytes() const {
    uint64_t total = 0;
    for (std::string_view name : {kTakesDir, kTmpDir, kTrashDir}) total += path_bytes(join(root_, name));
    for (std::string_view name : {kStoreFile, kLockFile, kNextIdFile})
        total += path_bytes(join(root_, name)) + path_bytes(join(root_, name) + ".tmp");
    return total;
}

std::string TakeStore::take_path(TakeId id) const {
    return join(join(root_, kTakesDir), take_dir_name(id));
}

bool TakeStore::contains(TakeId id) const { return path_exists(take_path(id)); }

Expected<std::vector<TakeId>> TakeStore::list() const {
    const std::string takes = join(root_, kTakesDir);
    std::error_code ec;
    if (!fs::is_directory(takes, ec)) return make_error("take store '" + root_ + "' has no takes/ folder");
    std::vector<TakeId> ids;
    for (const std::string& n : dir_names(takes))
        if (auto id = parse_take_dir_name(n)) ids.push_back(*id);
    std::sort(ids.begin(), ids.end());
    return ids;
}

Expected<StoredTake> TakeStore::read(TakeId id, Verify verify) const {
    if (!contains(id)) return make_error("take " + std::to_string(id) + " is not in '" + root_ + "'");
    return read_take_dir(take_path(id), verify);
}

Expected<SpaceInfo> TakeStore::space() const {
    SpaceInfo info;
    info.used_bytes = used_bytes_ ? used_bytes_->load() : measure_used_bytes();
    info.budget_bytes = options_.budget_bytes;
    struct statvfs vfs {};
    if (::statvfs(root_.c_str(), &vfs) != 0) return errno_error("cannot query free space of", root_);
    info.fs_free_bytes = static_cast<uint64_t>(vfs.f_bavail) * vfs.f_frsize;
    info.available_bytes =
        info.fs_free_bytes > options_.min_free_bytes ? info.fs_free_bytes - options_.min_free_bytes : 0;
    if (info.budget_bytes > 0)
        info.available_bytes = std::min(
            info.available_bytes, info.budget_bytes > info.used_bytes ? info.budget_bytes - info.used_bytes : 0);
    return info;
}

Status TakeStore::check_space(uint64_t bytes) const {
    auto info = space();
    if (!info) return info.error();
    if (bytes <= info->available_bytes) return {};
    std::string msg = "storage full: a take needs up to " + megabytes(bytes) + ", " +
                      megabytes(info->available_bytes) + " available (store holds " +
                      megabytes(info->used_bytes);
    if (info->budget_bytes > 0) msg += " of a " + megabytes(info->budget_bytes) + " budget";
    msg += "; filesystem has " + megabytes(info->fs_free_bytes) + " free)";
    return make_error(msg);
}

Expected<TakeWriter> TakeStore::begin_take(uint64_t reserve_bytes) {
    if (options_.read_only) return make_error("take store '" + root_ + "' is open read-only");
    if (Status s = check_space(reserve_bytes); !s) return s.error();
    const TakeId id = next_id_;
    if (id == UINT32_MAX) return make_error("take store '" + root_ + "': take ids exhausted");
    // The id is spent before anything of the take exists, so a crash can never hand it out twice.
    if (Status s = write_next_id(uint64_t{id} + 1); !s) return s.error();
    next_id_ = id + 1;
    return begin(id, reserve_bytes);
}

Expected<TakeWriter> TakeStore::begin_import(TakeId id, uint64_t reserve_bytes) {
    if (options_.read_only) return make_error("take store '" + root_ + "' is open read-only");
    if (id == 0) return make_error("take id 0 is not valid");
    if (contains(id)) return make_error(take_dir_name(id) + " is already in '" + root_ + "'");
    if (Status s = check_space(reserve_bytes); !s) return s.error();
    if (id >= next_id_) {
        if (Status s = write_next_id(uint64_t{id} + 1); !s) return s.error();
        next_id_ = id + 1;
    }
    return begin(id, reserve_bytes);
}

Expected<TakeWriter> TakeStore::begin(TakeId id, uint64_t reserve_bytes) {
    TakeWriter w;
    w.id_ = id;
    w.tmp_dir_ = join(join(root_, kTmpDir), take_dir_name(id) + std::string(kPartialSuffix));
    w.takes_dir_ = join(root_, kTakesDir);
    w.final_dir_ = join(w.takes_dir_, take_dir_name(id));
    w.reserve_bytes_ = reserve_bytes;
    w.used_bytes_ = used_bytes_;
    if (path_exists(w.tmp_dir_)) return make_error(w.tmp_dir_ + " is being written already");
    if (!io_fault::proceed(io_fault::Op::kMkdir, w.tmp_dir_.c_str()) || ::mkdir(w.tmp_dir_.c_str(), 0755) != 0)
        return errno_error("cannot create directory", w.tmp_dir_);
    return w;
}

Status TakeStore::replace_files(TakeId id, const std::vector<std::pair<std::string, std::string>>& files) {
    std::vector<std::string> names;
    for (const auto& f : files) names.push_back(f.first);
    return replace_files_with(id, names, [&files](std::size_t i, int fd, const std::string& path) -> Expected<ManifestEntry> {
        const std::string& bytes = files[i].second;
        if (Status s = write_all(fd, bytes, path); !s) return s.error();
        return ManifestEntry{files[i].first, bytes.size(), easecam::crc32(bytes)};
    });
}

Status TakeStore::replace_files_from(TakeId id, const std::vector<std::pair<std::string, std::string>>& sources) {
    std::vector<std::string> names;
    for (const auto& f : sources) names.push_back(f.first);
    std::vector<char> buf(1 << 20);
    return replace_files_with(id, names, [&](std::size_t i, int fd, const std::string& path) -> Expected<ManifestEntry> {
        const std::string& from = sources[i].second;
        auto in = open_regular_file(from);
        if (!in) return in.error();
        ManifestEntry e{sources[i].first, 0, 0};
        for (;;) {
            const ssize_t n = ::read(in->get(), buf.data(), buf.size());
            if (n < 0 && errno == EINTR) continue;
            if (n < 0) return errno_error("cannot read", from);
            if (n == 0) break;
            const std::string_view chunk(buf.data(), static_cast<std::size_t>(n));
            if (Status s = write_all(fd, chunk, path); !s) return s.error();
            e.crc32 = easecam::crc32(chunk, e.crc32);
            e.size += chunk.size();
        }
        return e;
    });
}

Status TakeStore::replace_files_with(TakeId id, const std::vector<std::string>& names, const WriteNewFile& write) {
    if (options_.read_only) return make_error("take store '" + root_ + "' is open read-only");
    const std::string dir = take_path(id);
    auto manifest = load_manifest(dir);
    if (!manifest) return manifest.error();
    UsedBytesChange change(used_bytes_.get(), {dir});
    for (std::size_t i = 0; i < names.size(); ++i) {
        const std::string& name = names[i];
        if (!valid_file_name(name) || name == kManifestFile)
            return make_error("cannot store a file named '" + name + "' in a take");
        const std::string path = join(dir, name) + std::string(kNewSuffix);
        UniqueFd fd(create_file(path, O_TRUNC));
        if (!fd) return errno_error("cannot create", path);
        auto e = write(i, fd.get(), path);
        if (!e) return e.error();
        if (Status s = sync_file(fd.get(), path); !s) return s;
        auto it = std::find_if(manifest->files.begin(), manifest->files.end(),
                               [&e](const ManifestEntry& m) { return m.name == e->name; });
        if (it != manifest->files.end()) *it = *e;
        else manifest->files.push_back(*e);
    }
    if (Status s = fsync_dir(dir); !s) return s;
    // The commit point: from here on the new content is the take.
    if (Status s = write_file_atomic(join(dir, kManifestFile), format_manifest(*manifest)); !s) return s;
    for (const std::string& name : names) {
        const std::string path = join(dir, name);
        if (Status s = rename_file(path + std::string(kNewSuffix), path); !s) return s;
    }
    return fsync_dir(dir);
}

Status TakeStore::set_rejected(TakeId id, bool rejected) {
    auto take = read(id, Verify::kMetadata);
    if (!take) return take.error();
    json doc = std::move(take->document);
    doc["take"]["rejected"] = rejected;
    return replace_files(id, {{std::string(kAnalysisFile), dump_document(doc)}});
}

Status TakeStore::remove(TakeId id) {
    if (options_.read_only) return make_error("take store '" + root_ + "' is open read-only");
    if (!contains(id)) return make_error("take " + std::to_string(id) + " is not in '" + root_ + "'");
    const std::string trash = join(join(root_, kTrashDir), take_dir_name(id));
    UsedBytesChange change(used_bytes_.get(), {take_path(id), trash});
    if (path_exists(trash))
        if (Status s = remove_tree(trash); !s) return s;
    if (!io_fault::proceed(io_fault::Op::kRename, trash.c_str()) ||
        ::rename(take_path(id).c_str(), trash.c_str()) != 0)
        return errno_error("cannot remove", take_path(id));
    if (Status s = fsync_dir(join(root_, kTakesDir)); !s) return s;
    return remove_tree(trash);
}

}  // namespace easecam::store
