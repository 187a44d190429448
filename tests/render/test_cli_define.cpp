// `quasar render -D NAME=VALUE` / `--define` (host/cli/commands.cpp) as a
// user runs it: a Mitsuba scene's $NAME parameters get the values given,
// overriding its <default>; the same value written into the file renders the
// bit-identical image, the default a different one; a checkpoint remembers
// the values; bad -D values, -D on a JSON scene and unused names are reported.
#include <fstream>
#include <string>

#include "tests/subprocess.h"

namespace quasar::test {

namespace {

// A small room lit by a constant environment through its open top; the back
// wall's albedo is $albedo (default 0.2).
std::string room_xml(const std::string& albedo_value) {
  return R"(<?xml version="1.0" encoding="utf-8"?>
<scene version="3.0.0">
    <default name="albedo" value="0.2"/>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world"><lookat origin="0, 1, -2.5" target="0, 1, 0" up="0, 1, 0"/></transform>
        <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="16"/></film>
    </sensor>
    <shape type="rectangle">
        <transform name="to_world"><rotate y="1" angle="180"/><translate value="0, 1, 1"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value=")" +
         albedo_value + R"("/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
    </shape>
    <emitter type="constant"><rgb name="radiance" value="1, 1, 1"/></emitter>
</scene>
)";
}

double mean(const std::string& exr) {
  std::vector<float> p = pixels(exr);
  double s = 0;
  for (float v : p) s += v;
  return p.empty() ? 0.0 : s / double(p.size());
}

}  // namespace

TEST(CliDefine, RenderTakesMitsubaParameters) {
  Workdir w("quasar_define_");
  const std::string param = w / "room.xml", fixed = w / "room_fixed.xml";
  std::ofstream(param) << room_xml("$albedo");
  std::ofstream(fixed) << room_xml("0.7");
  const std::vector<std::string> common = {"--spp", "4", "--quiet"};
  auto render = [&](const std::string& scene, const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> a = {"render", scene, "--out", out};
    a.insert(a.end(), common.begin(), common.end());
    a.insert(a.end(), extra.begin(), extra.end());
    return run(w, a);
  };
  Proc d = render(param, w / "d.exr", {"-D", "albedo=0.7"});
  ASSERT_EQ(d.rc, 0) << d.err;
  Proc first = run(w, {"render", "-D", "albedo=0.7", param, "--out", w / "first.exr", "--spp", "4", "--quiet"});
  ASSERT_EQ(first.rc, 0) << first.err;
  expect_bit_identical(w / "first.exr", w / "d.exr");
  Proc l = render(param, w / "l.exr", {"--define", "albedo=0.7"});
  ASSERT_EQ(l.rc, 0) << l.err;
  Proc f = render(fixed, w / "f.exr", {});
  ASSERT_EQ(f.rc, 0) << f.err;
  Proc def = render(param, w / "def.exr", {});
  ASSERT_EQ(def.rc, 0) << def.err;
  expect_bit_identical(w / "d.exr", w / "f.exr");
  expect_bit_identical(w / "l.exr", w / "f.exr");
  expect_finite_nonzero(w / "def.exr");
  EXPECT_LT(mean(w / "def.exr"), 0.9 * mean(w / "d.exr"));  // the default 0.2 wall is darker than 0.7

  // A checkpoint remembers the values: resuming with others is refused.
  Proc ck = render(param, w / "c.exr", {"-D", "albedo=0.7", "--checkpoint", w / "c.ckpt"});
  ASSERT_EQ(ck.rc, 0) << ck.err;
  Proc other = render(param, w / "x.exr", {"-D", "albedo=0.6", "--resume", w / "c.ckpt"});
  EXPECT_NE(other.rc, 0);
  EXPECT_NE(other.err.find("defines: checkpoint {\"albedo\":\"0.7\"}, this render {\"albedo\":\"0.6\"}"), std::string::npos)
      << other.err;

  // Unused names are warned about (a typo renders the default otherwise).
  Proc typo = render(param, w / "t.exr", {"-D", "albdeo=0.7"});
  ASSERT_EQ(typo.rc, 0) << typo.err;
  EXPECT_NE(typo.err.find("-D albdeo=0.7: the scene uses no $albdeo (ignored)"), std::string::npos) << typo.err;
  // Not NAME=VALUE.
  for (const char* bad : {"albedo", "=0.7"}) {
    Proc b = render(param, w / "b.exr", {"-D", bad});
    EXPECT_EQ(b.rc, 2) << bad;
    EXPECT_NE(b.err.find(std::string("--define ") + bad + ": expected NAME=VALUE"), std::string::npos) << b.err;
    EXPECT_FALSE(fs::exists(w / "b.exr"));
  }
  // A JSON scene has no parameters: refused, naming the file.
  Proc js = run(w, render_args(w, w / "j.exr", {"--spp", "1", "-D", "albedo=0.7"}));
  EXPECT_EQ(js.rc, 2);
  EXPECT_NE(js.err.find(w.scene + ": -D albedo=...: values for $NAME parameters apply to Mitsuba scenes (.xml) only"),
            std::string::npos)
      << js.err;
  // `quasar import` takes the same flags; a -D before the scene takes one value, not the scene too.
  Proc im = run(w, {"import", "-D", "albedo=0.7", param, "--out", w / "room.json"});
  ASSERT_EQ(im.rc, 0) << im.err;
  EXPECT_NE(read_text(w / "room.json").find("0.7"), std::string::npos);
}

}  // namespace quasar::test
