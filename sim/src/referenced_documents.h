// Reading the documents a document names (private to vehicles::sim; their paths resolve with
// core's resolvePath).
#pragma once

#include <string>

#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"

namespace vehicles::sim::detail {

// Reads a file that a document names at `pointer`; when it cannot be read (missing, not a
// regular file, too large), the error is the naming document's, at that key. (Errors inside the
// file name the file itself.)
inline Json loadReferenced(const std::string& path, const std::string& referrer,
                           const std::string& pointer, const std::string& what) {
  try {
    return loadJsonFile(path);
  } catch (const ConfigError& e) {
    if (e.file() != path || !e.pointer().empty() || e.expected().rfind("a JSON file", 0) != 0) {
      throw;
    }
    throw ConfigError(referrer, pointer, what + " (" + path + ")", e.found());
  }
}

}  // namespace vehicles::sim::detail
