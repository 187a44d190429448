// Tests that run `quasar` as a user does, as a subprocess: a scratch folder
// per test with a small Cornell box, spawning with output to files and a
// timeout, and image checks on the files written (tests/render/test_production.cpp,
// tests/mpi/test_mpi.cpp).
#pragma once
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "image/image_io.h"

namespace quasar::test {

namespace fs = std::filesystem;

inline const std::string kQuasar = std::string(QUASAR_BINARY_DIR) + "/quasar";

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A folder per test, with a 32 x 32 Cornell box (fast on any device).
struct Workdir {
  fs::path dir;
  std::string scene;
  explicit Workdir(const std::string& prefix = "quasar_prod_") {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fs::temp_directory_path() / (prefix + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
    nlohmann::json s = nlohmann::json::parse(read_text(std::string(QUASAR_SOURCE_DIR) + "/scenes/cornell_box.json"));
    s["camera"]["resolution"] = {32, 32};
    scene = (dir / "box.json").string();
    std::ofstream(scene) << s.dump(2);
  }
  ~Workdir() {
    if (!::testing::Test::HasFailure()) fs::remove_all(dir);
  }
  std::string operator/(const std::string& f) const { return (dir / f).string(); }
};

struct Child {
  pid_t pid = -1;
  std::string out_path, err_path;
};

// Starts `args` (args[0] the program) with stdout and stderr to files and
// `env` added ("NAME=value").
inline Child spawn(const std::vector<std::string>& args, const std::string& out, const std::string& err,
            const std::vector<std::string>& env = {}) {
  Child c;
  c.out_path = out;
  c.err_path = err;
  c.pid = ::fork();
  if (c.pid == 0) {
    int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0) ::_exit(126);
    ::dup2(o, 1);
    ::dup2(e, 2);
    for (const auto& kv : env) ::putenv(const_cast<char*>(kv.c_str()));
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return c;
}

// The exit status (or 128 + signal when killed), waiting at most `timeout_s`.
inline int wait_for(Child& c, double timeout_s = 120) {
  auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  while (true) {
    pid_t r = ::waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) break;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      ::kill(c.pid, SIGKILL);
      ::waitpid(c.pid, &status, 0);
      ADD_FAILURE() << "child did not finish within " << timeout_s << " s";
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
}

// Waits until the child's stderr holds `needle` (a progress line, say);
// a test failure (returned as false) after `timeout_s`.
inline ::testing::AssertionResult wait_for_stderr(const Child& c, const std::string& needle, double timeout_s = 60) {
  auto t0 = std::chrono::steady_clock::now();
  while (read_text(c.err_path).find(needle) == std::string::npos) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s)
      return ::testing::AssertionFailure() << "no \"" << needle << "\" within " << timeout_s
                                           << " s: " << read_text(c.err_path);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return ::testing::AssertionSuccess();
}

struct Proc {
  int rc = -1;
  std::string out, err;
};

// Runs `args` (args[0] the program) in the background of `w`, waits, and
// returns its status and output.
inline Proc run_program(const Workdir& w, const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
  static int n = 0;
  ++n;
  Child c = spawn(args, w / ("out" + std::to_string(n) + ".txt"), w / ("err" + std::to_string(n) + ".txt"), env);
  Proc r;
  r.rc = wait_for(c);
  r.out = read_text(c.out_path);
  r.err = read_text(c.err_path);
  return r;
}

// `quasar ARGS`; a render gets QUASAR_TEST_DEVICE's --device when it is set.
inline Proc run(const Workdir& w, std::vector<std::string> args, const std::vector<std::string>& env = {}) {
  args.insert(args.begin(), kQuasar);
  if (args.size() > 1 && args[1] == "render" && std::getenv("QUASAR_TEST_DEVICE")) {
    args.push_back("--device");
    args.push_back(std::getenv("QUASAR_TEST_DEVICE"));
  }
  return run_program(w, args, env);
}

inline std::vector<std::string> render_args(const Workdir& w, const std::string& out, std::vector<std::string> extra) {
  std::vector<std::string> a = {"render", w.scene, "--out", out, "--spp-per-pass", "1"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Every channel of every layer of an EXR (all its pixels, as floats).
inline std::vector<float> pixels(const std::string& exr) { return read_image(exr).pixels; }

inline void expect_bit_identical(const std::string& a, const std::string& b) {
  std::vector<float> pa = pixels(a), pb = pixels(b);
  ASSERT_EQ(pa.size(), pb.size()) << a << " vs " << b;
  ASSERT_FALSE(pa.empty());
  size_t differ = 0;
  for (size_t i = 0; i < pa.size(); ++i) differ += std::memcmp(&pa[i], &pb[i], sizeof(float)) != 0;
  EXPECT_EQ(differ, 0u) << a << " and " << b << " differ in " << differ << " of " << pa.size() << " values";
}

inline void expect_finite_nonzero(const std::string& exr) {
  std::vector<float> p = pixels(exr);
  ASSERT_FALSE(p.empty()) << exr;
  double sum = 0;
  size_t bad = 0;
  for (float v : p) {
    bad += !std::isfinite(v);
    sum += std::isfinite(v) ? v : 0.0;
  }
  EXPECT_EQ(bad, 0u) << exr;
  EXPECT_GT(sum, 0.0) << exr;
}

}  // namespace quasar::test
