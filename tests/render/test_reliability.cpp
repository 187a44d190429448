// test_reliability.cpp: `quasar` given hostile but ordinary input, as a
// subprocess (issue 14; docs/production.md, "Files"): every numeric option
// refuses NaN, infinities and values out of range before any work; a film
// that cannot fit says how much memory it needs; an output that cannot be
// written is refused at start; a write that fails at the end keeps the work
// in a checkpoint; temporary files are unique and never left behind; an
// existing checkpoint is not overwritten; `quasar compare` decodes an sRGB
// PNG before comparing it with an EXR.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include <nlohmann/json.hpp>

#include "image/image_io.h"
#include "render/checkpoint.h"
#include "tests/subprocess.h"

namespace fs = std::filesystem;
using namespace quasar;
using namespace quasar::test;

namespace {

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Files under `dir` whose name ends in ".tmp".
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  for (auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".tmp") out.push_back(e.path().string());
  return out;
}

}  // namespace

TEST(Reliability, NumericOptionsRefuseNanInfinityAndRange) {
  Workdir w;
  // {option, value, words of the message}. Before: --time nan rendered
  // forever, --checkpoint-every nan wrote no checkpoint, --radius, --max-stored
  // and --diff-scale fell back to defaults, --radius 1e-40 and 1e30 gave black.
  const std::vector<std::vector<std::string>> cases = {
      {"--time", "nan", "not a finite number"},      {"--time", "inf", "not a finite number"},
      {"--checkpoint-every", "nan", "not a finite number"}, {"--checkpoint-every", "-1", "not in range"},
      {"--radius", "nan", "not a finite number"},    {"--radius", "-1", "not in range"},
      {"--radius", "1e-40", "not in range"},         {"--radius", "1e30", "not in range"},
      {"--alpha", "nan", "not a finite number"},     {"--max-stored", "-5", "not in range"},
      {"--max-stored", "0", "not in range"},
  };
  for (const auto& c : cases) {
    Proc p = run(w, render_args(w, w / "x.exr", {"--method", "standard", c[0], c[1], "--checkpoint", w / "x.ckpt"}));
    EXPECT_NE(p.rc, 0) << c[0] << " " << c[1] << ": " << p.err;
    EXPECT_TRUE(has(p.err, c[0]) && has(p.err, c[2])) << c[0] << " " << c[1] << ": " << p.err;
    EXPECT_FALSE(fs::exists(w / "x.exr")) << c[0] << " " << c[1];
    EXPECT_FALSE(fs::exists(w / "x.ckpt")) << c[0] << " " << c[1];
  }
  std::vector<float> px(4 * 4 * 3, 0.5f);
  write_exr(w / "a.exr", 4, 4, {{"", &px}});
  for (const std::string& v : {"nan", "-1", "inf"}) {
    Proc p = run(w, {"compare", w / "a.exr", w / "a.exr", "--diff", w / "d.png", "--diff-scale", v});
    EXPECT_NE(p.rc, 0) << v << ": " << p.err;
    EXPECT_TRUE(has(p.err, "--diff-scale")) << p.err;
    EXPECT_FALSE(fs::exists(w / "d.png")) << v;
  }
  // The checks can pass: the same options with good values render.
  Proc ok = run(w, render_args(w, w / "ok.exr", {"--method", "standard", "--spp", "1", "--radius", "0.01",
                                                  "--max-stored", "1000000", "--checkpoint-every", "0", "--quiet"}));
  EXPECT_EQ(ok.rc, 0) << ok.err;
}

TEST(Reliability, FilmThatCannotFitSaysHowMuchItNeeds) {
  Workdir w;
  // 8192 x 8192 is within the pixel limit; its film needs ~60 GiB, more
  // than a 3 GB address space (before: std::bad_alloc, after the scene load).
  Proc p = run_program(w, {"/usr/bin/prlimit", "--as=3000000000", kQuasar, "render", w.scene, "--out", w / "x.exr",
                           "--width", "8192", "--height", "8192", "--spp", "1"});
  EXPECT_EQ(p.rc, 1) << p.err;
  EXPECT_TRUE(has(p.err, "the film of 8192 x 8192 pixels needs about 60.0 GiB of host memory")) << p.err;
  EXPECT_TRUE(has(p.err, "address-space limit")) << p.err;
  Proc big = run(w, render_args(w, w / "x.exr", {"--width", "16384", "--height", "16384", "--spp", "1"}));
  EXPECT_EQ(big.rc, 1) << big.err;
  EXPECT_TRUE(has(big.err, "16384 x 16384 is more than 2^26 pixels")) << big.err;
  Proc wide = run(w, render_args(w, w / "x.exr", {"--width", "16385", "--spp", "1"}));
  EXPECT_NE(wide.rc, 0);
  EXPECT_TRUE(has(wide.err, "--width")) << wide.err;
  EXPECT_FALSE(fs::exists(w / "x.exr"));
}

TEST(Reliability, UnwritableOutputIsRefusedAtStart) {
  Workdir w;
  std::ofstream(w / "file") << "a file, not a folder";
  fs::create_directories(w / "folder.exr");
  ASSERT_EQ(::mkfifo((w / "fifo.exr").c_str(), 0644), 0);
  // {--out, words of the message}.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {w / "sub/", "names a folder"},
      {w / "folder.exr", "is a folder"},
      {w / "file/x.exr", w / "file" + " is a file, not a folder"},
      {"/proc/quasar_no_such/x.exr", "cannot create the folder"},
      {w / "x.png", "must name an .exr file, such as " + w / "x.exr"},
      // A FIFO of its own, not /dev/null: a regression would rename a file over it.
      {w / "fifo.exr", "exists and is not a regular file"},
  };
  for (const auto& [out, words] : cases) {
    Proc p = run(w, render_args(w, out, {"--spp", "1"}));
    EXPECT_EQ(p.rc, 1) << out << ": " << p.err;
    EXPECT_TRUE(has(p.err, "error: --out " + out + ": " ) && has(p.err, words)) << out << ": " << p.err;
    EXPECT_FALSE(has(p.err, "pass 1")) << out << ": rendered before refusing: " << p.err;
  }
  // --checkpoint and --layers are checked the same way, and no two outputs may coincide.
  Proc ck = run(w, render_args(w, w / "y.exr", {"--spp", "1", "--checkpoint", w / "file/y.ckpt"}));
  EXPECT_TRUE(has(ck.err, "error: --checkpoint " + w / "file/y.ckpt" + ": ")) << ck.err;
  Proc same = run(w, render_args(w, w / "y.exr", {"--spp", "1", "--checkpoint", w / "y.png"}));
  EXPECT_TRUE(has(same.err, "--checkpoint " + w / "y.png" + ": the same file as the PNG of --out")) << same.err;
  Proc layers = run(w, render_args(w, w / "y.exr", {"--spp", "1", "--method", "standard", "--layers", w / "y.exr"}));
  EXPECT_TRUE(has(layers.err, "--layers " + w / "y.exr" + ": the same file as --out")) << layers.err;
  EXPECT_FALSE(fs::exists(w / "y.exr"));
  EXPECT_TRUE(temporaries(w.dir).empty());
}

// The output folder is replaced by a file after the first pass: the image
// cannot be written at the end, and the work must survive in a checkpoint.
TEST(Reliability, ImageWriteFailureAtTheEndKeepsTheWork) {
  Workdir w;
  for (bool with_checkpoint : {true, false}) {
    SCOPED_TRACE(with_checkpoint ? "with --checkpoint" : "without --checkpoint");
    const std::string out_dir = w / (with_checkpoint ? "o1" : "o2");
    std::vector<std::string> args = {kQuasar};
    std::vector<std::string> extra = {"--time", "5"};  // time to replace the folder after pass 1
    if (with_checkpoint) extra.insert(extra.end(), {"--checkpoint", w / "work.ckpt"});
    for (auto& a : render_args(w, out_dir + "/x.exr", extra)) args.push_back(a);
    if (std::getenv("QUASAR_TEST_DEVICE")) args.insert(args.end(), {"--device", std::getenv("QUASAR_TEST_DEVICE")});
    // A rescue checkpoint without --checkpoint goes to the temporary folder: this test's.
    const std::string tag = with_checkpoint ? "1" : "2";  // own names: the last run's "pass 1" must not be read
    Child c = spawn(args, w / ("out" + tag + ".txt"), w / ("err" + tag + ".txt"), {"TMPDIR=" + w.dir.string()});
    ASSERT_TRUE(wait_for_stderr(c, "pass 1 "));
    fs::remove_all(out_dir);
    std::ofstream(out_dir) << "now a file";
    int rc = wait_for(c, 60);
    std::string err = read_text(c.err_path);
    EXPECT_EQ(rc, 1) << err;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(err, m, std::regex("kept in checkpoint (\\S+); the same command with --resume \\S+ --spp [0-9]+ writes")))
        << err;
    const std::string kept = m[1];
    if (with_checkpoint) EXPECT_EQ(kept, w / "work.ckpt");
    else EXPECT_EQ(fs::path(kept).parent_path(), w.dir) << kept;
    Checkpoint ck = read_checkpoint(kept);
    ASSERT_GE(ck.film.passes, 1);
    // The rescued work gives the image without rendering again.
    Proc again = run(w, render_args(w, w / "again.exr", {"--spp", std::to_string(ck.film.samples), "--resume", kept}));
    ASSERT_EQ(again.rc, 0) << again.err;
    EXPECT_EQ(image_layer(read_image(w / "again.exr"), ""), ck.film.layer(LAYER_BEAUTY));
    EXPECT_TRUE(temporaries(w.dir).empty());
    fs::remove(kept);
  }
}

TEST(Reliability, TemporaryFilesAreUniqueAndNeverLeftBehind) {
  Workdir w;
  // Another writer's temporary under the old fixed name "OUT.tmp" is not touched.
  std::ofstream(w / "x.exr.tmp") << "another process's file";
  std::ofstream(w / "x.ckpt.tmp") << "another process's file";
  Proc p = run(w, render_args(w, w / "x.exr", {"--spp", "2", "--checkpoint", w / "x.ckpt", "--quiet"}));
  ASSERT_EQ(p.rc, 0) << p.err;
  EXPECT_EQ(read_text(w / "x.exr.tmp"), "another process's file");
  EXPECT_EQ(read_text(w / "x.ckpt.tmp"), "another process's file");
  fs::remove(w / "x.exr.tmp");
  fs::remove(w / "x.ckpt.tmp");
  EXPECT_TRUE(temporaries(w.dir).empty());

  // Two renders of different seeds to the same --out: whichever wins, its
  // EXR and PNG are one render's (the PNG is the EXR's sRGB encoding).
  std::vector<Child> cs;
  for (const char* seed : {"7", "8"}) {
    std::vector<std::string> args = {kQuasar};
    for (auto& a : render_args(w, w / "race.exr", {"--spp", "2", "--seed", seed, "--quiet"})) args.push_back(a);
    cs.push_back(spawn(args, w / (std::string("race_out") + seed), w / (std::string("race_err") + seed)));
  }
  for (Child& c : cs) EXPECT_EQ(wait_for(c), 0) << read_text(c.err_path);
  std::vector<float> exr = image_layer(read_image(w / "race.exr"), "");
  LoadedImage png = read_image(w / "race.png");
  ASSERT_EQ(png.pixels.size(), exr.size());
  size_t differ = 0;
  for (size_t i = 0; i < exr.size(); ++i) {
    float v = std::clamp(exr[i], 0.0f, 1.0f);
    float enc = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
    differ += std::fabs(enc - png.pixels[i]) > 1.01f / 255.0f;
  }
  EXPECT_EQ(differ, 0u) << "race.png is not race.exr's PNG";
  EXPECT_TRUE(temporaries(w.dir).empty());
}

TEST(Reliability, ExistingCheckpointIsNotOverwritten) {
  Workdir w;
  Proc first = run(w, render_args(w, w / "a.exr", {"--spp", "2", "--checkpoint", w / "a.ckpt", "--quiet"}));
  ASSERT_EQ(first.rc, 0) << first.err;
  const std::string before = read_text(w / "a.ckpt");
  Proc again = run(w, render_args(w, w / "b.exr", {"--spp", "1", "--seed", "3", "--checkpoint", w / "a.ckpt"}));
  EXPECT_EQ(again.rc, 1) << again.err;
  EXPECT_TRUE(has(again.err, "--checkpoint " + w / "a.ckpt" + ": the file exists; to continue that render give --resume"))
      << again.err;
  EXPECT_EQ(read_text(w / "a.ckpt"), before);
  EXPECT_FALSE(fs::exists(w / "b.exr"));
  // Resuming it into itself is the ordinary continuation.
  Proc resume = run(w, render_args(w, w / "a.exr", {"--spp", "3", "--resume", w / "a.ckpt", "--checkpoint", w / "a.ckpt",
                                                     "--quiet"}));
  EXPECT_EQ(resume.rc, 0) << resume.err;
  EXPECT_EQ(read_checkpoint(w / "a.ckpt").film.passes, 3);
}

TEST(Reliability, ComparePngWithExrDecodesSrgb) {
  Workdir w;
  const int W = 8, H = 8;
  std::vector<float> px((size_t)W * H * 3);
  for (size_t i = 0; i < px.size(); ++i) px[i] = 0.05f + 0.9f * float(i % 17) / 16.0f;
  write_exr(w / "a.exr", W, H, {{"", &px}});
  write_png(w / "a.png", W, H, px);
  Proc p = run(w, {"compare", w / "a.png", w / "a.exr", "--json"});
  ASSERT_EQ(p.rc, 0) << p.err;
  EXPECT_TRUE(has(p.err, "a.png holds sRGB values: decoded to linear")) << p.err;
  nlohmann::json j = nlohmann::json::parse(p.out);
  // Before: the sRGB values were compared as linear (mean ratio ~1.6).
  EXPECT_NEAR(j["results"]["a"]["all"]["mean_ratio"].get<double>(), 1.0, 0.01);
  EXPECT_LT(j["results"]["a"]["all"]["rel_mse"].get<double>(), 1e-3);
}
