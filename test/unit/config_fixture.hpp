// Shared by the config-block tests: a block of a YAML text loaded by its
// loader, and the one-line ConfigError a load gives.
#pragma once

#include <functional>
#include <string>

#include "floe/core/config.hpp"

namespace floe::test {

// The block `key` of `yaml` (file name run.yaml) loaded into a default Config by loader(reader, config).
template <class Config, class Loader>
Config load_block(const std::string& yaml, const std::string& key, Loader loader) {
  const auto doc = floe::core::ConfigDocument::from_string(yaml, "run.yaml");
  Config config;
  loader(doc.section(key), config);
  return config;
}

// The message of the ConfigError `f` throws; "no error" when it throws none.
inline std::string config_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const floe::core::ConfigError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace floe::test
