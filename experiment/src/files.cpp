#include "vehicles/experiment/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>

namespace vehicles::experiment {

namespace fs = std::filesystem;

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

namespace {

// The file a path ends at after following its symbolic links (a dangling link's target, as a
// path, too); the path itself when it is no link.
std::string followLinks(const std::string& path) {
  fs::path p = path;
  std::error_code ec;
  for (int hops = 0; fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    if (hops == 40) throw std::runtime_error("cannot write " + path + ": too many links");
    const fs::path to = fs::read_symlink(p, ec);
    if (ec) throw std::runtime_error("cannot write " + path + ": " + ec.message());
    p = to.is_absolute() ? to : p.parent_path() / to;
  }
  return p.string();
}

}  // namespace

OutputFile::Buffer::Buffer(int fd, std::string path)
    : fd_(fd), path_(std::move(path)), data_(std::size_t{1} << 16) {
  setp(data_.data(), data_.data() + data_.size());
}

bool OutputFile::Buffer::flushAll() {
  if (error_.empty() && pptr() > pbase()) {
    try {
      writeAll(fd_, std::string(pbase(), pptr()), path_);
    } catch (const std::runtime_error& e) {
      error_ = e.what();
    }
  }
  setp(data_.data(), data_.data() + data_.size());
  return error_.empty();
}

OutputFile::Buffer::int_type OutputFile::Buffer::overflow(int_type c) {
  if (!flushAll()) return traits_type::eof();
  if (!traits_type::eq_int_type(c, traits_type::eof())) {
    *pptr() = traits_type::to_char_type(c);
    pbump(1);
  }
  return traits_type::not_eof(c);
}

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
  if (path_.empty()) {
    stream_ = std::make_unique<std::ostream>(nullptr);  // (writes nothing)
    return;
  }
  if (path_ == "-") {
    to_stdout_ = true;
    return;
  }
  target_ = followLinks(path_);
  std::error_code ec;
  const fs::file_type type = fs::status(target_, ec).type();
  std::string open_path;
  int flags = O_WRONLY | O_CLOEXEC;
  if (type == fs::file_type::character || type == fs::file_type::fifo) {
    open_path = target_;  // (in place, as a stream)
  } else if (type == fs::file_type::regular || type == fs::file_type::not_found) {
    tmp_ = target_ + ".tmp";
    open_path = tmp_;
    flags |= O_CREAT | O_TRUNC;
  } else {
    throw std::runtime_error("cannot write " + path_ + ": it is " +
                             (type == fs::file_type::directory ? "a folder" : "not a file") +
                             " (give a file, a FIFO, a device such as /dev/null, or -)");
  }
  fd_ = ::open(open_path.c_str(), flags, 0644);
  if (fd_ < 0) throw std::runtime_error(systemError("cannot write", open_path));
  buffer_ = std::make_unique<Buffer>(fd_, path_);
  stream_ = std::make_unique<std::ostream>(buffer_.get());
}

OutputFile::~OutputFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !tmp_.empty()) ::unlink(tmp_.c_str());
}

std::ostream& OutputFile::stream() { return to_stdout_ ? std::cout : *stream_; }

void OutputFile::commit() {
  if (!enabled() || committed_) return;
  if (to_stdout_) {
    std::cout.flush();
    if (!std::cout) throw std::runtime_error("cannot write to standard output");
    committed_ = true;
    return;
  }
  if (!buffer_->flushAll()) throw std::runtime_error(buffer_->error());
  // A regular file's data reaches the disk before its name does.
  if (!tmp_.empty() && ::fdatasync(fd_) != 0)
    throw std::runtime_error(systemError("cannot write", path_));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw std::runtime_error(systemError("cannot write", path_));
  if (!tmp_.empty() && std::rename(tmp_.c_str(), target_.c_str()) != 0) {
    throw std::runtime_error(systemError("cannot rename " + tmp_ + " to", target_));
  }
  committed_ = true;
}

void writeFileAtomically(const std::string& path, const std::string& content) {
  OutputFile out(path);
  out.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  out.commit();
}

}  // namespace vehicles::experiment
