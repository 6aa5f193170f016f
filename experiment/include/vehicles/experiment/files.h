// Writing result files so that a reader (or a crash) never sees a partial one, and so that an
// output given as a device, a FIFO, standard output or a link goes where the user meant.
#pragma once

#include <memory>
#include <ostream>
#include <streambuf>
#include <string>
#include <vector>

namespace vehicles::experiment {

// An output file, by what its path names:
// - a regular file, or a path where nothing is yet: written to path + ".tmp" beside it, synced
//   to disk and renamed over it, so that readers see the old file or the new one, never a
//   partial one (the temporary file is removed if the output is not committed);
// - a symbolic link (to either): the same for the file it points to; the link stays a link;
// - "-": standard output; a character device (/dev/null), a FIFO: written as a stream, in
//   place (nothing is renamed; a FIFO waits for its reader);
// - anything else (a folder, a socket, a block device) is refused when opened.
// Every write error, also one that shows only when the data is flushed or the file closed
// (/dev/full), throws std::runtime_error naming the path and the system's reason.
class OutputFile {
 public:
  explicit OutputFile(std::string path);  // "" makes a disabled output that writes nothing
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile();

  bool enabled() const { return !path_.empty(); }
  std::ostream& stream();
  // Ends the output: flushes, closes and checks; syncs and renames a regular file into place.
  void commit();

 private:
  // A buffer over a file descriptor that keeps the first write error (with its errno), which
  // an ofstream forgets.
  class Buffer : public std::streambuf {
   public:
    Buffer(int fd, std::string path);
    bool flushAll();                                     // false after any write error
    const std::string& error() const { return error_; }  // "" while none

   protected:
    int_type overflow(int_type c) override;
    int sync() override { return flushAll() ? 0 : -1; }

   private:
    int fd_;
    std::string path_, error_;
    std::vector<char> data_;
  };

  std::string path_;    // as given
  std::string target_;  // where the data goes in the end (a link's target)
  std::string tmp_;     // "" when written in place (a stream)
  int fd_ = -1;
  std::unique_ptr<Buffer> buffer_;
  std::unique_ptr<std::ostream> stream_;
  bool to_stdout_ = false;
  bool committed_ = false;
};

// Writes content to path as OutputFile does (atomically for a regular file).
void writeFileAtomically(const std::string& path, const std::string& content);

// Writes all of data to the open file descriptor fd (retrying short writes and EINTR).
// Throws std::runtime_error naming path and the system's reason.
void writeAll(int fd, const std::string& data, const std::string& path);

// "what path: the system's reason" for the last failed call (errno).
std::string systemError(const std::string& what, const std::string& path);

}  // namespace vehicles::experiment
