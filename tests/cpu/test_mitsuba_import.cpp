// The Mitsuba 3 XML importer (host/scene/import_mitsuba.h): what each
// supported plugin converts to, the conventions (camera, field of view,
// depth, transforms, one-sided BSDFs), and that everything else is an error
// or a warning naming the line. The renders against Mitsuba are in
// tests/render/test_mitsuba_import.cpp.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <string>

#include "scene/import_mitsuba.h"
#include "scene/scene.h"

#ifndef QUASAR_SOURCE_DIR
#define QUASAR_SOURCE_DIR "."
#endif

using namespace quasar;
using json = nlohmann::json;

namespace {

const std::string kDir = std::string(QUASAR_SOURCE_DIR) + "/tests/data/mitsuba/";

// A scene of `body` with a default sensor (unless the body has one) and one
// rectangle, so that every conversion has something to render.
std::string scene_xml(const std::string& body, bool with_sensor = true) {
  std::string s = "<scene version=\"3.0.0\">\n";
  if (with_sensor)
    s += "  <sensor type=\"perspective\"><float name=\"fov\" value=\"40\"/>"
         "<film type=\"hdrfilm\"><integer name=\"width\" value=\"40\"/><integer name=\"height\" value=\"30\"/>"
         "<rfilter type=\"box\"/></film></sensor>\n";
  s += body;
  s += "\n</scene>\n";
  return s;
}

MitsubaImport import_xml(const std::string& xml, const MitsubaImportOptions& opt = {}) {
  return import_mitsuba_string(xml, "t.xml", kDir, opt);
}

// The message of the SceneError the import raises ("" when none).
std::string import_error(const std::string& xml) {
  try {
    import_xml(xml);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

bool has_warning(const MitsubaImport& im, const std::string& part) {
  for (const std::string& w : im.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

json first_material(const MitsubaImport& im) { return im.scene["materials"].begin().value(); }

const char* kRect = "<shape type=\"rectangle\"><ref id=\"m\"/></shape>";

std::string with_bsdf(const std::string& bsdf) { return bsdf + kRect; }

}  // namespace

TEST(MitsubaImport, TwinSceneConvertsAndLoads) {
  MitsubaImport im = import_mitsuba_file(kDir + "twin.xml");
  const json& s = im.scene;
  EXPECT_EQ(s["camera"]["resolution"], json({64, 48}));
  EXPECT_NEAR(s["camera"]["fov"].get<double>(), 60.0, 1e-9);  // fov_axis y: unchanged
  EXPECT_EQ(s["objects"].size(), 9u);
  const json& plastic = s["materials"]["blue_plastic"]["plastic"];
  EXPECT_NEAR(plastic["ior"].get<double>(), 1.5, 1e-12);
  EXPECT_NEAR(plastic["alpha"].get<double>(), 0.25, 1e-12);
  EXPECT_EQ(plastic["nonlinear"], false);
  EXPECT_EQ(s["materials"]["white"]["two_sided"], false);  // Mitsuba's diffuse is one-sided
  EXPECT_FALSE(s.contains("lights"));
  // The icosphere: 320 faces, flat (face_normals), scaled by 0.35 about (0.4, 0.35, 0.35).
  const json* ico = nullptr;
  for (const json& o : s["objects"])
    if (o["material"] == "blue_plastic") ico = &o;
  ASSERT_TRUE(ico);
  EXPECT_EQ((*ico)["indices"].size(), 320u);
  EXPECT_FALSE(ico->contains("normals"));
  for (const json& v : (*ico)["vertices"]) {
    double dx = v[0].get<double>() - 0.4, dy = v[1].get<double>() - 0.35, dz = v[2].get<double>() - 0.35;
    EXPECT_NEAR(std::sqrt(dx * dx + dy * dy + dz * dz), 0.35, 1e-6);
  }
  EXPECT_TRUE(im.warnings.empty()) << im.warnings.front();
}

TEST(MitsubaImport, TodaysScenesLoad) {
  for (const char* name : {"cornell.xml", "specular.xml"}) {
    Scene sc = load_scene(kDir + name);
    EXPECT_FALSE(sc.lights.empty()) << name;
  }
  // thindielectric: the loader once refused the importer's "thin" key.
  Scene sc = load_scene(kDir + "thindielectric.xml");
  int thin = 0;
  for (const Material& m : sc.materials) thin += m.spec_kind == SPEC_THIN_DIELECTRIC;
  EXPECT_EQ(thin, 1);
}

// Mitsuba looks along +z of to_world with +y up and +x on the image's left,
// as Quasar's camera does: the lookat becomes position, look_at and up.
TEST(MitsubaImport, CameraFromLookat) {
  MitsubaImport im = import_xml(scene_xml(
      "<sensor type=\"perspective\"><float name=\"fov\" value=\"50\"/><string name=\"fov_axis\" value=\"y\"/>"
      "<transform name=\"to_world\"><lookat origin=\"1, 2, 3\" target=\"1, 2, 5\" up=\"0, 1, 0\"/></transform>"
      "</sensor>" + std::string(kRect) + "<bsdf type=\"diffuse\" id=\"m\"/><emitter type=\"constant\"/>",
      false));
  const json& c = im.scene["camera"];
  EXPECT_EQ(c["position"], json({1.0, 2.0, 3.0}));
  EXPECT_EQ(c["look_at"], json({1.0, 2.0, 4.0}));
  EXPECT_EQ(c["up"], json({0.0, 1.0, 0.0}));
  EXPECT_EQ(c["resolution"], json({768, 576}));  // Mitsuba's default film
}

// Mitsuba's fov is along fov_axis (default x); Quasar's is vertical.
TEST(MitsubaImport, FieldOfViewAxes) {
  auto fov = [](const std::string& axis, int w, int h) {
    std::string sensor = "<sensor type=\"perspective\"><float name=\"fov\" value=\"60\"/>" +
                         (axis.empty() ? "" : "<string name=\"fov_axis\" value=\"" + axis + "\"/>") +
                         "<film type=\"hdrfilm\"><integer name=\"width\" value=\"" + std::to_string(w) +
                         "\"/><integer name=\"height\" value=\"" + std::to_string(h) +
                         "\"/><rfilter type=\"box\"/></film></sensor><bsdf type=\"diffuse\" id=\"m\"/>" + kRect;
    return import_xml(scene_xml(sensor, false)).scene["camera"]["fov"].get<double>();
  };
  const double t = std::tan(M_PI / 6), deg = 180.0 / M_PI;
  EXPECT_NEAR(fov("", 80, 40), 2 * std::atan(t / 2) * deg, 1e-9);  // x by default
  EXPECT_NEAR(fov("x", 80, 40), 2 * std::atan(t / 2) * deg, 1e-9);
  EXPECT_NEAR(fov("y", 80, 40), 60.0, 1e-9);
  EXPECT_NEAR(fov("diagonal", 80, 40), 2 * std::atan(t * 40 / std::sqrt(80.0 * 80 + 40 * 40)) * deg, 1e-9);
  EXPECT_NEAR(fov("smaller", 80, 40), 60.0, 1e-9);
  EXPECT_NEAR(fov("larger", 80, 40), 2 * std::atan(t / 2) * deg, 1e-9);
  EXPECT_NEAR(fov("smaller", 40, 80), 2 * std::atan(t * 2) * deg, 1e-9);
}

// Mitsuba's max_depth counts segments (2 = direct light only); Quasar's
// render.max_depth counts scattering events: one less; -1 = no cap.
TEST(MitsubaImport, MaxDepthAndSpp) {
  auto conv = [](const std::string& depth) {
    return import_xml(scene_xml("<integrator type=\"path\"><integer name=\"max_depth\" value=\"" + depth +
                                "\"/></integrator><bsdf type=\"diffuse\" id=\"m\"/>" + kRect));
  };
  EXPECT_EQ(conv("2").scene["render"]["max_depth"], 1);
  EXPECT_EQ(conv("65").scene["render"]["max_depth"], 64);
  EXPECT_FALSE(conv("-1").scene.contains("render"));
  EXPECT_NE(import_error(scene_xml("<integrator type=\"path\"><integer name=\"max_depth\" value=\"1\"/></integrator>")),
            "");
  MitsubaImport s = import_xml(scene_xml(
      "<sensor type=\"perspective\"><sampler type=\"independent\"><integer name=\"sample_count\" value=\"96\"/>"
      "</sampler><film type=\"hdrfilm\"><rfilter type=\"box\"/></film></sensor><bsdf type=\"diffuse\" id=\"m\"/>" +
          std::string(kRect),
      false));
  EXPECT_EQ(s.scene["render"]["spp"], 96);
}

// Operations apply in order, each after the previous: scale, rotate, translate.
TEST(MitsubaImport, TransformsAreBaked) {
  MitsubaImport im = import_xml(scene_xml(
      "<bsdf type=\"diffuse\" id=\"m\"/><shape type=\"rectangle\"><transform name=\"to_world\">"
      "<scale x=\"2\" y=\"1\" z=\"1\"/><rotate x=\"1\" angle=\"-90\"/><translate value=\"0, 3, 0\"/></transform>"
      "<ref id=\"m\"/></shape>"));
  const json& v = im.scene["objects"][0]["vertices"];
  // (-1, -1, 0) -> scale (-2, -1, 0) -> rotate -90 about x: (x, z, -y) = (-2, 0, 1) -> (-2, 3, 1).
  EXPECT_NEAR(v[0][0].get<double>(), -2, 1e-6);
  EXPECT_NEAR(v[0][1].get<double>(), 3, 1e-6);
  EXPECT_NEAR(v[0][2].get<double>(), 1, 1e-6);
  // The front (winding normal) is +y: (v1 - v0) x (v2 - v0).
  auto p = [&](int i) {
    return std::array<double, 3>{v[i][0].get<double>(), v[i][1].get<double>(), v[i][2].get<double>()};
  };
  const json& idx = im.scene["objects"][0]["indices"][0];
  auto a = p(idx[0]), b = p(idx[1]), c = p(idx[2]);
  double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  EXPECT_GT(e1[2] * e2[0] - e1[0] * e2[2], 0.0);  // the y component of e1 x e2
  // A matrix equal to the same operations gives the same vertices.
  MitsubaImport m2 = import_xml(scene_xml(
      "<bsdf type=\"diffuse\" id=\"m\"/><shape type=\"rectangle\"><transform name=\"to_world\">"
      "<matrix value=\"2 0 0 0  0 0 1 3  0 -1 0 0  0 0 0 1\"/></transform><ref id=\"m\"/></shape>"));
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(m2.scene["objects"][0]["vertices"][i][k].get<double>(), v[i][k].get<double>(), 1e-6);
}

TEST(MitsubaImport, FlipNormalsReversesTheFront) {
  auto first_tri = [](bool flip) {
    return import_xml(scene_xml(std::string("<bsdf type=\"diffuse\" id=\"m\"/><shape type=\"rectangle\">") +
                                (flip ? "<boolean name=\"flip_normals\" value=\"true\"/>" : "") +
                                "<ref id=\"m\"/></shape>"))
        .scene["objects"][0]["indices"][0];
  };
  json a = first_tri(false), b = first_tri(true);
  EXPECT_EQ(a[0], b[0]);
  EXPECT_EQ(a[1], b[2]);
  EXPECT_EQ(a[2], b[1]);
}

TEST(MitsubaImport, Parameters) {
  const std::string body =
      "<default name=\"r\" value=\"0.25\"/><bsdf type=\"diffuse\" id=\"m\"><rgb name=\"reflectance\" value=\"$r, 0.5, "
      "$r\"/></bsdf>" + std::string(kRect);
  EXPECT_EQ(first_material(import_xml(scene_xml(body)))["diffuse"], json({0.25, 0.5, 0.25}));
  MitsubaImportOptions opt;
  opt.defines["r"] = "0.125";
  EXPECT_EQ(first_material(import_xml(scene_xml(body), opt))["diffuse"], json({0.125, 0.5, 0.125}));
  std::string e = import_error(scene_xml("<bsdf type=\"diffuse\" id=\"m\">\n<rgb name=\"reflectance\" value=\"$nope\"/>"
                                         "</bsdf>"));
  EXPECT_NE(e.find("t.xml:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("$nope"), std::string::npos) << e;
}

TEST(MitsubaImport, Materials) {
  auto mat = [](const std::string& bsdf) { return first_material(import_xml(scene_xml(with_bsdf(bsdf)))); };
  // Dielectrics: ior = int_ior / ext_ior, Mitsuba's names; no two_sided key.
  json d = mat("<bsdf type=\"dielectric\" id=\"m\"/>");
  EXPECT_NEAR(d["dielectric"]["ior"].get<double>(), 1.5046 / 1.000277, 1e-12);
  EXPECT_FALSE(d.contains("two_sided"));
  d = mat("<bsdf type=\"roughdielectric\" id=\"m\"><string name=\"distribution\" value=\"ggx\"/>"
          "<string name=\"int_ior\" value=\"water\"/><float name=\"ext_ior\" value=\"1\"/>"
          "<float name=\"alpha_u\" value=\"0.1\"/><float name=\"alpha_v\" value=\"0.3\"/></bsdf>");
  EXPECT_NEAR(d["dielectric"]["ior"].get<double>(), 1.333, 1e-12);
  EXPECT_NEAR(d["dielectric"]["alpha_u"].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(d["dielectric"]["alpha_v"].get<double>(), 0.3, 1e-12);
  d = mat("<bsdf type=\"thindielectric\" id=\"m\"/>");
  EXPECT_EQ(d["dielectric"]["thin"], true);
  // Conductors: Mitsuba's default (no material) smooth one is Quasar's mirror.
  json c = mat("<bsdf type=\"conductor\" id=\"m\"/>");
  EXPECT_EQ(c["mirror"], json({1.0, 1.0, 1.0}));
  EXPECT_EQ(c["two_sided"], false);
  c = mat("<bsdf type=\"roughconductor\" id=\"m\"><string name=\"material\" value=\"Au\"/>"
          "<string name=\"distribution\" value=\"ggx\"/><float name=\"alpha\" value=\"0.2\"/></bsdf>");
  EXPECT_NEAR(c["conductor"]["eta"][0].get<double>(), 0.143036, 1e-9);
  EXPECT_NEAR(c["conductor"]["k"][2].get<double>(), 1.60336, 1e-9);
  EXPECT_NEAR(c["conductor"]["alpha"].get<double>(), 0.2, 1e-12);
  c = mat("<bsdf type=\"conductor\" id=\"m\"><rgb name=\"eta\" value=\"0.2, 0.9, 1.1\"/><rgb name=\"k\" value=\"3.9, "
          "2.4, 2.1\"/><rgb name=\"specular_reflectance\" value=\"0.5\"/></bsdf>");
  EXPECT_EQ(c["conductor"]["eta"], json({0.2, 0.9, 1.1}));
  EXPECT_EQ(c["conductor"]["specular"], json({0.5, 0.5, 0.5}));
  EXPECT_EQ(c["conductor"]["alpha"], 0.0);
  // Plastics.
  json p = mat("<bsdf type=\"plastic\" id=\"m\"><rgb name=\"diffuse_reflectance\" value=\"0.1, 0.2, 0.3\"/></bsdf>");
  EXPECT_EQ(p["plastic"]["diffuse"], json({0.1, 0.2, 0.3}));
  EXPECT_NEAR(p["plastic"]["ior"].get<double>(), 1.49 / 1.000277, 1e-12);
  EXPECT_EQ(p["plastic"]["alpha"], 0.0);
  p = mat("<bsdf type=\"twosided\" id=\"m\"><bsdf type=\"roughplastic\"><string name=\"distribution\" value=\"ggx\"/>"
          "<float name=\"alpha\" value=\"0.3\"/><boolean name=\"nonlinear\" value=\"true\"/></bsdf></bsdf>");
  EXPECT_NEAR(p["plastic"]["alpha"].get<double>(), 0.3, 1e-12);
  EXPECT_EQ(p["plastic"]["nonlinear"], true);
  EXPECT_FALSE(p.contains("two_sided"));  // twosided: Quasar's default
  // Beckmann (Mitsuba's default distribution) becomes GGX, with a warning.
  MitsubaImport b = import_xml(scene_xml(with_bsdf("<bsdf type=\"roughconductor\" id=\"m\"/>")));
  EXPECT_TRUE(has_warning(b, "beckmann")) << (b.warnings.empty() ? "" : b.warnings[0]);
  EXPECT_NE(import_error(scene_xml(with_bsdf("<bsdf type=\"conductor\" id=\"m\"><string name=\"material\" "
                                             "value=\"Unobtainium\"/></bsdf>"))),
            "");
}

TEST(MitsubaImport, Emitters) {
  MitsubaImport im = import_xml(scene_xml(
      "<bsdf type=\"diffuse\" id=\"m\"/>" + std::string(kRect) +
      "<emitter type=\"point\"><point name=\"position\" value=\"1, 2, 3\"/><rgb name=\"intensity\" value=\"4\"/>"
      "</emitter>"
      "<emitter type=\"directional\"><vector name=\"direction\" value=\"0, -2, 0\"/></emitter>"
      "<emitter type=\"spot\"><transform name=\"to_world\"><lookat origin=\"0, 2, 0\" target=\"0, 0, 0\" "
      "up=\"0, 0, 1\"/></transform><float name=\"cutoff_angle\" value=\"40\"/></emitter>"
      "<emitter type=\"constant\"><rgb name=\"radiance\" value=\"0.5, 0.6, 0.7\"/></emitter>"
      "<shape type=\"rectangle\"><emitter type=\"area\"><rgb name=\"radiance\" value=\"5\"/></emitter></shape>"));
  const json& L = im.scene["lights"];
  ASSERT_EQ(L.size(), 4u);
  EXPECT_EQ(L[0], json({{"type", "point"}, {"position", {1.0, 2.0, 3.0}}, {"intensity", {4.0, 4.0, 4.0}}}));
  EXPECT_EQ(L[1]["direction"], json({0.0, -1.0, 0.0}));
  EXPECT_EQ(L[1]["irradiance"], json({1.0, 1.0, 1.0}));
  EXPECT_EQ(L[2]["type"], "spot");
  EXPECT_EQ(L[2]["position"], json({0.0, 2.0, 0.0}));
  EXPECT_NEAR(L[2]["direction"][1].get<double>(), -1.0, 1e-12);
  EXPECT_EQ(L[2]["cutoff_angle"], 40.0);
  EXPECT_EQ(L[2]["beam_width"], 30.0);  // Mitsuba's default: 3/4 of the cutoff
  EXPECT_EQ(L[3], json({{"type", "environment"}, {"radiance", {0.5, 0.6, 0.7}}}));
  const json& o = im.scene["objects"][1];
  EXPECT_EQ(o["emission"]["radiance"], json({5.0, 5.0, 5.0}));
  EXPECT_EQ(o["material"], "(mitsuba default diffuse)");
}

TEST(MitsubaImport, MediumAndNullBoundary) {
  MitsubaImport im = import_xml(scene_xml(
      "<emitter type=\"constant\"/><shape type=\"cube\"><bsdf type=\"null\"/>"
      "<medium type=\"homogeneous\" name=\"interior\"><rgb name=\"sigma_t\" value=\"2, 4, 8\"/>"
      "<float name=\"albedo\" value=\"0.5\"/><float name=\"scale\" value=\"2\"/><phase type=\"hg\">"
      "<float name=\"g\" value=\"0.3\"/></phase></medium></shape>"));
  const json& o = im.scene["objects"][0];
  EXPECT_EQ(o["medium"]["sigma_s"], json({2.0, 4.0, 8.0}));
  EXPECT_EQ(o["medium"]["sigma_a"], json({2.0, 4.0, 8.0}));
  EXPECT_EQ(o["medium"]["g"], 0.3);
  EXPECT_EQ(im.scene["materials"][o["material"].get<std::string>()], json({{"index_matched", true}}));
}

// Unsupported input: an error with the file and line, or a warning with the line.
TEST(MitsubaImport, ErrorsNameTheLine) {
  auto line_of = [](const std::string& e) {
    size_t a = e.find("t.xml:");
    return a == std::string::npos ? -1 : std::atoi(e.c_str() + a + 6);
  };
  std::string e = import_error(scene_xml("\n\n<include filename=\"other.xml\"/>"));
  EXPECT_EQ(line_of(e), 5) << e;
  EXPECT_NE(e.find("include"), std::string::npos) << e;
  e = import_error(scene_xml("\n<shape type=\"cylinder\"/>"));
  EXPECT_EQ(line_of(e), 4) << e;
  EXPECT_NE(e.find("cylinder"), std::string::npos) << e;
  e = import_error(scene_xml("\n\n\n<bsdf type=\"hair\" id=\"m\"/>" + std::string(kRect)));
  EXPECT_EQ(line_of(e), 6) << e;
  e = import_error(scene_xml("<emitter type=\"envmap\"/>"));
  EXPECT_NE(e.find("envmap"), std::string::npos) << e;
  e = import_error(scene_xml("<shape type=\"rectangle\"><ref id=\"nothing\"/></shape>"));
  EXPECT_NE(e.find("nothing"), std::string::npos) << e;
  e = import_error("<scene version=\"3.0.0\">\n<shape type=\"rectangle\">\n</scene>");
  EXPECT_NE(e.find("XML syntax error"), std::string::npos) << e;
  EXPECT_NE(import_error("<scene><shape type=\"rectangle\"/></scene>"), "");  // no version
  EXPECT_NE(import_error(scene_xml("", false)), "");                        // no sensor
  // An unknown property is reported, not dropped silently.
  MitsubaImport im = import_xml(scene_xml(
      "<bsdf type=\"diffuse\" id=\"m\">\n<float name=\"roughness\" value=\"0.3\"/></bsdf>" + std::string(kRect)));
  ASSERT_TRUE(has_warning(im, "roughness"));
  EXPECT_TRUE(has_warning(im, "line 4:"));
}

// A loader error on the converted scene names the XML line of its shape.
TEST(MitsubaImport, LoaderErrorsNameTheXmlLine) {
  const std::string path = testing::TempDir() + "/mitsuba_bad_medium.xml";
  {
    std::ofstream f(path);
    // A medium inside an open rectangle: the loader refuses the unclosed boundary.
    f << scene_xml("<emitter type=\"point\"><point name=\"position\" value=\"0, 5, 0\"/></emitter>\n\n<shape type=\"rectangle\"><bsdf type=\"null\"/>"
                   "<medium type=\"homogeneous\" name=\"interior\"/></shape>");
  }
  try {
    load_scene(path);
    FAIL() << "an open medium boundary must be refused";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path + ":5:"), std::string::npos) << what;
  }
}

// An imported medium loads: a closed cube with a null BSDF and an interior
// homogeneous medium becomes an index-matched boundary around one medium.
TEST(MitsubaImport, MediumSceneLoads) {
  const std::string path = testing::TempDir() + "/mitsuba_medium.xml";
  {
    std::ofstream f(path);
    f << scene_xml("<emitter type=\"point\"><point name=\"position\" value=\"0, 5, 0\"/></emitter>"
                   "<shape type=\"cube\"><bsdf type=\"null\"/><medium type=\"homogeneous\" name=\"interior\">"
                   "<rgb name=\"sigma_t\" value=\"1, 2, 3\"/><phase type=\"hg\"><float name=\"g\" value=\"0.5\"/>"
                   "</phase></medium><transform name=\"to_world\"><translate value=\"0, 0, 4\"/></transform></shape>");
  }
  Scene s = load_scene(path);
  ASSERT_EQ(s.media.size(), 1u);
  EXPECT_TRUE(s.features & FEAT_MEDIA);
}
