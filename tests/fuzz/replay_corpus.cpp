// Replays a libFuzzer target's seed corpus without libFuzzer, so that ctest (and with it the
// sanitizer stage of scripts/test.sh) runs every seed through the same LLVMFuzzerTestOneInput
// that scripts/fuzz.sh fuzzes: a crash, a sanitizer report or an exception other than InputError
// (which escapes load_and_inspect and ends the program) fails the test. Usage:
//   replay_<target> <corpus dir or file>...   (tests/CMakeLists.txt builds one per fuzz target)
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_input_files.h"

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv);
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> inputs;
  for (int a = 1; a < argc; ++a) {
    if (fs::is_directory(argv[a])) {
      for (const fs::directory_entry& entry : fs::directory_iterator(argv[a]))
        if (entry.is_regular_file()) inputs.push_back(entry.path());
    } else {
      inputs.emplace_back(argv[a]);
    }
  }
  std::sort(inputs.begin(), inputs.end());  // a fixed order, so a failure names the same input
  // An empty corpus would make the test pass without running anything.
  if (inputs.empty()) {
    std::fprintf(stderr, "fuzz replay: no inputs\n");
    return 1;
  }
  LLVMFuzzerInitialize(&argc, &argv);
  for (const fs::path& input : inputs) {
    std::ifstream in(input, std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "fuzz replay: cannot read %s\n", input.c_str());
      return 1;
    }
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::fprintf(stderr, "fuzz replay: %s (%zu bytes)\n", input.c_str(), bytes.size());
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  }
  fs::remove_all(facerad::fuzz::scratch());
  std::printf("fuzz replay: %zu inputs, no crash, no report, no unexpected exception\n", inputs.size());
  return 0;
}
