// test_checkpoint.cpp: the checkpoint file (host/render/checkpoint.h): an
// exact round trip of the film, and a clear CheckpointError for a wrong
// magic, a truncated file (at every length), a flipped byte, a wrong format
// version; the header check names what differs; no PATH.tmp is left behind.
#include <gtest/gtest.h>
#include <openssl/sha.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "render/checkpoint.h"

using namespace quasar;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path dir = fs::temp_directory_path() / ("quasar_test_ckpt_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(dir); }
  ~TempDir() { fs::remove_all(dir); }
  std::string operator/(const std::string& f) const { return (dir / f).string(); }
};

Film sample_film() {
  Film f(5, 3);
  for (size_t i = 0; i < f.sum.size(); ++i) f.sum[i] = 0.1 * (double)i + 1e-17 * (double)(i % 7);
  f.samples = 12;
  f.passes = 6;
  f.bad_samples = 2;
  f.next_pass = 8;  // as after a distributed render whose ranks finished unequal pass counts
  return f;
}

std::string read_bytes(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void write_bytes(const std::string& p, const std::string& b) {
  std::ofstream f(p, std::ios::binary);
  f << b;
}

std::string read_error(const std::string& p) {
  try {
    read_checkpoint(p);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "";
}

nlohmann::json header() { return {{"method", "pt"}, {"bdd", 1}, {"seed", 7u}, {"radius", 0.25}, {"scene", "a.json"}}; }

}  // namespace

TEST(Checkpoint, RoundTripIsExact) {
  TempDir t;
  Film f = sample_film();
  write_checkpoint(t / "c.ckpt", header(), f);
  EXPECT_FALSE(fs::exists(t / "c.ckpt.tmp"));
  Checkpoint c = read_checkpoint(t / "c.ckpt");
  EXPECT_EQ(c.film.width, 5);
  EXPECT_EQ(c.film.height, 3);
  EXPECT_EQ(c.film.samples, 12);
  EXPECT_EQ(c.film.passes, 6);
  EXPECT_EQ(c.film.bad_samples, 2);
  EXPECT_EQ(c.film.next_pass, 8);
  ASSERT_EQ(c.film.sum.size(), f.sum.size());
  EXPECT_EQ(std::memcmp(c.film.sum.data(), f.sum.data(), f.sum.size() * sizeof(double)), 0);
  EXPECT_TRUE(checkpoint_mismatches(c.header, header()).empty());
}

TEST(Checkpoint, OverwriteReplacesThePreviousFile) {
  TempDir t;
  Film f = sample_film();
  write_checkpoint(t / "c.ckpt", header(), f);
  f.passes = 9;
  f.next_pass = 10;
  write_checkpoint(t / "c.ckpt", header(), f);
  EXPECT_EQ(read_checkpoint(t / "c.ckpt").film.passes, 9);
}

TEST(Checkpoint, FormatOneIsReadWithNextPassEqualToItsPassCount) {
  TempDir t;
  write_checkpoint(t / "c.ckpt", header(), sample_film());
  std::string b = read_bytes(t / "c.ckpt");
  // Format 1 is format 2 without the next_pass field (after width, height,
  // samples, passes, bad samples), under its own digest.
  uint32_t hlen;
  std::memcpy(&hlen, b.data() + 12, 4);
  const size_t at = 16 + hlen + 8 + 24;
  std::string v1 = b.substr(0, at) + b.substr(at + 8, b.size() - 32 - at - 8);
  v1[8] = 1;
  unsigned char digest[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const unsigned char*>(v1.data()), v1.size(), digest);
  v1.append(reinterpret_cast<const char*>(digest), sizeof digest);
  write_bytes(t / "v1.ckpt", v1);
  Checkpoint c = read_checkpoint(t / "v1.ckpt");
  EXPECT_EQ(c.film.passes, 6);
  EXPECT_EQ(c.film.next_pass, 6);
  EXPECT_EQ(c.film.samples, 12);
  // A next_pass below the pass count cannot come from a render.
  Film bad = sample_film();
  bad.next_pass = 5;
  write_checkpoint(t / "bad.ckpt", header(), bad);
  EXPECT_NE(read_error(t / "bad.ckpt").find("corrupt"), std::string::npos);
}

TEST(Checkpoint, WrongMagicMissingFileAndVersion) {
  TempDir t;
  write_bytes(t / "x.ckpt", "QSRBIN01 this is a program cache file, not a checkpoint");
  EXPECT_NE(read_error(t / "x.ckpt").find("wrong magic"), std::string::npos);
  write_bytes(t / "empty.ckpt", "");
  EXPECT_NE(read_error(t / "empty.ckpt").find("wrong magic"), std::string::npos);
  EXPECT_NE(read_error(t / "missing.ckpt").find("cannot open"), std::string::npos);
  write_checkpoint(t / "c.ckpt", header(), sample_film());
  std::string b = read_bytes(t / "c.ckpt");
  b[8] = 99;  // format version
  write_bytes(t / "v.ckpt", b);
  EXPECT_NE(read_error(t / "v.ckpt").find("format version 99"), std::string::npos);
}

TEST(Checkpoint, EveryTruncationIsAClearError) {
  TempDir t;
  write_checkpoint(t / "c.ckpt", header(), sample_film());
  const std::string b = read_bytes(t / "c.ckpt");
  for (size_t n = 8; n < b.size(); ++n) {
    write_bytes(t / "t.ckpt", b.substr(0, n));
    std::string e = read_error(t / "t.ckpt");
    EXPECT_TRUE(e.find("truncated") != std::string::npos || e.find("corrupt") != std::string::npos)
        << "length " << n << ": \"" << e << "\"";
    EXPECT_NE(e.find("t.ckpt"), std::string::npos) << e;
  }
}

TEST(Checkpoint, AnyFlippedByteIsDetected) {
  TempDir t;
  write_checkpoint(t / "c.ckpt", header(), sample_film());
  const std::string b = read_bytes(t / "c.ckpt");
  for (size_t i = 8; i < b.size(); i += 7) {
    std::string c = b;
    c[i] ^= 0x20;
    write_bytes(t / "f.ckpt", c);
    EXPECT_FALSE(read_error(t / "f.ckpt").empty()) << "byte " << i << " flipped was accepted";
  }
  // A flip in the sums (past the header) is caught by the digest alone.
  std::string c = b;
  c[b.size() - 40] ^= 1;
  write_bytes(t / "f.ckpt", c);
  EXPECT_NE(read_error(t / "f.ckpt").find("SHA-256"), std::string::npos);
}

TEST(Checkpoint, MismatchesNameTheField) {
  nlohmann::json cur = header();
  cur["bdd"] = 2;
  cur["scene"] = "moved/a.json";  // the path is not compared, the hash is
  auto d = checkpoint_mismatches(header(), cur);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0], "bdd: checkpoint 1, this render 2");
  cur = header();
  cur["alpha"] = 0.7;
  d = checkpoint_mismatches(header(), cur);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].find("alpha: missing from the checkpoint"), std::string::npos);
  // The default pass size follows --spp: a difference in it alone says how to continue.
  nlohmann::json saved = header(), now = header();
  saved["spp_per_pass"] = 32;
  now["spp_per_pass"] = 64;
  d = checkpoint_mismatches(saved, now);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0], "spp_per_pass: checkpoint 32, this render 64 (give --spp-per-pass 32 to continue it)");
}

TEST(Checkpoint, HeaderHashesTheSceneContents) {
  TempDir t;
  write_bytes(t / "s.json", "{\"a\": 1}");
  RenderOptions o;
  o.scene = t / "s.json";
  nlohmann::json h1 = checkpoint_header(o, 8, 4);
  EXPECT_EQ(h1["width"], 8);
  EXPECT_EQ(h1["height"], 4);
  EXPECT_EQ(h1["quasar_version"], QUASAR_VERSION);
  EXPECT_EQ(h1["scene_sha256"].get<std::string>().size(), 64u);
  write_bytes(t / "s.json", "{\"a\": 2}");
  nlohmann::json h2 = checkpoint_header(o, 8, 4);
  auto d = checkpoint_mismatches(h1, h2);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].rfind("scene_sha256:", 0), 0u);
  o.scene = t / "none.json";
  EXPECT_THROW(checkpoint_header(o, 8, 4), CheckpointError);
}
