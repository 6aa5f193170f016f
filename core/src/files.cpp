#include "vehicles/core/files.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "vehicles/core/errors.h"

namespace vehicles {

namespace fs = std::filesystem;

namespace {

std::string kindOf(fs::file_type type) {
  switch (type) {
    case fs::file_type::directory:
      return "a folder";
    case fs::file_type::character:
      return "a character device";
    case fs::file_type::block:
      return "a block device";
    case fs::file_type::fifo:
      return "a FIFO (named pipe)";
    case fs::file_type::socket:
      return "a socket";
    default:
      return "not a regular file";
  }
}

// A size in bytes as people read it.
std::string bytesText(std::uintmax_t bytes) {
  std::ostringstream out;
  out.precision(3);
  if (bytes >= (std::uintmax_t{1} << 30)) {
    out << static_cast<double>(bytes) / static_cast<double>(std::uintmax_t{1} << 30) << " GiB";
  } else {
    out << static_cast<double>(bytes) / static_cast<double>(std::uintmax_t{1} << 20) << " MiB";
  }
  return out.str();
}

}  // namespace

void checkRegularFile(const std::string& path, std::uintmax_t limit_bytes,
                      const std::string& what) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);  // (follows links)
  if (ec || status.type() == fs::file_type::not_found) {
    throw ConfigError(path, "", what, "no such file (" + (ec ? ec.message() : "not found") + ")");
  }
  if (status.type() != fs::file_type::regular) {
    throw ConfigError(path, "", what + " (a regular file)", kindOf(status.type()));
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw ConfigError(path, "", what, "a file whose size cannot be read: " + ec.message());
  if (size > limit_bytes) {
    throw ConfigError(path, "", what + " of at most " + bytesText(limit_bytes),
                      "a file of " + bytesText(size));
  }
}

std::string readRegularFile(const std::string& path, std::uintmax_t limit_bytes,
                            const std::string& what) {
  checkRegularFile(path, limit_bytes, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError(path, "", what, std::string("an error opening it: ") + std::strerror(errno));
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) {
    throw ConfigError(path, "", what, std::string("a read error: ") + std::strerror(errno));
  }
  return buffer.str();
}

std::string resolvePath(const std::string& base_file, const std::string& path) {
  fs::path p(path);
  if (p.is_relative()) p = fs::path(base_file).parent_path() / p;
  return fs::absolute(p).lexically_normal().string();
}

}  // namespace vehicles
