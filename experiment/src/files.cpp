#include "vehicles/experiment/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace vehicles::experiment {

std::string systemError(const std::string& what, const std::string& path) {
  std::string m = what;
  m.append(" ").append(path).append(": ").append(std::strerror(errno));
  return m;
}

void writeAll(int fd, const std::string& data, const std::string& path) {
  const char* p = data.data();
  std::size_t left = data.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(systemError("cannot write", path));
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

void writeFileAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(systemError("cannot write", tmp));
  try {
    writeAll(fd, content, tmp);
  } catch (const std::runtime_error&) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::fdatasync(fd) != 0 || ::close(fd) != 0) {
    const std::string message = systemError("cannot write", tmp);
    ::unlink(tmp.c_str());
    throw std::runtime_error(message);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string message = systemError("cannot rename " + tmp + " to", path);
    ::unlink(tmp.c_str());
    throw std::runtime_error(message);
  }
}

}  // namespace vehicles::experiment
