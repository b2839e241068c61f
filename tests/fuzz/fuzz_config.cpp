// Fuzz target: easecamd's configuration file (inih underneath, then every key's own parser,
// the drop and stall lists of the recorded camera included), and printing the result back.
#include <cstdint>
#include <string>

#include "config.h"
#include "fuzz_support.h"
#include "fuzz_targets.h"

namespace easecam::fuzz {

int config_file(const uint8_t* data, std::size_t size) {
    auto config = firmware::parse_config(as_text(data, size), "fuzz.conf");
    if (!config) return 0;
    // What was accepted prints back as key = value lines that parse to the same configuration.
    const nlohmann::json values = firmware::config_to_json(config.value());
    (void)values.dump();  // as easecamd writes it into every take's analysis.json
    std::string text;
    std::string section;
    for (const auto& [key, value] : values.items()) {
        const std::string s = key.substr(0, key.find('.'));
        if (s != section) text += "[" + (section = s) + "]\n";
        const std::string v = value.get<std::string>();
        if (!v.empty()) text += key.substr(key.find('.') + 1) + " = " + v + "\n";
    }
    auto again = firmware::parse_config(text, "again.conf");
    if (again && firmware::config_to_json(again.value()) != values) __builtin_trap();
    return 0;
}

}  // namespace easecam::fuzz
