// test_mpi.cpp: `mpirun -np 2 --oversubscribe quasar render ...` on one
// machine (docs/distributed.md). Two ranks render the same numbered passes a
// single process renders for the same total work, so their image equals the
// single process's (to the rounding of the sums); it is also statistically
// equal to an independent single-process render (a paired block z-test that
// is shown to catch a 10 % error); the same seed and rank count give the same
// image twice; a checkpoint resumes across rank counts; `--time` is one
// budget for the job; a rank that cannot open its device stops the run with
// a message naming it; an interrupt keeps the image and checkpoint of every
// rank. Built only with -DQUASAR_MPI=ON (scripts/test.sh).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "image/image_io.h"
#include "render/checkpoint.h"
#include "tests/subprocess.h"

using namespace quasar;
using namespace quasar::test;

namespace {

// The MPI program of this build: quasar-mpi beside the single-process quasar,
// or quasar itself in a -DQUASAR_MPI=ON build (CMakeLists.txt).
const std::string kMpiQuasar = QUASAR_MPI_PROGRAM;

// Open MPI refuses root without these (CI containers run as root); shared
// memory between the ranks, nothing on the network.
const std::vector<std::string> kMpiEnv = {"OMPI_ALLOW_RUN_AS_ROOT=1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1",
                                          "OMPI_MCA_btl=self,vader"};

std::vector<std::string> device_args() {
  if (const char* d = std::getenv("QUASAR_TEST_DEVICE")) return {"--device", d};
  return {};
}

// `mpirun -np ranks quasar ARGS` (ARGS after "render" gets the test device).
Proc mpirun(const Workdir& w, int ranks, std::vector<std::string> args) {
  std::vector<std::string> a = {QUASAR_MPIEXEC, "-np", std::to_string(ranks), "--oversubscribe", kMpiQuasar};
  for (auto& x : device_args()) args.push_back(x);
  a.insert(a.end(), args.begin(), args.end());
  return run_program(w, a, kMpiEnv);
}

// The same render as one process (this build's quasar, without mpirun).
Proc single(const Workdir& w, std::vector<std::string> args) {
  for (auto& x : device_args()) args.push_back(x);
  return run(w, args, kMpiEnv);
}

// Largest |a - b| / max(|b|, 1e-3) over every value of two EXRs.
double max_rel_diff(const std::string& a, const std::string& b) {
  std::vector<float> pa = pixels(a), pb = pixels(b);
  EXPECT_EQ(pa.size(), pb.size());
  EXPECT_FALSE(pa.empty());
  double worst = 0;
  for (size_t i = 0; i < std::min(pa.size(), pb.size()); ++i) {
    if (!std::isfinite(pa[i]) || !std::isfinite(pb[i])) return INFINITY;
    worst = std::max(worst, std::fabs((double)pa[i] - pb[i]) / std::max(std::fabs((double)pb[i]), 1e-3));
  }
  return worst;
}

// Paired block z-test of two independent renders of one scene: per block of
// b x b pixels, the mean of the per-pixel luminance difference over its
// standard error (the differences of independent pixels are independent,
// with mean 0 when both renders are unbiased). Returns the largest |z|.
double max_block_z(const std::vector<float>& a, const std::vector<float>& b, int w, int h, int block, double scale_a) {
  double worst = 0;
  for (int by = 0; by + block <= h; by += block)
    for (int bx = 0; bx + block <= w; bx += block) {
      double s = 0, s2 = 0;
      const int n = block * block;
      for (int y = by; y < by + block; ++y)
        for (int x = bx; x < bx + block; ++x) {
          const size_t p = ((size_t)y * w + x) * 3;
          double d = 0;
          for (int c = 0; c < 3; ++c) d += (scale_a * a[p + c] - b[p + c]) / 3.0;
          s += d;
          s2 += d * d;
        }
      const double mean = s / n, var = (s2 - s * mean) / (n - 1);
      if (var > 0) worst = std::max(worst, std::fabs(mean) / std::sqrt(var / n));
    }
  return worst;
}

}  // namespace

TEST(Mpi, TwoRanksGiveTheSingleProcessImageForTheSameWork) {
  Workdir w("quasar_mpi_");
  struct Case {
    std::string name;
    std::vector<std::string> args;
  };
  const std::vector<Case> cases = {
      {"pt", {"--spp", "9"}},
      {"standard", {"--spp", "6", "--method", "standard", "--bdd", "1", "--photons", "20000", "--alpha", "0.7"}},
      {"qs", {"--spp", "6", "--method", "qs", "--bdd", "0", "--photons", "20000"}},
  };
  for (const auto& c : cases) {
    std::vector<std::string> one = render_args(w, w / (c.name + "_1.exr"), c.args);
    std::vector<std::string> two = render_args(w, w / (c.name + "_2.exr"), c.args);
    one.push_back("--quiet");
    Proc p1 = single(w, one);
    Proc p2 = mpirun(w, 2, two);
    ASSERT_EQ(p1.rc, 0) << c.name << ": " << p1.err;
    ASSERT_EQ(p2.rc, 0) << c.name << ": " << p2.err;
    EXPECT_NE(p2.err.find("distributed: 2 ranks"), std::string::npos) << p2.err;
    expect_finite_nonzero(w / (c.name + "_2.exr"));
    const double d = max_rel_diff(w / (c.name + "_2.exr"), w / (c.name + "_1.exr"));
    std::printf("%s: largest relative difference, 2 ranks vs 1 process: %.3g\n", c.name.c_str(), d);
    EXPECT_LE(d, 1e-6) << c.name;
  }
}

TEST(Mpi, TwoRanksAreStatisticallyEqualToAnIndependentSingleRun) {
  Workdir w("quasar_mpi_");
  const std::vector<std::string> size = {"--width", "64", "--height", "64", "--spp", "256"};
  std::vector<std::string> a = render_args(w, w / "mpi.exr", size), b = render_args(w, w / "one.exr", size);
  a.insert(a.end(), {"--seed", "11"});
  b.insert(b.end(), {"--seed", "12", "--quiet"});
  Proc pa = mpirun(w, 2, a);
  Proc pb = single(w, b);
  ASSERT_EQ(pa.rc, 0) << pa.err;
  ASSERT_EQ(pb.rc, 0) << pb.err;
  std::vector<float> ia = read_image(w / "mpi.exr").pixels, ib = read_image(w / "one.exr").pixels;
  ASSERT_EQ(ia.size(), 64u * 64u * 3u);
  ASSERT_EQ(ib.size(), ia.size());
  // 16 blocks of 16 x 16; two-sided Bonferroni at 1e-3 over the blocks: |z| < 4.17.
  const double bound = 4.17;
  const double z = max_block_z(ia, ib, 64, 64, 16, 1.0), z_wrong = max_block_z(ia, ib, 64, 64, 16, 1.1);
  std::printf("max block |z| %.2f; with the two-rank image 10 %% brighter %.2f (bound %.2f)\n", z, z_wrong, bound);
  EXPECT_LT(z, bound) << "two ranks and one process disagree";
  // The test can fail: the same comparison with one image 10 % too bright.
  EXPECT_GT(z_wrong, bound) << "the block z-test misses a 10 % error";
}

TEST(Mpi, SameSeedAndRankCountGiveTheSameImageTwice) {
  Workdir w("quasar_mpi_");
  const std::vector<std::string> args = {"--spp", "6", "--method", "standard", "--bdd", "1", "--photons", "20000"};
  Proc a = mpirun(w, 2, render_args(w, w / "a.exr", args));
  Proc b = mpirun(w, 2, render_args(w, w / "b.exr", args));
  ASSERT_EQ(a.rc, 0) << a.err;
  ASSERT_EQ(b.rc, 0) << b.err;
  expect_bit_identical(w / "a.exr", w / "b.exr");
  expect_bit_identical(w / "a.layers.exr", w / "b.layers.exr");
}

TEST(Mpi, ACheckpointResumesWithAnotherRankCount) {
  Workdir w("quasar_mpi_");
  Proc full = single(w, render_args(w, w / "full.exr", {"--spp", "12", "--quiet"}));
  Proc half = single(w, render_args(w, w / "half.exr", {"--spp", "5", "--checkpoint", w / "half.ckpt", "--quiet"}));
  ASSERT_EQ(full.rc, 0) << full.err;
  ASSERT_EQ(half.rc, 0) << half.err;
  Proc res = mpirun(w, 2, render_args(w, w / "res.exr", {"--spp", "12", "--resume", w / "half.ckpt", "--checkpoint",
                                                           w / "res.ckpt"}));
  ASSERT_EQ(res.rc, 0) << res.err;
  EXPECT_LE(max_rel_diff(w / "res.exr", w / "full.exr"), 1e-6);
  Checkpoint ck = read_checkpoint(w / "res.ckpt");
  EXPECT_EQ(ck.film.samples, 12);
  EXPECT_EQ(ck.film.passes, 12);
  EXPECT_EQ(ck.film.next_pass, 12);
}

TEST(Mpi, TimeIsOneBudgetForTheJob) {
  Workdir w("quasar_mpi_");
  Proc p = mpirun(w, 2, render_args(w, w / "t.exr", {"--time", "2", "--checkpoint", w / "t.ckpt",
                                                       "--checkpoint-every", "0.5"}));
  ASSERT_EQ(p.rc, 0) << p.err;
  expect_finite_nonzero(w / "t.exr");
  Checkpoint ck = read_checkpoint(w / "t.ckpt");
  // Both ranks' passes are in the image, numbered without reuse.
  EXPECT_GE(ck.film.passes, 2);
  EXPECT_EQ(ck.film.samples, ck.film.passes);  // one sample per pixel per pass
  EXPECT_GE(ck.film.next_pass, ck.film.passes);
  // "wrote ... (N spp in T s)": the render stops within the budget plus a pass or two.
  const size_t at = p.err.find(" spp in ");
  ASSERT_NE(at, std::string::npos) << p.err;
  const double seconds = std::atof(p.err.c_str() + at + 8);
  EXPECT_GT(seconds, 1.0) << p.err;
  EXPECT_LT(seconds, 3.0) << p.err;
}

// Without --spp-per-pass: under --time the path tracer's pass grows after
// the first on every rank (render_job.h, grown_spp_per_pass), and a resume
// continues the checkpoint's pass size on every rank (rank 0 reads it and
// tells the others: adopt_checkpoint_pass_size), the image that of one
// process rendering the same passes.
TEST(Mpi, DefaultPassSizeGrowsAndResumesOnEveryRank) {
  Workdir w("quasar_mpi_");
  auto args = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> a = {"render", w.scene, "--out", out};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  Proc t = mpirun(w, 2, args(w / "t.exr", {"--time", "3", "--width", "16", "--height", "16", "--log", "json",
                                           "--checkpoint", w / "t.ckpt"}));
  ASSERT_EQ(t.rc, 0) << t.err;
  std::vector<int> spp;
  std::istringstream lines(t.out);
  for (std::string line; std::getline(lines, line);) spp.push_back(nlohmann::json::parse(line)["spp"]);
  ASSERT_GE(spp.size(), 3u) << t.out;
  EXPECT_EQ(spp[0], 16);
  EXPECT_GT(spp[1] - spp[0], 16) << "rank 0's pass grew after the first: " << t.out;
  Checkpoint ck = read_checkpoint(w / "t.ckpt");
  EXPECT_GT(ck.film.samples, spp.back()) << "the other rank's passes are in the film too";
  expect_finite_nonzero(w / "t.exr");

  Proc part = single(w, args(w / "part.exr", {"--spp", "16", "--checkpoint", w / "part.ckpt", "--quiet"}));
  Proc full = single(w, args(w / "full.exr", {"--spp", "64", "--spp-per-pass", "2", "--quiet"}));
  ASSERT_EQ(part.rc, 0) << part.err;
  ASSERT_EQ(full.rc, 0) << full.err;
  Proc res = mpirun(w, 2, args(w / "res.exr", {"--spp", "64", "--resume", w / "part.ckpt", "--checkpoint",
                                               w / "res.ckpt"}));
  ASSERT_EQ(res.rc, 0) << res.err;
  EXPECT_NE(res.err.find("resuming with the checkpoint's 2 samples a pass"), std::string::npos) << res.err;
  EXPECT_LE(max_rel_diff(w / "res.exr", w / "full.exr"), 1e-6);
  Checkpoint rk = read_checkpoint(w / "res.ckpt");
  EXPECT_EQ(rk.film.samples, 64);
  EXPECT_EQ(rk.film.passes, 32);
}

// Numbers of a CSV file, in order (text fields skipped).
std::vector<double> csv_numbers(const std::string& path) {
  std::vector<double> out;
  std::string text = read_text(path), tok;
  std::stringstream ss(text);
  while (std::getline(ss, tok)) {
    if (!tok.empty() && tok[0] == '#') continue;
    std::stringstream line(tok);
    std::string field;
    while (std::getline(line, field, ',')) {
      char* end = nullptr;
      double v = std::strtod(field.c_str(), &end);
      if (end != field.c_str()) out.push_back(v);
    }
  }
  return out;
}

TEST(Mpi, IlluminanceMapsHoldEveryRanksPhotons) {
  Workdir w("quasar_mpi_");
  // A black sensor sphere around a point light (tests/render/test_illuminance.cpp).
  const std::string scene = std::string(QUASAR_SOURCE_DIR) + "/tests/data/sensor_dome.json";
  const std::vector<std::string> args = {"--method", "standard", "--spp", "4", "--photons", "50000"};
  std::vector<std::string> one = {"render", scene, "--out", w / "one.exr", "--quiet"}, two = {"render", scene, "--out", w / "two.exr"};
  one.insert(one.end(), args.begin(), args.end());
  two.insert(two.end(), args.begin(), args.end());
  Proc p1 = single(w, one);
  Proc p2 = mpirun(w, 2, two);
  ASSERT_EQ(p1.rc, 0) << p1.err;
  ASSERT_EQ(p2.rc, 0) << p2.err;
  std::vector<double> a = csv_numbers(w / "one.dome.illuminance.csv"), b = csv_numbers(w / "two.dome.illuminance.csv");
  ASSERT_GT(a.size(), 320u);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0, total = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(std::isfinite(b[i]));
    worst = std::max(worst, std::fabs(a[i] - b[i]) / std::max(std::fabs(a[i]), 1e-12));
    total += std::fabs(b[i]);
  }
  std::printf("illuminance maps, 2 ranks vs 1 process: %zu values, largest relative difference %.3g\n", a.size(), worst);
  EXPECT_GT(total, 0.0);
  EXPECT_LE(worst, 1e-5) << "the two-rank maps must hold the photons of both ranks";
}

TEST(Mpi, ARankThatCannotOpenItsDeviceStopsTheRun) {
  Workdir w("quasar_mpi_");
  // Two programs in one job (MPI's MPMD form): rank 1 asks for a device that does not exist.
  const std::vector<std::string> ok = render_args(w, w / "x.exr", {"--spp", "4"});
  std::vector<std::string> a = {QUASAR_MPIEXEC, "-np", "1", "--oversubscribe", kMpiQuasar};
  a.insert(a.end(), ok.begin(), ok.end());
  for (auto& x : device_args()) a.push_back(x);
  a.insert(a.end(), {":", "-np", "1", kMpiQuasar});
  a.insert(a.end(), ok.begin(), ok.end());
  a.insert(a.end(), {"--device", "no-such-device-xyz"});
  Proc p = run_program(w, a, kMpiEnv);
  EXPECT_NE(p.rc, 0);
  EXPECT_NE(p.err.find("rank 1 of 2"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("no-such-device-xyz"), std::string::npos) << p.err;
  EXPECT_FALSE(fs::exists(w / "x.exr")) << "no image may be written when a rank fails before its first pass";
}

TEST(Mpi, AnInterruptKeepsTheImageAndTheCheckpointOfEveryRank) {
  Workdir w("quasar_mpi_");
  std::vector<std::string> args = {QUASAR_MPIEXEC, "-np", "2", "--oversubscribe", kMpiQuasar};
  for (auto& a : render_args(w, w / "int.exr", {"--time", "60", "--checkpoint", w / "int.ckpt"})) args.push_back(a);
  for (auto& x : device_args()) args.push_back(x);
  Child c = spawn(args, w / "out.txt", w / "err.txt", kMpiEnv);
  ASSERT_TRUE(wait_for_stderr(c, "pass 1 "));
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ASSERT_EQ(::kill(c.pid, SIGINT), 0);  // to mpirun, which passes it on to the ranks
  const int rc = wait_for(c, 30);
  const std::string err = read_text(c.err_path);
  EXPECT_NE(rc, 0) << err;
  EXPECT_NE(err.find("interrupted by signal"), std::string::npos) << err;
  expect_finite_nonzero(w / "int.exr");
  Checkpoint ck = read_checkpoint(w / "int.ckpt");
  EXPECT_GE(ck.film.passes, 2) << "both ranks' passes belong in the checkpoint";
  EXPECT_EQ(ck.film.samples, ck.film.passes);
  // One process resumes what the two ranks left.
  Proc res = single(w, render_args(w, w / "res.exr", {"--spp", std::to_string(ck.film.samples + 2), "--resume",
                                                       w / "int.ckpt", "--quiet"}));
  EXPECT_EQ(res.rc, 0) << res.err;
}
