// test_production.cpp: `quasar` as a user runs it, as a subprocess
// (docs/production.md): SIGINT mid-render writes the image so far and exits
// 128 + 2; an error mid-render writes the passes done and fails; a
// checkpointed and resumed render is bit-identical to an uninterrupted one
// (path tracer and standard method), and a checkpoint of another render is
// refused naming the difference; `--log json` gives one record per pass;
// a refused device allocation and a kernel build error give clear messages
// and a non-zero exit; `quasar compare --json` output and exit status.
// QUASAR_TEST_DEVICE selects the device (as for the other render tests).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "cl/runtime.h"
#include "image/image_io.h"
#include "render/checkpoint.h"
#include "tests/subprocess.h"

namespace fs = std::filesystem;
using namespace quasar;
using namespace quasar::test;


// Renders with `extra` under a 60 s budget, sends SIGINT 2 s after the first
// pass, and checks the exit status, the image and the checkpoint written on
// the way out.
void expect_interrupt_keeps_the_passes(const Workdir& w, const std::vector<std::string>& extra) {
  std::vector<std::string> args = {kQuasar};
  for (auto& a : render_args(w, w / "int.exr", {"--time", "60", "--checkpoint", w / "int.ckpt"})) args.push_back(a);
  args.insert(args.end(), extra.begin(), extra.end());
  if (std::getenv("QUASAR_TEST_DEVICE")) args.insert(args.end(), {"--device", std::getenv("QUASAR_TEST_DEVICE")});
  Child c = spawn(args, w / "out.txt", w / "err.txt");
  // Wait for the first progress line (the first pass is done), then ~2 s more.
  ASSERT_TRUE(wait_for_stderr(c, "pass 1 "));
  std::this_thread::sleep_for(std::chrono::seconds(2));
  ASSERT_EQ(::kill(c.pid, SIGINT), 0);
  int rc = wait_for(c, 30);
  std::string err = read_text(c.err_path);
  EXPECT_EQ(rc, 128 + SIGINT) << err;
  EXPECT_NE(err.find("interrupted by signal 2"), std::string::npos) << err;
  ASSERT_TRUE(fs::exists(w / "int.exr")) << err;
  expect_finite_nonzero(w / "int.exr");
  // The checkpoint written on the way out holds the same passes as the image.
  Checkpoint ck = read_checkpoint(w / "int.ckpt");
  EXPECT_GE(ck.film.passes, 1);
  std::vector<float> img = image_layer(read_image(w / "int.exr"), "");
  EXPECT_EQ(ck.film.layer(LAYER_BEAUTY), img);
}

TEST(Production, SigintWritesTheImageSoFarAndExits130) {
  Workdir w;
  expect_interrupt_keeps_the_passes(w, {});
}

// The same with photon passes overlapping (photon/photon_map.h): the next
// pass's photons are in flight when the signal stops the loop.
TEST(Production, SigintDuringThePhotonPipeline) {
  Workdir w;
  expect_interrupt_keeps_the_passes(w, {"--method", "standard", "--photons", "200000", "--photon-pipeline", "on"});
}

TEST(Production, CheckpointResumeIsBitIdenticalPathTracer) {
  Workdir w;
  Proc full = run(w, render_args(w, w / "full.exr", {"--spp", "8", "--checkpoint", w / "full.ckpt", "--quiet"}));
  ASSERT_EQ(full.rc, 0) << full.err;
  Proc half = run(w, render_args(w, w / "half.exr", {"--spp", "4", "--checkpoint", w / "half.ckpt", "--quiet"}));
  ASSERT_EQ(half.rc, 0) << half.err;
  EXPECT_EQ(read_checkpoint(w / "half.ckpt").film.passes, 4);
  Proc res = run(w, render_args(w, w / "res.exr", {"--spp", "8", "--resume", w / "half.ckpt"}));
  ASSERT_EQ(res.rc, 0) << res.err;
  EXPECT_NE(res.err.find("resuming"), std::string::npos) << res.err;
  expect_bit_identical(w / "res.exr", w / "full.exr");
  // The half image is not the full one: the comparison can fail.
  EXPECT_NE(pixels(w / "half.exr"), pixels(w / "full.exr"));

  // A checkpoint of another render is refused, naming what differs.
  Proc other = run(w, render_args(w, w / "x.exr", {"--spp", "8", "--seed", "5", "--resume", w / "half.ckpt"}));
  EXPECT_NE(other.rc, 0);
  EXPECT_NE(other.err.find("seed: checkpoint 1, this render 5"), std::string::npos) << other.err;
  EXPECT_FALSE(fs::exists(w / "x.exr"));
  std::ofstream(w / "bad.ckpt") << "garbage";
  Proc bad = run(w, render_args(w, w / "x.exr", {"--spp", "8", "--resume", w / "bad.ckpt"}));
  EXPECT_NE(bad.rc, 0);
  EXPECT_NE(bad.err.find("not a quasar checkpoint"), std::string::npos) << bad.err;
}

TEST(Production, CheckpointResumeIsBitIdenticalStandardMethod) {
  Workdir w;
  std::vector<std::string> m = {"--method", "standard", "--bdd", "1", "--photons", "20000", "--quiet"};
  auto with = [&](std::vector<std::string> a) {
    a.insert(a.end(), m.begin(), m.end());
    return a;
  };
  Proc full = run(w, render_args(w, w / "full.exr", with({"--spp", "4"})));
  ASSERT_EQ(full.rc, 0) << full.err;
  Proc half = run(w, render_args(w, w / "half.exr", with({"--spp", "2", "--checkpoint", w / "half.ckpt"})));
  ASSERT_EQ(half.rc, 0) << half.err;
  Proc res = run(w, render_args(w, w / "res.exr", with({"--spp", "4", "--resume", w / "half.ckpt"})));
  ASSERT_EQ(res.rc, 0) << res.err;
  expect_bit_identical(w / "res.exr", w / "full.exr");
  expect_bit_identical(w / "res.layers.exr", w / "full.layers.exr");
  Proc bdd = run(w, render_args(w, w / "x.exr",
                               {"--spp", "4", "--method", "standard", "--bdd", "2", "--photons", "20000",
                                "--resume", w / "half.ckpt"}));
  EXPECT_NE(bdd.rc, 0);
  EXPECT_NE(bdd.err.find("bdd: checkpoint 1, this render 2"), std::string::npos) << bdd.err;
}

TEST(Production, ErrorMidRenderWritesThePassesDoneThenFails) {
  Workdir w;
  Proc four = run(w, render_args(w, w / "four.exr", {"--spp", "4", "--quiet"}));
  ASSERT_EQ(four.rc, 0) << four.err;
  Proc fail = run(w, render_args(w, w / "fail.exr", {"--spp", "8", "--checkpoint", w / "fail.ckpt", "--quiet"}),
                 {"QUASAR_TEST_FAIL_PASS=4"});
  EXPECT_EQ(fail.rc, 1) << fail.err;
  EXPECT_NE(fail.err.find("simulated device failure"), std::string::npos) << fail.err;
  EXPECT_NE(fail.err.find("the image so far"), std::string::npos) << fail.err;
  expect_bit_identical(w / "fail.exr", w / "four.exr");
  EXPECT_EQ(read_checkpoint(w / "fail.ckpt").film.passes, 4);
  // A failure before any pass writes nothing.
  Proc none = run(w, render_args(w, w / "none.exr", {"--spp", "8", "--quiet"}), {"QUASAR_TEST_FAIL_PASS=0"});
  EXPECT_EQ(none.rc, 1);
  EXPECT_FALSE(fs::exists(w / "none.exr"));
}

// Without --spp-per-pass the path tracer takes several samples a pass (its
// QMC samples of a pass stratify; render_job.h, default_spp_per_pass): 32 spp
// are 8 passes of 4; the scene's render block, then the command line, win.
TEST(Production, SamplesPerPassDefaultAndOverrides) {
  Workdir w;
  auto records = [&](const std::vector<std::string>& args, int* last_spp) {
    Proc p = run(w, args);
    EXPECT_EQ(p.rc, 0) << p.err;
    std::istringstream lines(p.out);
    int n = 0;
    for (std::string line; std::getline(lines, line); ++n) *last_spp = nlohmann::json::parse(line)["spp"];
    return n;
  };
  int spp = 0;
  EXPECT_EQ(records({"render", w.scene, "--out", w / "a.exr", "--spp", "32", "--log", "json"}, &spp), 8);
  EXPECT_EQ(spp, 32);
  EXPECT_EQ(records({"render", w.scene, "--out", w / "b.exr", "--spp", "32", "--spp-per-pass", "32", "--log", "json"},
                    &spp), 1);
  EXPECT_EQ(spp, 32);
  EXPECT_EQ(records({"render", w.scene, "--out", w / "c.exr", "--spp", "32", "--method", "standard", "--photons",
                     "1000", "--log", "json"}, &spp), 32);
  nlohmann::json s = nlohmann::json::parse(read_text(w.scene));
  s["render"] = {{"spp_per_pass", 16}};
  std::ofstream(w / "sixteen.json") << s.dump();
  EXPECT_EQ(records({"render", w / "sixteen.json", "--out", w / "d.exr", "--spp", "32", "--log", "json"}, &spp), 2);
  EXPECT_EQ(records({"render", w / "sixteen.json", "--out", w / "e.exr", "--spp", "32", "--spp-per-pass", "8", "--log",
                     "json"}, &spp), 4);
  EXPECT_EQ(spp, 32);
}

// A resume without --spp-per-pass continues the checkpoint's pass size
// where the default for the new --spp differs (render_job.h,
// adopt_checkpoint_pass_size): 16 spp are 8 passes of 2, continued to 64 spp
// in passes of 2 (the default for 64 would be 8), bit for bit the render of
// 64 spp at 2 a pass. Where the samples left are not whole passes of it, the
// resume is refused and names the option that continues it.
TEST(Production, ResumeContinuesTheCheckpointsPassSize) {
  Workdir w;
  auto args = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> a = {"render", w.scene, "--out", out, "--quiet"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  Proc part = run(w, args(w / "part.exr", {"--spp", "16", "--checkpoint", w / "part.ckpt"}));
  ASSERT_EQ(part.rc, 0) << part.err;
  ASSERT_EQ(read_checkpoint(w / "part.ckpt").film.passes, 8);
  Proc full = run(w, args(w / "full.exr", {"--spp", "64", "--spp-per-pass", "2"}));
  ASSERT_EQ(full.rc, 0) << full.err;
  std::vector<std::string> res_args = {"render", w.scene, "--out", w / "res.exr", "--spp", "64", "--resume",
                                       w / "part.ckpt", "--log", "json"};
  Proc res = run(w, res_args);
  ASSERT_EQ(res.rc, 0) << res.err;
  EXPECT_NE(res.err.find("note: resuming with the checkpoint's 2 samples a pass (this render's default: 8)"),
            std::string::npos) << res.err;
  int records = 0;
  std::istringstream lines(res.out);
  for (std::string line; std::getline(lines, line);) records += 1;
  EXPECT_EQ(records, 24) << "48 samples left in passes of 2";
  expect_bit_identical(w / "res.exr", w / "full.exr");
  // To 65 spp instead (the default there: 5 a pass): 49 samples are not whole passes of 2.
  Proc refused = run(w, args(w / "x.exr", {"--spp", "65", "--resume", w / "part.ckpt"}));
  EXPECT_NE(refused.rc, 0);
  EXPECT_NE(refused.err.find("(give --spp-per-pass 2 to continue it)"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(w / "x.exr"));
}

// With --time (and no pass size given) the path tracer's pass starts at 16
// and grows once the first pass shows that the budget holds eight larger
// ones (render_job.h, grown_spp_per_pass); a pass size given stays.
TEST(Production, TimeBudgetGrowsTheDefaultPass) {
  Workdir w;
  auto spp_steps = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> args = {"render", w.scene, "--out", w / "t.exr", "--time", "2", "--width", "16",
                                     "--height", "16", "--log", "json"};
    args.insert(args.end(), extra.begin(), extra.end());
    Proc p = run(w, args);
    EXPECT_EQ(p.rc, 0) << p.err;
    std::vector<int> spp;
    std::istringstream lines(p.out);
    for (std::string line; std::getline(lines, line);) spp.push_back(nlohmann::json::parse(line)["spp"]);
    return spp;
  };
  std::vector<int> grown = spp_steps({});
  ASSERT_GE(grown.size(), 3u);
  EXPECT_EQ(grown[0], 16);
  const int step = grown[1] - grown[0];
  EXPECT_GT(step, 16) << "a 16 x 16 film's pass takes milliseconds: 2 s hold eight passes of 32";
  EXPECT_LE(step, 64);
  for (size_t i = 2; i < grown.size(); ++i) EXPECT_EQ(grown[i] - grown[i - 1], step);
  std::vector<int> fixed = spp_steps({"--spp-per-pass", "16"});
  ASSERT_GE(fixed.size(), 2u);
  for (size_t i = 0; i < fixed.size(); ++i) EXPECT_EQ(fixed[i], 16 * (int)(i + 1));
}

TEST(Production, JsonLogHasOneRecordPerPass) {
  Workdir w;
  Proc pt = run(w, render_args(w, w / "pt.exr", {"--spp", "3", "--log", "json"}));
  ASSERT_EQ(pt.rc, 0) << pt.err;
  std::istringstream lines(pt.out);
  std::string line;
  int n = 0;
  double last_elapsed = -1;
  while (std::getline(lines, line)) {
    ++n;
    nlohmann::json j = nlohmann::json::parse(line);  // throws (fails) on anything but JSON
    EXPECT_EQ(j["type"], "pass");
    EXPECT_EQ(j["pass"], n);
    EXPECT_EQ(j["spp"], n);
    for (const char* k : {"samples_per_s", "photons_per_s", "elapsed_s", "eta_s", "radius", "photons_stored"})
      EXPECT_TRUE(j.contains(k)) << k << " missing: " << line;
    EXPECT_GT(j["samples_per_s"].get<double>(), 0.0);
    EXPECT_GE(j["elapsed_s"].get<double>(), last_elapsed);
    last_elapsed = j["elapsed_s"];
    EXPECT_EQ(j["photons_stored"], 0);
  }
  EXPECT_EQ(n, 3) << pt.out;
  // The progress stays on stderr, as plain lines when stderr is no terminal.
  EXPECT_NE(pt.err.find("pass 1 "), std::string::npos) << pt.err;
  EXPECT_EQ(pt.err.find('\r'), std::string::npos);

  Proc st = run(w, render_args(w, w / "st.exr",
                              {"--spp", "2", "--log", "json", "--method", "standard", "--bdd", "1", "--photons", "20000",
                               "--quiet"}));
  ASSERT_EQ(st.rc, 0) << st.err;
  std::istringstream sl(st.out);
  n = 0;
  while (std::getline(sl, line)) {
    ++n;
    nlohmann::json j = nlohmann::json::parse(line);
    EXPECT_GT(j["photons_stored"].get<long long>(), 0) << line;
    EXPECT_GT(j["photons_per_s"].get<double>(), 0.0) << line;
    EXPECT_GT(j["radius"].get<double>(), 0.0) << line;
  }
  EXPECT_EQ(n, 2);
}

TEST(Production, RefusedPhotonBufferIsAClearError) {
  Workdir w;
  Proc r = run(w, render_args(w, w / "x.exr", {"--spp", "1", "--method", "standard", "--photons", "10000000000"}));
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("error: allocating photon buffer (40000000000 photons of"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("MiB exceeds the largest buffer"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(w / "x.exr"));
}

// A photon map whose device buffer the device allows but whose host side
// (records read back, kd-tree, build scratch: photon/photon_map.cpp) this
// machine cannot hold is refused before the first pass, by name, exit 1.
TEST(Production, PhotonMapBeyondHostMemoryIsAClearError) {
  const DeviceInfo d = select_device("");
  const double phys = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGE_SIZE);
  // At least 200 bytes a photon on the host (2 x 48 + 101), at most 48 on the device.
  const long long capacity = (long long)(phys / 190.0);
  if (capacity > INT_MAX || (double)capacity * 48.0 > 0.9 * (double)std::min(d.max_alloc, d.global_mem))
    GTEST_SKIP() << "no capacity fits " << d.name << "'s buffers but not this machine's memory";
  Workdir w;
  Proc r = run(w, render_args(w, w / "x.exr", {"--spp", "1", "--method", "standard", "--photons", "1000",
                                               "--max-stored", std::to_string(capacity)}));
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("error: host out of memory: a photon map of " + std::to_string(capacity) + " photons needs"),
            std::string::npos) << r.err;
  EXPECT_NE(r.err.find("this machine has"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("pass 1"), std::string::npos) << "refused before the first pass: " << r.err;
  EXPECT_FALSE(fs::exists(w / "x.exr"));
}

TEST(Production, KernelBuildErrorNamesTheFile) {
  Workdir w;
  fs::path kernels = w.dir / "kernels";
  fs::copy(std::string(QUASAR_SOURCE_DIR) + "/kernels", kernels, fs::copy_options::recursive);
  {
    std::ofstream f(kernels / "path_trace.cl", std::ios::app);
    f << "\nthis is not OpenCL C ;\n";
  }
  Proc r = run(w, render_args(w, w / "x.exr", {"--spp", "1"}),
              {"QUASAR_KERNEL_DIR=" + kernels.string(), "QUASAR_CACHE_DIR=" + w / "cache"});
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("path_trace.cl"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("building kernels/path_trace.cl"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(w / "x.exr"));
  // The same copy without the error builds and renders: the failure was the syntax error.
  fs::copy_file(std::string(QUASAR_SOURCE_DIR) + "/kernels/path_trace.cl", kernels / "path_trace.cl",
                fs::copy_options::overwrite_existing);
  Proc ok = run(w, render_args(w, w / "ok.exr", {"--spp", "1", "--quiet"}),
               {"QUASAR_KERNEL_DIR=" + kernels.string(), "QUASAR_CACHE_DIR=" + w / "cache"});
  EXPECT_EQ(ok.rc, 0) << ok.err;
}

TEST(Production, CompareJsonAndExitStatus) {
  Workdir w;
  const int W = 8, H = 4;
  std::vector<float> a((size_t)W * H * 3), b(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    b[i] = 0.5f;
    a[i] = i < a.size() / 2 ? 0.5f : 0.6f;  // rows 2-3 differ by 0.1
  }
  write_exr(w / "a.exr", W, H, {{"", &a}});
  write_exr(w / "b.exr", W, H, {{"", &b}});
  std::ofstream(w / "regions.json") << R"({"top": [0, 0, 8, 2], "bottom": [0, 2, 8, 4]})";
  Proc r = run(w, {"compare", w / "a.exr", w / "b.exr", "--regions", w / "regions.json", "--diff", w / "d.png", "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "quasar-compare/1");
  EXPECT_EQ(j["eps"], 0.01);
  EXPECT_EQ(j["ok"], true);
  const auto& res = j["results"]["a"];
  EXPECT_EQ(res["against"], "b");
  EXPECT_NEAR(res["all"]["mse"].get<double>(), 0.005, 1e-7);
  EXPECT_NEAR(res["regions"]["bottom"]["mse"].get<double>(), 0.01, 1e-7);
  EXPECT_EQ(res["regions"]["top"]["mse"].get<double>(), 0.0);
  EXPECT_TRUE(res["regions"]["top"]["psnr"].is_null());
  EXPECT_NEAR(res["regions"]["bottom"]["mean_ratio"].get<double>(), 1.2, 1e-6);
  EXPECT_TRUE(fs::exists(w / "d.png"));

  // A mask image: nonzero = inside (here the bottom rows), reported as "mask".
  std::vector<float> mask(a.size(), 0.0f);
  for (size_t i = a.size() / 2; i < a.size(); ++i) mask[i] = 1.0f;
  write_png(w / "mask.png", W, H, mask);
  Proc rk = run(w, {"compare", w / "a.exr", w / "b.exr", "--mask", w / "mask.png", "--json"});
  ASSERT_EQ(rk.rc, 0) << rk.err;
  nlohmann::json jk = nlohmann::json::parse(rk.out);
  EXPECT_EQ(jk["results"]["a"]["regions"]["mask"]["pixels"], W * H / 2);
  EXPECT_NEAR(jk["results"]["a"]["regions"]["mask"]["mse"].get<double>(), 0.01, 1e-7);

  // With a reference, A and B are each judged against it.
  Proc ref = run(w, {"compare", w / "a.exr", w / "b.exr", "--reference", w / "b.exr", "--json"});
  ASSERT_EQ(ref.rc, 0) << ref.err;
  nlohmann::json jr = nlohmann::json::parse(ref.out);
  EXPECT_EQ(jr["results"]["b"]["all"]["mse"].get<double>(), 0.0);
  EXPECT_EQ(jr["results"]["a"]["against"], "reference");

  // A NaN is counted, reported and makes the exit status 1.
  std::vector<float> n = a;
  n[5] = std::numeric_limits<float>::quiet_NaN();
  write_exr(w / "nan.exr", W, H, {{"", &n}});
  Proc rn = run(w, {"compare", w / "nan.exr", w / "b.exr", "--json"});
  EXPECT_EQ(rn.rc, 1);
  nlohmann::json jn = nlohmann::json::parse(rn.out);
  EXPECT_EQ(jn["ok"], false);
  EXPECT_EQ(jn["nonfinite"], 1);
  EXPECT_EQ(jn["inputs"]["a"]["nonfinite"], 1);
  EXPECT_EQ(jn["results"]["a"]["all"]["pixels"], W * H - 1);

  // Nothing to compare: exit status 2.
  std::vector<float> small(3 * 4, 0.5f);
  write_exr(w / "small.exr", 2, 2, {{"", &small}});
  Proc rs = run(w, {"compare", w / "a.exr", w / "small.exr"});
  EXPECT_EQ(rs.rc, 2);
  EXPECT_NE(rs.err.find("sizes differ"), std::string::npos) << rs.err;
  Proc rm = run(w, {"compare", w / "a.exr", w / "missing.exr"});
  EXPECT_EQ(rm.rc, 2);
  std::ofstream(w / "bad.json") << R"({"x": [0, 0, 9, 1]})";
  Proc rb = run(w, {"compare", w / "a.exr", w / "b.exr", "--regions", w / "bad.json"});
  EXPECT_EQ(rb.rc, 2);
  EXPECT_NE(rb.err.find("region \"x\""), std::string::npos) << rb.err;
}

TEST(Production, BuildWithoutMpiRefusesToBeManyMpiRanks) {
#ifdef QUASAR_MPI
  GTEST_SKIP() << "this build has MPI (tests/mpi covers it)";
#else
  Workdir w;
  // What mpirun -np 2 sets in each process's environment (Open MPI; PMI for MPICH and Slurm).
  for (const char* var : {"OMPI_COMM_WORLD_SIZE=2", "PMI_SIZE=2"}) {
    Proc r = run(w, render_args(w, w / "x.exr", {"--spp", "1"}), {var});
    EXPECT_EQ(r.rc, 2) << var;
    EXPECT_NE(r.err.find("built without MPI"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("QUASAR_MPI=ON"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(w / "x.exr"));
  }
  Proc one = run(w, render_args(w, w / "y.exr", {"--spp", "1", "--quiet"}), {"OMPI_COMM_WORLD_SIZE=1"});
  EXPECT_EQ(one.rc, 0) << one.err;
#endif
}
