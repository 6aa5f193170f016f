#include "data_dir.h"

#include <system_error>

namespace vehicles::cli {

namespace {

namespace fs = std::filesystem;

// A file every copy of the data holds.
const fs::path kMarker = fs::path("configs") / "robots" / "epuck.json";

// <executable's folder>/VEHICLES_DATA_FROM_BIN ("../share/vehicles" for the GNU layout), or ""
// when the executable's path cannot be read.
fs::path installedDir() {
  std::error_code error;
  const fs::path exe = fs::canonical("/proc/self/exe", error);
  if (error) return {};
  return (exe.parent_path() / VEHICLES_DATA_FROM_BIN).lexically_normal();
}

bool holdsData(const fs::path& dir) {
  std::error_code error;
  return !dir.empty() && fs::is_regular_file(dir / kMarker, error);
}

}  // namespace

std::optional<fs::path> dataDir() {
  std::error_code error;
  for (const fs::path& dir : {installedDir(), fs::path(VEHICLES_SOURCE_DIR)}) {
    if (holdsData(dir)) {
      const fs::path canonical = fs::canonical(dir, error);
      return error ? dir : canonical;
    }
  }
  return std::nullopt;
}

std::string dataDirNotFound() {
  const fs::path installed = installedDir();
  return "error: no data folder: expected " + kMarker.string() + " in " +
         (installed.empty() ? std::string("the executable's ../share/vehicles")
                            : installed.string()) +
         " (an installed vehicles) or in " + VEHICLES_SOURCE_DIR +
         " (the source tree it was built from), found neither";
}

}  // namespace vehicles::cli
