// A take being written into a store's tmp/ and committed into takes/ (TakeStore::begin_take,
// begin_import; docs/take-store.md).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "easecam/common/expected.h"
#include "easecam/common/take_format.h"
#include "easecam/common/y4m.h"

namespace easecam::store {

class TakeStore;

// A take being written, in ROOT/tmp/. Must not outlive its store. Destroying it without
// commit() removes the partial take.
class TakeWriter {
public:
    TakeWriter(TakeWriter&& other) noexcept;
    TakeWriter& operator=(TakeWriter&& other) noexcept;
    TakeWriter(const TakeWriter&) = delete;
    TakeWriter& operator=(const TakeWriter&) = delete;
    ~TakeWriter();

    TakeId id() const { return id_; }
    const std::string& dir() const { return tmp_dir_; }

    // frames.y4m, written frame by frame. write_frame() allocates nothing.
    Status start_frames(const media::Y4mInfo& info);
    Status write_frame(std::span<const uint8_t> luma);
    Status finish_frames();  // flushes and fsyncs; frames_path() can then be read back
    std::string frames_path() const;
    int32_t frames_written() const { return frames_written_; }
    uint64_t bytes_written() const { return bytes_written_; }

    // Any other file of the take, whole or in pieces (a copy arriving in chunks).
    Status write_file(std::string_view name, std::string_view bytes);
    Status append_file(std::string_view name, std::string_view bytes);

    // Manifest, fsyncs, rename into takes/. Afterwards the writer is spent.
    Expected<TakeId> commit();
    // Removes the partial take now.
    void abandon();

private:
    friend class TakeStore;
    TakeWriter() = default;
    Status charge(uint64_t bytes);
    // write_file (O_TRUNC) and append_file (O_APPEND).
    Status put_file(std::string_view name, std::string_view bytes, int open_flag);
    // Replaces what this take added to the store's total (bytes_written_, its reservation's
    // count) by what its folder holds now (`on_disk_bytes`), once.
    void settle(uint64_t on_disk_bytes);
    std::shared_ptr<std::atomic<uint64_t>> used_bytes_;
    TakeId id_ = 0;
    std::string tmp_dir_;
    std::string final_dir_;
    std::string takes_dir_;
    uint64_t reserve_bytes_ = 0;
    uint64_t bytes_written_ = 0;
    uint64_t frame_bytes_ = 0;  // one FRAME record of frames.y4m
    int32_t frames_written_ = 0;
    std::optional<media::Y4mWriter> frames_;
    bool frames_finished_ = false;
    bool done_ = false;
};

}  // namespace easecam::store
