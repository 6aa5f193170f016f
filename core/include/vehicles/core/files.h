// Reading input files whole, safely: only regular files (a device such as /dev/zero, a FIFO or
// a folder would never end or make no sense as a document), and none past a stated size.
#pragma once

#include <cstdint>
#include <string>

namespace vehicles {

// The largest JSON document any reader accepts, bytes (the largest shipped config is a few KB;
// a world saved with 100,000 robots is about 30 MB).
inline constexpr std::uintmax_t kMaxDocumentBytes = std::uintmax_t{256} << 20;
// The largest table (runs.csv) or journal a reader accepts, bytes.
inline constexpr std::uintmax_t kMaxTableBytes = std::uintmax_t{4} << 30;

// The whole content of a regular file. Throws ConfigError(path, "", ...) naming what it is
// instead (a missing file, a folder, a character device, a FIFO, a socket), the system's reason
// when it cannot be read, or its size when it is larger than limit_bytes; `what` names the
// kind of file expected ("a JSON file", "a CSV table").
std::string readRegularFile(const std::string& path, std::uintmax_t limit_bytes,
                            const std::string& what);

// A path a document names, relative to the document's folder unless absolute; absolute and
// normalised.
std::string resolvePath(const std::string& base_file, const std::string& path);

// Throws the same errors as readRegularFile, without reading the file (for readers that stream
// it).
void checkRegularFile(const std::string& path, std::uintmax_t limit_bytes, const std::string& what);

}  // namespace vehicles
