// Helpers shared by all test executables: paths, scratch directories, running the CLI.
#pragma once
#include <filesystem>
#include <string>

namespace facerad::test {

// True in the AddressSanitizer build (the sanitizer stage of scripts/test.sh: GCC defines
// __SANITIZE_ADDRESS__, clang answers __has_feature), where every step runs ~10x slower and a
// few tests run a smaller size of the same case.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitizedBuild = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kSanitizedBuild = true;
#else
inline constexpr bool kSanitizedBuild = false;
#endif
#else
inline constexpr bool kSanitizedBuild = false;
#endif

std::filesystem::path source_dir();            // the repository root
std::filesystem::path shared_dir();            // ../shared beside the repository (may not exist)
std::filesystem::path facerad_binary();        // the built `facerad`
// A fresh empty directory under the build tree, unique per test (named after the running test).
std::filesystem::path scratch_dir();
void write_file(const std::filesystem::path& path, const std::string& contents);
std::string read_file(const std::filesystem::path& path);

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr, interleaved
};
// Runs `facerad <args>` (args already shell-quoted as needed) and captures its output.
CommandResult run_facerad(const std::string& args);

// The mean over an image file's pixels of (R + G + B) / 3: a per-surface figure when the camera
// sees one surface.
double mean_luminance(const std::filesystem::path& image_path);

}  // namespace facerad::test
