#include "vehicles/experiment/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace vehicles::experiment {

namespace {

std::string systemError(const std::string& what, const std::string& path) {
  std::string m = what;
  m.append(" ").append(path).append(": ").append(std::strerror(errno));
  return m;
}

}  // namespace

void writeFileAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(systemError("cannot write", tmp));
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string message = systemError("cannot write", tmp);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error(message);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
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
