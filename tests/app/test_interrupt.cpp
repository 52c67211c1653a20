// Ctrl-C: SIGINT during a long path-traced render stops it within about a second. Without
// --partial nothing is written and the exit status is 130 (128 + SIGINT, as a shell reports an
// interrupted program); with --partial the finished tiles are written as a valid EXR marked
// facerad:partial, and the status is still 130 (the render did not complete). A second Ctrl-C
// exits at once.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>

#include "render/image_io.h"
#include "test_support.h"

extern char** environ;

namespace facerad {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr bool kSanitized = test::kSanitizedBuild;

// The promise is "within a second" of the signal: a tile in flight finishes first (16x16 pixels
// at 4 spp on the Cornell box, a few ms here), then the process exits. 1.5 s allows for a busy
// 2-core CI machine. Under ASan+UBSan everything runs ~10x slower, including process teardown.
const double kStopSeconds = kSanitized ? 6.0 : 1.5;

struct Child {
  pid_t pid = -1;
};

Child spawn_facerad(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<std::string> argv_strings = {test::facerad_binary().string()};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  Child child;
  EXPECT_EQ(posix_spawn(&child.pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  return child;
}

// Waits up to `seconds`; returns the exit status, or -1 (and kills the child) on timeout.
int wait_for(const Child& child, double seconds, double* waited) {
  const auto start = Clock::now();
  int status = 0;
  for (;;) {
    pid_t r = waitpid(child.pid, &status, WNOHANG);
    *waited = std::chrono::duration<double>(Clock::now() - start).count();
    if (r == child.pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (*waited > seconds) {
      kill(child.pid, SIGKILL);
      waitpid(child.pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// A render that would take minutes: the Cornell box at 1024² and 256 spp.
std::vector<std::string> long_render(const fs::path& out) {
  return {"render", (test::source_dir() / "scenes/cornell-box/cornell-box.json").string(), "-o", out.string(),
          "--method", "pathtrace", "--width", "1024", "--height", "1024", "--spp", "256", "-q"};
}

// True once the process has a handler for SIGINT: bit SIGINT − 1 of SigCgt in /proc/PID/status.
bool catches_sigint(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("SigCgt:", 0) == 0) return (std::stoull(line.substr(7), nullptr, 16) >> (SIGINT - 1)) & 1u;
  return false;
}

// Lets the render get going, then returns so that the caller interrupts it. First waits (up to
// 60 s) until facerad has installed its Ctrl-C handler: a SIGINT before that takes the default
// action, which also exits with 130 but prints nothing, and on a loaded machine starting the
// process (dynamic libraries, parsing) took longer than the fixed second this used to wait
// (CI with two builds beside it). Then the fixed wait for loading and the BVH.
void let_it_run(const Child& child) {
  const auto start = Clock::now();
  while (!catches_sigint(child.pid) && Clock::now() - start < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(kSanitized ? 3000 : 1000));
}

TEST(Interrupt, CtrlCStopsARenderQuicklyAndWritesNothing) {
  const fs::path dir = test::scratch_dir();
  Child child = spawn_facerad(long_render(dir / "out.exr"), dir / "log.txt");
  let_it_run(child);
  double waited = 0;
  ASSERT_EQ(waitpid(child.pid, nullptr, WNOHANG), 0) << "the render ended before the interrupt: " << test::read_file(dir / "log.txt");
  kill(child.pid, SIGINT);
  const int status = wait_for(child, kStopSeconds, &waited);
  const std::string log = test::read_file(dir / "log.txt");
  EXPECT_EQ(status, 130) << "after " << waited << " s: " << log;
  EXPECT_LT(waited, kStopSeconds);
  EXPECT_NE(log.find("interrupted"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "out.exr"));
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename(), "log.txt") << "left behind: " << entry.path();
}

TEST(Interrupt, CtrlCWithPartialWritesTheFinishedTiles) {
  const fs::path dir = test::scratch_dir();
  std::vector<std::string> args = long_render(dir / "out.exr");
  args.push_back("--partial");
  Child child = spawn_facerad(args, dir / "log.txt");
  let_it_run(child);
  kill(child.pid, SIGINT);
  double waited = 0;
  // Writing a 1024² float EXR adds a fraction of a second to the stop.
  const int status = wait_for(child, kStopSeconds + 2.0, &waited);
  const std::string log = test::read_file(dir / "log.txt");
  EXPECT_EQ(status, 130) << log;
  ASSERT_TRUE(fs::exists(dir / "out.exr")) << log;
  ImageFileInfo info = read_image_info(dir / "out.exr");
  EXPECT_EQ(info.width, 1024);
  std::string partial;
  for (const auto& [k, v] : info.metadata)
    if (k == "facerad:partial") partial = v;
  EXPECT_NE(partial.find("of 4096 tiles"), std::string::npos) << "64x64 tiles of 16x16, some not done: " << partial;
  // Some tiles were rendered: the image is not all black.
  Image image = read_image(dir / "out.exr");
  float brightest = 0.0f;
  for (float v : image.pixels) brightest = std::max(brightest, v);
  EXPECT_GT(brightest, 0.0f);
}

// Progressive radiosity polls the same flag between shots and between blocks of receivers within
// a shot: the Cornell box cut into ~50k patches (--mesh-area 100 of its 1.9e6) casts ~400k rays
// per shot and would need hours to reach --threshold 1e-9, so only the poll can stop it in time.
TEST(Interrupt, CtrlCStopsProgressiveRadiosityQuicklyAndWritesNothing) {
  const fs::path dir = test::scratch_dir();
  Child child = spawn_facerad({"render", (test::source_dir() / "scenes/cornell-box/cornell-box.json").string(), "-o",
                               (dir / "out.exr").string(), "--method", "progressive", "--mesh-area", "100",
                               "--threshold", "1e-9", "--width", "32", "--height", "32"},
                              dir / "log.txt");
  let_it_run(child);
  ASSERT_EQ(waitpid(child.pid, nullptr, WNOHANG), 0) << "the solve ended before the interrupt: " << test::read_file(dir / "log.txt");
  kill(child.pid, SIGINT);
  double waited = 0;
  const int status = wait_for(child, kStopSeconds, &waited);
  const std::string log = test::read_file(dir / "log.txt");
  EXPECT_EQ(status, 130) << "after " << waited << " s: " << log;
  EXPECT_LT(waited, kStopSeconds);
  EXPECT_NE(log.find("progressive radiosity interrupted"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "out.exr"));
}

TEST(Interrupt, ASecondCtrlCExitsAtOnce) {
  const fs::path dir = test::scratch_dir();
  Child child = spawn_facerad(long_render(dir / "out.exr"), dir / "log.txt");
  let_it_run(child);
  kill(child.pid, SIGINT);
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(child.pid, SIGINT);
  double waited = 0;
  const int status = wait_for(child, kStopSeconds, &waited);
  EXPECT_EQ(status, 130) << test::read_file(dir / "log.txt");
  EXPECT_FALSE(fs::exists(dir / "out.exr"));
}

}  // namespace
}  // namespace facerad
