// Paths in experiment documents (private to vehicles::experiment).
#pragma once

#include <filesystem>
#include <string>

namespace vehicles::experiment::detail {

// A path a document names, relative to the document's folder unless absolute; absolute and
// normalised.
inline std::string resolve(const std::string& base_file, const std::string& path) {
  std::filesystem::path p(path);
  if (p.is_relative()) p = std::filesystem::path(base_file).parent_path() / p;
  return std::filesystem::absolute(p).lexically_normal().string();
}

}  // namespace vehicles::experiment::detail
