// Runs a fuzz target (LLVMFuzzerTestOneInput, linked in) once on each given file, or on each
// file of a given folder, without libFuzzer: the regression test of the builds without it (GCC's).
// Each input is named before it runs; one that crashes fails the process as it would under the
// fuzzer, and one that runs longer than the fuzzer's -timeout fails it too.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

constexpr unsigned kTimeoutS = 10;  // as the fuzzing test's -timeout

// The input being run, for the alarm handler (which may only use async-signal-safe calls).
char current_input[4096];

void onAlarm(int) {
  const char prefix[] = "replay: timeout (over 10 s) on ";
  [[maybe_unused]] ssize_t ignored = ::write(STDERR_FILENO, prefix, sizeof prefix - 1);
  ignored = ::write(STDERR_FILENO, current_input, std::strlen(current_input));
  ignored = ::write(STDERR_FILENO, "\n", 1);
  ::_exit(1);
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) {
    if (fs::is_directory(argv[i])) {
      for (const auto& entry : fs::directory_iterator(argv[i])) {
        if (entry.is_regular_file()) inputs.push_back(entry.path());
      }
    } else {
      inputs.emplace_back(argv[i]);
    }
  }
  // Nothing to replay means a wrong path, not a pass.
  if (inputs.empty()) {
    std::cerr << "usage: " << argv[0] << " FILE_OR_FOLDER... (no input found)\n";
    return 2;
  }
  std::sort(inputs.begin(), inputs.end());
  ::signal(SIGALRM, onAlarm);
  for (const fs::path& path : inputs) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      std::cerr << "replay: cannot read " << path.string() << "\n";
      return 2;
    }
    const std::vector<char> bytes{std::istreambuf_iterator<char>(in), {}};
    const std::string name = path.string();
    std::memcpy(current_input, name.c_str(), std::min(name.size() + 1, sizeof current_input - 1));
    std::cout << "replay: " << name << std::endl;  // (flushed: a crash names its input)
    ::alarm(kTimeoutS);
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    ::alarm(0);
  }
  std::cout << "replay: " << inputs.size() << " inputs ran clean\n";
  return 0;
}
