// Paths in documents, and the documents they name (private to vehicles::sim).
#pragma once

#include <filesystem>
#include <string>

#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"

namespace vehicles::sim::detail {

// A path a document names, relative to the document's folder unless absolute; absolute and
// normalised.
inline std::string resolve(const std::string& base_file, const std::string& path) {
  std::filesystem::path p(path);
  if (p.is_relative()) p = std::filesystem::path(base_file).parent_path() / p;
  return std::filesystem::absolute(p).lexically_normal().string();
}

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
