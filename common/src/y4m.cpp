#include "easecam/common/y4m.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string_view>
#include <sys/stat.h>

#include "easecam/common/io_fault.h"

namespace easecam::media {

namespace {

constexpr std::size_t kMaxHeaderLine = 4096;
constexpr int kMaxDimension = 16384;

Error io_error(const std::string& what, const std::string& path) {
    return make_error(what + " '" + path + "': " + std::strerror(errno));
}

// Reads one '\n'-terminated line (without the newline). False at EOF before any byte.
bool read_line(std::FILE* f, std::string& line, bool& too_long) {
    line.clear();
    too_long = false;
    int c;
    while ((c = std::fgetc(f)) != EOF) {
        if (c == '\n') return true;
        if (line.size() >= kMaxHeaderLine) {
            too_long = true;
            return true;
        }
        line.push_back(static_cast<char>(c));
    }
    return !line.empty();
}

bool parse_int(std::string_view s, int& out) {
    if (s.empty() || s.size() > 9) return false;
    int v = 0;
    for (char ch : s) {
        if (ch < '0' || ch > '9') return false;
        v = v * 10 + (ch - '0');
    }
    out = v;
    return true;
}

Expected<Y4mInfo> parse_header(const std::string& line, const std::string& path) {
    constexpr std::string_view kMagic = "YUV4MPEG2";
    // The signature is a whole token: "YUV4MPEG2X" is not a Y4M header.
    if (line.compare(0, kMagic.size(), kMagic) != 0 ||
        (line.size() > kMagic.size() && line[kMagic.size()] != ' '))
        return make_error("'" + path + "' is not a Y4M file (no YUV4MPEG2 signature)");
    Y4mInfo info;
    bool have_w = false, have_h = false;
    std::string_view rest(line);
    rest.remove_prefix(kMagic.size());
    while (!rest.empty()) {
        while (!rest.empty() && rest.front() == ' ') rest.remove_prefix(1);
        if (rest.empty()) break;
        const std::size_t end = rest.find(' ');
        std::string_view tok = rest.substr(0, end);
        rest.remove_prefix(end == std::string_view::npos ? rest.size() : end);
        const char tag = tok.front();
        std::string_view val = tok.substr(1);
        const std::string where = "'" + path + "': Y4M header ";
        switch (tag) {
            case 'W':
                if (!parse_int(val, info.width) || info.width <= 0 || info.width > kMaxDimension)
                    return make_error(where + "has a bad width '" + std::string(val) + "'");
                have_w = true;
                break;
            case 'H':
                if (!parse_int(val, info.height) || info.height <= 0 || info.height > kMaxDimension)
                    return make_error(where + "has a bad height '" + std::string(val) + "'");
                have_h = true;
                break;
            case 'F': {
                const std::size_t colon = val.find(':');
                if (colon == std::string_view::npos || !parse_int(val.substr(0, colon), info.fps_num) ||
                    !parse_int(val.substr(colon + 1), info.fps_den) || info.fps_num <= 0 ||
                    info.fps_den <= 0)
                    return make_error(where + "has a bad frame rate '" + std::string(val) + "'");
                break;
            }
            case 'I':
                if (val != "p" && val != "?")
                    return make_error(where + "is interlaced (I" + std::string(val) +
                                      "); only progressive video is supported");
                break;
            case 'C': {
                info.chroma_tag = std::string(val);
                if (val == "mono") info.chroma = Chroma::kMono;
                else if (val == "420jpeg" || val == "420paldv" || val == "420mpeg2" || val == "420")
                    info.chroma = Chroma::k420;
                else if (val == "422") info.chroma = Chroma::k422;
                else if (val == "444") info.chroma = Chroma::k444;
                else if (val == "444alpha") info.chroma = Chroma::k444Alpha;
                else
                    return make_error(where + "has unsupported colour space C" + std::string(val) +
                                      " (supported: mono, 420*, 422, 444, 444alpha; 8-bit only)");
                break;
            }
            default:  // A (aspect), X (comments) and unknown tags are ignored, as the format says
                break;
        }
    }
    if (!have_w || !have_h) return make_error("'" + path + "': Y4M header lacks W or H");
    return info;
}

}  // namespace

std::size_t Y4mInfo::chroma_bytes() const {
    const std::size_t w = static_cast<std::size_t>(width), h = static_cast<std::size_t>(height);
    switch (chroma) {
        case Chroma::kMono: return 0;
        case Chroma::k420: return 2 * ((w + 1) / 2) * ((h + 1) / 2);
        case Chroma::k422: return 2 * ((w + 1) / 2) * h;
        case Chroma::k444: return 2 * w * h;
        case Chroma::k444Alpha: return 3 * w * h;
    }
    return 0;
}

Expected<Y4mReader> Y4mReader::open(const std::string& path) {
    Y4mReader r;
    r.path_ = path;
    r.file_.reset(std::fopen(path.c_str(), "rb"));
    if (!r.file_) return io_error("cannot open", path);
    std::string line;
    bool too_long = false;
    if (!read_line(r.file_.get(), line, too_long)) {
        if (std::ferror(r.file_.get())) return io_error("cannot read", path);  // e.g. a directory
        return make_error("'" + path + "' is empty");
    }
    if (too_long) return make_error("'" + path + "': Y4M header line too long");
    // A header typed or saved on Windows ends in CR LF: the CR is not part of the last tag.
    if (!line.empty() && line.back() == '\r') line.pop_back();
    auto info = parse_header(line, path);
    if (!info) return info.error();
    r.info_ = info.value();
    r.data_start_ = std::ftell(r.file_.get());
    return r;
}

Status Y4mReader::read_frame_header() {
    std::string line;
    bool too_long = false;
    // "FRAME", optionally followed by parameters after a space.
    if (!read_line(file_.get(), line, too_long) || too_long || line.compare(0, 5, "FRAME") != 0 ||
        (line.size() > 5 && line[5] != ' '))
        return make_error("'" + path_ + "': frame " + std::to_string(next_) +
                          " does not start with a FRAME line (corrupt or truncated file)");
    return {};
}

Expected<bool> Y4mReader::read_frame(std::span<uint8_t> luma) {
    if (luma.size() < info_.luma_bytes())
        return make_error("Y4M read: buffer smaller than one frame of '" + path_ + "'");
    if (next_ < 0)
        return make_error("'" + path_ + "': read after a failed read needs a seek first");
    auto got = read_frame_here(luma);
    // A failed read leaves the file somewhere inside a frame: mark the position unknown so that
    // the next read (e.g. Y4mFileSource retrying the same index) seeks instead of reading junk.
    if (!got) next_ = -1;
    return got;
}

Error Y4mReader::io_failure(const std::string& what) {
    io_failed_ = true;
    return io_error(what, path_);
}

Expected<bool> Y4mReader::read_frame_here(std::span<uint8_t> luma) {
    std::FILE* f = file_.get();
    io_failed_ = false;
    const int c = std::fgetc(f);
    if (c == EOF) {
        if (std::ferror(f)) return io_failure("cannot read");
        return false;
    }
    std::ungetc(c, f);
    if (Status s = read_frame_header(); !s) return s.error();
    // Built only on failure: reading a frame allocates nothing (the recorded camera's frame path).
    const auto truncated = [this] {
        return make_error("'" + path_ + "': frame " + std::to_string(next_) + " is truncated");
    };
    const std::size_t n = info_.luma_bytes();
    if (std::fread(luma.data(), 1, n, f) != n) {
        if (std::ferror(f)) return io_failure("cannot read");
        return truncated();
    }
    const std::size_t skip = info_.chroma_bytes();
    if (skip > 0) {
        struct stat st {};
        const bool regular = fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode);
        if (regular) {
            // fseek past the end succeeds; check that the chroma was really there.
            if (std::fseek(f, static_cast<long>(skip), SEEK_CUR) != 0)
                return io_failure("cannot seek in");
            if (std::ftell(f) > st.st_size) return truncated();
        } else {
            // Pipes cannot seek: read the chroma and drop it.
            char scratch[4096];
            for (std::size_t left = skip; left > 0;) {
                const std::size_t chunk = left < sizeof scratch ? left : sizeof scratch;
                if (std::fread(scratch, 1, chunk, f) != chunk) {
                    if (std::ferror(f)) return io_failure("cannot read");
                    return truncated();
                }
                left -= chunk;
            }
        }
    }
    ++next_;
    return true;
}

Status Y4mReader::seek(int64_t index) {
    io_failed_ = false;
    if (index < 0) return make_error("Y4M seek: negative frame index");
    // Fixed-size frames ("FRAME\n" + planes) allow a direct seek; verified by the FRAME check
    // on the next read.
    const long frame_size = static_cast<long>(6 + info_.luma_bytes() + info_.chroma_bytes());
    if (std::fseek(file_.get(), data_start_ + static_cast<long>(index) * frame_size, SEEK_SET) != 0)
        return io_failure("cannot seek in");
    next_ = index;
    return {};
}

Expected<int64_t> Y4mReader::count_frames() {
    struct stat st {};
    if (fstat(fileno(file_.get()), &st) != 0) return io_error("cannot stat", path_);
    if (!S_ISREG(st.st_mode)) return make_error("'" + path_ + "' is not a regular file");
    const int64_t frame_size = static_cast<int64_t>(6 + info_.luma_bytes() + info_.chroma_bytes());
    const int64_t payload = static_cast<int64_t>(st.st_size) - data_start_;
    if (payload % frame_size != 0)
        return make_error("'" + path_ + "': size is not a whole number of frames (truncated, or "
                          "FRAME lines with parameters, which are not supported)");
    return payload / frame_size;
}

Expected<Y4mWriter> Y4mWriter::create(const std::string& path, const Y4mInfo& info) {
    if (info.width <= 0 || info.height <= 0 || info.fps_num <= 0 || info.fps_den <= 0)
        return make_error("Y4M write '" + path + "': bad frame size or rate");
    Y4mWriter w;
    w.path_ = path;
    w.info_ = info;
    if (info.chroma == Chroma::kMono) w.info_.chroma_tag = "mono";
    else if (info.chroma == Chroma::k420) w.info_.chroma_tag = "420jpeg";
    else return make_error("Y4M write '" + path + "': only mono and 420 output are supported");
    if (io_fault::proceed(io_fault::Op::kCreate, path.c_str())) w.file_.reset(std::fopen(path.c_str(), "wb"));
    if (!w.file_) return io_error("cannot create", path);
    if (std::fprintf(w.file_.get(), "YUV4MPEG2 W%d H%d F%d:%d Ip A1:1 C%s\n", info.width,
                     info.height, info.fps_num, info.fps_den, w.info_.chroma_tag.c_str()) < 0)
        return io_error("cannot write", path);
    w.chroma_.assign(w.info_.chroma_bytes(), 128);
    return w;
}

Status Y4mWriter::write_frame(std::span<const uint8_t> luma) {
    if (luma.size() != info_.luma_bytes())
        return make_error("Y4M write '" + path_ + "': frame has the wrong size");
    std::FILE* f = file_.get();
    if (!io_fault::proceed(io_fault::Op::kWrite, path_.c_str()) || std::fputs("FRAME\n", f) < 0 || std::fwrite(luma.data(), 1, luma.size(), f) != luma.size() ||
        (!chroma_.empty() && std::fwrite(chroma_.data(), 1, chroma_.size(), f) != chroma_.size()))
        return io_error("cannot write", path_);
    return {};
}

Status Y4mWriter::close(bool sync) {
    if (!file_) return {};
    std::FILE* f = file_.get();
    if (!io_fault::proceed(io_fault::Op::kWrite, path_.c_str()) || std::fflush(f) != 0)
        return io_error("cannot write", path_);
    if (sync && (!io_fault::proceed(io_fault::Op::kSync, path_.c_str()) || fsync(fileno(f)) != 0))
        return io_error("cannot sync", path_);
    if (std::fclose(file_.release()) != 0) return io_error("cannot close", path_);
    return {};
}

algo::Status MemoryFrameSource::frame(int index, algo::GrayFrame& out) {
    if (index < 0 || index >= frame_count())
        return {algo::StatusCode::kSourceFailed, "frame index out of range"};
    out = {frames_[static_cast<std::size_t>(index)].data(), width_, height_, width_};
    return algo::Status::success();
}

Expected<Y4mFileSource> Y4mFileSource::open(const std::string& path) {
    auto reader = Y4mReader::open(path);
    if (!reader) return reader.error();
    Y4mFileSource src(std::move(reader.value()));
    auto count = src.reader_.count_frames();
    if (!count) return count.error();
    src.count_ = count.value();
    // Only a file that holds a whole frame gets a frame buffer: a 24-byte header claiming
    // 16384x16384 must not cost 256 MB (a fuzz finding).
    if (src.count_ > 0) src.luma_.resize(src.reader_.info().luma_bytes());
    return src;
}

algo::Status Y4mFileSource::frame(int index, algo::GrayFrame& out) {
    if (index < 0 || index >= count_) {
        last_error_ = "frame index out of range";
        return {algo::StatusCode::kSourceFailed, "frame index out of range"};
    }
    if (reader_.next_frame() != index) {
        if (Status s = reader_.seek(index); !s) {
            last_error_ = s.error().message;
            bad_data_ = !reader_.last_failure_was_io();
            return {algo::StatusCode::kSourceFailed, "cannot seek in the Y4M file"};
        }
    }
    auto got = reader_.read_frame(luma_);
    if (!got || !got.value()) {
        last_error_ = got ? "unexpected end of file" : got.error().message;
        bad_data_ = got ? true : !reader_.last_failure_was_io();  // an early end is a truncated file
        return {algo::StatusCode::kSourceFailed, "cannot read a frame of the Y4M file"};
    }
    const Y4mInfo& i = reader_.info();
    out = {luma_.data(), i.width, i.height, i.width};
    return algo::Status::success();
}

}  // namespace easecam::media
