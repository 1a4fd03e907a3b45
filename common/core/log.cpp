#include "common/core/log.hpp"

#include <cstdlib>

#include "common/core/error.hpp"

namespace valvesim::log {

void set_level(const std::string& name) {
  const auto level = spdlog::level::from_str(name);
  if (level == spdlog::level::off && name != "off") {
    throw Error("unknown log level", {.field = "log-level", .value = name},
                "use one of trace, debug, info, warn, error, off");
  }
  spdlog::set_level(level);
}

void init_from_environment() {
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  if (const char* env = std::getenv("VALVESIM_LOG_LEVEL")) set_level(env);
}

}  // namespace valvesim::log
