// Writing result files so that a reader (or a crash) never sees a partial one.
#pragma once

#include <string>

namespace vehicles::experiment {

// Writes content to path + ".tmp", syncs it to disk and renames it over path, so that readers
// see the old file or the new one, never a partial one. Throws std::runtime_error naming the
// path and the system's reason when it cannot (the temporary file is removed).
void writeFileAtomically(const std::string& path, const std::string& content);

// Writes all of data to the open file descriptor fd (retrying short writes and EINTR).
// Throws std::runtime_error naming path and the system's reason.
void writeAll(int fd, const std::string& data, const std::string& path);

// "what path: the system's reason" for the last failed call (errno).
std::string systemError(const std::string& what, const std::string& path);

}  // namespace vehicles::experiment
