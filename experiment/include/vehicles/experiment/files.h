// Writing result files so that a reader (or a crash) never sees a partial one.
#pragma once

#include <string>

namespace vehicles::experiment {

// Writes content to path + ".tmp", syncs it to disk and renames it over path, so that readers
// see the old file or the new one, never a partial one. Throws std::runtime_error naming the
// path and the system's reason when it cannot (the temporary file is removed).
void writeFileAtomically(const std::string& path, const std::string& content);

}  // namespace vehicles::experiment
