// easecamd's configuration: one INI file (docs/configuration.md), read with inih. Every key is
// known; an unknown key or a bad value is refused with "FILE:LINE: reason", and every error in
// the file is reported at once. The same setter serves the file, `--set KEY=VALUE` and the
// --sim shortcuts, and config_to_json() writes the effective values into each take.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "easecam/algo/analysis.h"
#include "easecam/common/expected.h"
#include "easecam/common/log.h"
#include "easecam/hal/gpio.h"
#include "easecam/hal/recorded_camera.h"

namespace easecam::firmware {

enum class CameraBackend { kV4l2, kLibcamera, kRecorded };
enum class ButtonBackend { kGpio, kScript, kNone };
enum class LedBackend { kGpio, kSim, kNone };
enum class LinkBackend { kSerial, kPty, kNone };

struct Config {
    struct Camera {
        CameraBackend backend = CameraBackend::kV4l2;
        std::string device = "/dev/video0";  // v4l2
        std::string id;                      // libcamera; empty = the first camera
        std::string pixel_format = "auto";   // v4l2: auto, GREY, YUYV, NV12, YU12
        int width = 160;
        int height = 120;
        int fps_num = 30;
        int fps_den = 1;
        int buffers = 4;
        std::string frames;                  // recorded: the Y4M file
        bool realtime = false;               // recorded: at the recorded rate (else as fast as consumed)
        std::vector<int32_t> drop;           // recorded: frames to lose
        std::vector<hal::RecordedCameraOptions::Stall> stall;
    } camera;
    struct Take {
        int max_seconds = 30;     // a take stops by itself after this long
        int min_frames = 10;      // shorter takes are discarded (an accidental double press)
        int long_press_ms = 1500; // a press held this long while idle rejects the last take
    } take;
    algo::AnalysisConfig analysis;  // engine width/height follow the camera
    int analysis_threads = 0;       // analysis.threads: the engine's threads, 0 = one per core (up to 4)
    struct Button {
        ButtonBackend backend = ButtonBackend::kGpio;
        hal::GpioLineOptions line{"gpiochip0", 17, true, true};
        int debounce_ms = 20;
        std::string script;       // script: the timeline file
        std::string fifo;         // script: an optional control FIFO
    } button;
    struct Led {
        LedBackend backend = LedBackend::kGpio;
        hal::GpioLineOptions line{"gpiochip0", 27, false, false};
    } led;
    struct Store {
        std::string path = "/var/lib/easecam/takes";
        uint64_t budget_mb = 0;   // 0: no budget beyond the filesystem
        uint64_t min_free_mb = 64;
    } store;
    struct Link {
        LinkBackend backend = LinkBackend::kSerial;
        std::string device = "/dev/ttyGS0";  // serial
        int baud = 115200;
        std::string symlink;                 // pty: make this path point at the peer
    } link;
    log::Level log_level = log::Level::kInfo;
    int watchdog_ms = 0;  // 0: as systemd asks ($WATCHDOG_USEC), else never
    // service.settings_file: where `easecam config set` keeps its changes; "auto" =
    // easecamd-settings.conf in the folder holding store.path, "none" = nowhere.
    std::string settings_file = "auto";
};

// Sets "section.key" from text; the error (without location) says what is wrong.
Status apply_setting(Config& config, std::string_view key, std::string_view value);

// Parses INI text (`name` is used in messages) over `base` and checks the result; all errors,
// one a line.
Expected<Config> parse_config(std::string_view text, const std::string& name, Config base = {});
Expected<Config> load_config(const std::string& path, Config base = {});
// A configuration or settings file is a regular file of at most this size (a few KiB in use;
// /dev/zero as the file grew easecamd to 3 GB): anything else is refused, naming the limit.
inline constexpr std::size_t kMaxConfigFileBytes = 64 << 10;
Expected<std::string> read_config_text(const std::string& path);
// Reads a file over `base` without the final check (more settings may follow), keeping every
// key that did parse (so a broken file can still say which LED to blink); `errors` gets the
// messages, empty when the file is fine.
Config load_config_lenient(const std::string& path, Config base, std::string& errors);
// Checks what single keys cannot: combinations, and the analysis settings against the frame size.
Status check_config(const Config& config);

// Every key with its effective value as text (the take's "config" object).
nlohmann::json config_to_json(const Config& config);
// The keys, in file order (for --help and the docs test).
std::vector<std::string> config_keys();

// Frames after which a take stops by itself: take.max_seconds at camera.fps, within the engine's capacity.
int32_t take_max_frames(const Config& config);

// The analysis configuration for frames of a given size (the granted camera format).
algo::AnalysisConfig analysis_for(const Config& config, int width, int height);

// ---- changes over the link (`easecam config set`; docs/configuration.md, "Changes over the link")

// When a change made over the link takes effect, per key.
enum class ConfigApply {
    kNow,       // at once (log.level)
    kNextTake,  // from the next take on (take.*, analysis.*)
    kRestart,   // saved now, used when easecamd next starts (the hardware, the store's limits)
    kFileOnly,  // never over the link (link.*, store.path, service.settings_file): a wrong value
                // would cut the link off or move the takes and the settings away
};
ConfigApply config_apply(std::string_view key);
// One line per key: what it is, unit, range (CONFIG's help field).
std::string_view config_help(std::string_view key);

// One key = value from somewhere (a --sim preset, --set, a shortcut flag); `origin` names it.
struct Setting {
    std::string key, value, origin;
};

// The settings file a configuration names ("" for none).
std::string settings_path_for(const Config& config);

enum class ConfigRefusal { kNone, kUnknownKey, kBadValue, kNotOverLink };

// A checked change: what the settings file becomes and what the configuration would then be.
struct ConfigChange {
    ConfigRefusal refusal = ConfigRefusal::kNone;
    std::string message;  // why it was refused
    std::string key;
    std::string value;    // as stored (e.g. "yes" becomes "true")
    ConfigApply apply = ConfigApply::kRestart;
    std::string settings_text;  // the whole new settings file
    Config config;              // the configuration a start would now assemble
};

// The configuration in force and what it is made of, in order: the defaults, `presets` (--sim),
// the configuration file, the settings file (what `easecam config set` saved), then
// `overrides` (--set and the shortcut flags); checked as a whole. The same function builds it
// at start-up and checks a change, so a change is refused exactly when a start would refuse it.
//
// The settings file that last started (SETTINGS.last-good, beside it) is kept too: a saved
// change that passed every check can still fail at start (the hardware it names is gone), and
// then easecamd starts with the last working settings instead of not at all.
enum class SettingsSource {
    kSaved,        // the settings file
    kLastWorking,  // SETTINGS.last-good (none: no saved settings at all)
};

class ConfigStack {
public:
    // `file_errors` gets what is wrong with either file, `partial` what could be read of them
    // (for the LED of the configuration error).
    static Expected<ConfigStack> assemble(const std::vector<Setting>& presets, const std::string& file_path,
                                          const std::vector<Setting>& overrides, std::string& file_errors,
                                          Config& partial, SettingsSource source = SettingsSource::kSaved);
    // A configuration given whole (tests, in-process daemons): it cannot save changes.
    static ConfigStack fixed(const Config& config);

    const Config& config() const { return config_; }  // what a start would assemble now
    const std::string& settings_path() const { return settings_path_; }
    const std::string& settings_text() const { return settings_text_; }
    // Checks `key = value` as a change of the settings file; nothing is written.
    ConfigChange change(std::string_view key, std::string_view value) const;
    // Takes the change as saved (after its settings_text was written to settings_path()).
    void accept(const ConfigChange& change);

    // SETTINGS.last-good ("" without a settings file).
    std::string last_working_path() const;
    // After a start that worked: these settings become the last working ones (written only
    // when they differ from what is there).
    Status save_last_working() const;
    // Assembled from the last working settings while the saved file holds something else.
    bool is_fallback() const { return source_ == SettingsSource::kLastWorking && saved_text_ != settings_text_; }
    // The saved file's keys whose values are not in force here (what a fallback left out).
    std::vector<Setting> saved_but_not_in_force() const;

private:
    Expected<Config> with_settings(std::string_view settings_text) const;

    Config after_file_;               // defaults, presets, the configuration file
    std::vector<Setting> overrides_;  // --set and the shortcuts
    std::string settings_path_;       // "" = changes cannot be saved
    std::string settings_text_;
    std::string saved_text_;  // the settings file as read (differs from settings_text_ in a fallback)
    SettingsSource source_ = SettingsSource::kSaved;
    Config config_;
};

}  // namespace easecam::firmware
