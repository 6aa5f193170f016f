// Fuzz target: any bytes as a JSON document of any kind, checked exactly as `vehicles validate`
// checks a file (experiment::validateAnyFile: the kind by its keys, then the full reader, a
// scenario built with its robot models and vehicles, an experiment with every level and cell).
//
// A ConfigError is the documented answer to bad input (validate prints it); anything else
// escaping, a sanitizer report, a hang or an allocation past the fuzzer's limits is a finding.
//
// The readers take paths (and resolve a document's includes next to it), so each input is
// written to a file in a scratch folder that mirrors configs/: the input's folder holds a link
// to every shipped config, and the folders beside it link to configs/'s, so that the includes
// of the seeds ("world.json", "../robots/epuck.json") resolve as they do in configs/.
#include <fcntl.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "vehicles/builtins.h"
#include "vehicles/core/errors.h"
#include "vehicles/experiment/documents.h"

namespace {

namespace fs = std::filesystem;

// Larger inputs are skipped: libFuzzer runs with -max_len=65536, and a replayed file past it
// tests nothing the size-capped fuzzing could have found.
constexpr std::size_t kMaxInputBytes = std::size_t{64} << 10;

// The scratch folder with its mirror of configs/, made on first use.
class Workspace {
 public:
  Workspace() {
    // VEHICLES_FUZZ_SCRATCH: a folder the caller owns (tests/fuzz/run_fuzz.py), with one
    // subfolder per process (libFuzzer's -jobs run several); otherwise a fresh folder in
    // memory-backed /dev/shm when there is one, removed at exit.
    if (const char* given = std::getenv("VEHICLES_FUZZ_SCRATCH"); given && *given) {
      root_ = fs::path(given) / ("documents-" + std::to_string(::getpid()));
      fs::remove_all(root_);
      fs::create_directories(root_);
    } else {
      const fs::path base =
          fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
      std::string pattern = (base / "vehicles-fuzz-XXXXXX").string();
      if (!::mkdtemp(pattern.data())) throw std::runtime_error("cannot make " + pattern);
      root_ = pattern;
      owned_ = true;
    }
    const fs::path configs = fs::path(VEHICLES_SOURCE_DIR) / "configs";
    const fs::path mirror = root_ / "configs";
    const fs::path inputs = mirror / "fuzz";
    fs::create_directories(inputs);
    for (const auto& folder : fs::directory_iterator(configs)) {
      if (!folder.is_directory()) continue;
      fs::create_directory_symlink(folder.path(), mirror / folder.path().filename());
      for (const auto& file : fs::directory_iterator(folder.path())) {
        const fs::path link = inputs / file.path().filename();
        if (file.path().extension() == ".json" && !fs::exists(link)) {
          fs::create_symlink(file.path(), link);
        }
      }
    }
    input_ = (inputs / "input.json").string();
  }
  ~Workspace() {
    std::error_code ignored;
    if (owned_) fs::remove_all(root_, ignored);
  }
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  // Replaces the input file's content (plain POSIX calls: this runs thousands of times a
  // second).
  const std::string& write(const std::uint8_t* data, std::size_t size) {
    const int fd = ::open(input_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error("cannot write " + input_);
    for (std::size_t done = 0; done < size;) {
      const ssize_t n = ::write(fd, data + done, size - done);
      if (n <= 0) {
        ::close(fd);
        throw std::runtime_error("cannot write " + input_);
      }
      done += static_cast<std::size_t>(n);
    }
    ::close(fd);
    return input_;
  }

  const vehicles::Registry& registry() const { return registry_; }

 private:
  fs::path root_;
  bool owned_ = false;
  std::string input_;
  const vehicles::Registry registry_ = vehicles::builtinRegistry();
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > kMaxInputBytes) return 0;
  static Workspace workspace;
  const std::string& path = workspace.write(data, size);
  try {
    vehicles::experiment::validateAnyFile(path, workspace.registry());
  } catch (const vehicles::ConfigError&) {
    // what `vehicles validate` reports for bad input
  }
  return 0;
}
