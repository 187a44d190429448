#include "photon/illuminance.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "image/image_io.h"
#include "io/files.h"

namespace quasar {

namespace {
double lum(const double* e) { return 0.2126 * e[0] + 0.7152 * e[1] + 0.0722 * e[2]; }
}  // namespace

IlluminanceMaps::IlluminanceMaps(const Scene& scene, const DeviceScene& dev)
    : dev_(dev), sensors_(scene.sensors) {
  const size_t n = scene.triangle_count();
  sensor_of_.assign(n, -1);
  area_.assign(n, 0.0);
  flux_.assign(n * 6, 0.0);
  ng_.assign(n, v3s(0.0f));
  pass_sum_.assign(sensors_.size() * 3, 0.0);
  pass_sum2_.assign(sensors_.size() * 3, 0.0);
  for (size_t t = 0; t < n; ++t) area_[t] = scene.shade[t].area;
  for (size_t i = 0; i < sensors_.size(); ++i)
    for (int t = sensors_[i].first_prim; t < sensors_[i].first_prim + sensors_[i].prim_count; ++t) {
      sensor_of_[t] = (int)i;
      const float* q = &scene.tri_pos[(size_t)t * 9];
      ng_[t] = vnormalize(vcross(vsub(v3a(q + 3), v3a(q)), vsub(v3a(q + 6), v3a(q))));
    }
}

std::vector<double> IlluminanceMaps::sums() const {
  std::vector<double> s = flux_;
  s.insert(s.end(), pass_sum_.begin(), pass_sum_.end());
  s.insert(s.end(), pass_sum2_.begin(), pass_sum2_.end());
  s.push_back((double)passes_);
  return s;
}

void IlluminanceMaps::set_sums(const std::vector<double>& sums) {
  const size_t need = flux_.size() + pass_sum_.size() + pass_sum2_.size() + 1;
  if (sums.size() != need)
    throw std::invalid_argument("IlluminanceMaps::set_sums: " + std::to_string(sums.size()) + " values, expected " +
                                std::to_string(need));
  auto it = sums.begin();
  for (auto* v : {&flux_, &pass_sum_, &pass_sum2_}) {
    std::copy(it, it + (std::ptrdiff_t)v->size(), v->begin());
    it += (std::ptrdiff_t)v->size();
  }
  passes_ = (long long)*it;
}

void IlluminanceMaps::add_pass(std::vector<Photon>& photons, const std::vector<int>& leaf_prims, bool keep_direct) {
  if (leaf_prims.size() != photons.size())
    throw std::invalid_argument("IlluminanceMaps::add_pass: " + std::to_string(leaf_prims.size()) +
                                " triangles for " + std::to_string(photons.size()) + " photons");
  // The scene triangle each photon lies on, as the photon kernel hit it;
  // volume photons (-1) lie on no surface, and no sensor claims them.
  const int leaves = (int)dev_.leaf_to_scene.size();
  std::vector<int> tri(photons.size(), -1);
  for (size_t i = 0; i < photons.size(); ++i) {
    const int leaf = leaf_prims[i];
    if (leaf >= leaves) throw std::out_of_range("IlluminanceMaps::add_pass: triangle " + std::to_string(leaf));
    if (leaf >= 0) tri[i] = dev_.leaf_to_scene[(size_t)leaf];
  }
  std::vector<double> pass_lum(sensors_.size() * 2, 0.0);  // this pass, per sensor x (front, back)
  size_t out = 0;
  for (size_t i = 0; i < photons.size(); ++i) {
    const Photon& p = photons[i];
    int t = tri[i];
    int si = t >= 0 ? sensor_of_[t] : -1;
    if (si >= 0) {
      // Front: the photon arrives on the side ng points to (wi, toward where
      // it came from, is on that side).
      int side = vdot(v3a(p.wi), ng_[t]) >= 0.0f ? 0 : 1;
      for (int c = 0; c < 3; ++c) flux_[(size_t)t * 6 + side * 3 + c] += p.power[c];
      pass_lum[(size_t)si * 2 + side] += 0.2126 * p.power[0] + 0.7152 * p.power[1] + 0.0722 * p.power[2];
    }
    int event = p.tag >> PHOTON_EVENT_SHIFT;
    bool keep = (keep_direct || event > 0) && !(si >= 0 && sensors_[si].transparent);
    // A photon on an opaque sensor whose material scatters nothing
    // non-specularly stays in the map harmlessly: every gather convolves it
    // with a zero BSDF.
    if (keep) photons[out++] = p;
  }
  photons.resize(out);
  for (size_t si = 0; si < sensors_.size(); ++si) {
    double a = 0;
    for (int t = sensors_[si].first_prim; t < sensors_[si].first_prim + sensors_[si].prim_count; ++t) a += area_[t];
    if (!(a > 0)) continue;
    double e[3] = {(pass_lum[si * 2] + pass_lum[si * 2 + 1]) / a, pass_lum[si * 2] / a, pass_lum[si * 2 + 1] / a};
    for (int k = 0; k < 3; ++k) {
      pass_sum_[si * 3 + k] += e[k];
      pass_sum2_[si * 3 + k] += e[k] * e[k];
    }
  }
  ++passes_;
}

std::vector<IlluminanceMaps::Row> IlluminanceMaps::rows(size_t i) const {
  std::vector<Row> r;
  const SensorMesh& s = sensors_[i];
  for (int t = s.first_prim; t < s.first_prim + s.prim_count; ++t) {
    Row row{t - s.first_prim, area_[t], {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    const double scale = passes_ > 0 && area_[t] > 0 ? 1.0 / (area_[t] * (double)passes_) : 0.0;
    for (int c = 0; c < 3; ++c) {
      row.e_front[c] = flux_[(size_t)t * 6 + c] * scale;
      row.e_back[c] = flux_[(size_t)t * 6 + 3 + c] * scale;
      row.e[c] = row.e_front[c] + row.e_back[c];
    }
    r.push_back(row);
  }
  return r;
}

double IlluminanceMaps::mean_luminance(size_t i, Side side) const {
  double a = 0, e = 0;
  for (auto& row : rows(i)) {
    a += row.area;
    e += row.area * lum(side == kFront ? row.e_front : side == kBack ? row.e_back : row.e);
  }
  return a > 0 ? e / a : 0.0;
}

double IlluminanceMaps::mean_luminance_stderr(size_t i, Side side) const {
  if (passes_ < 2) return 0.0;
  const double n = (double)passes_;
  const double m = pass_sum_[i * 3 + side] / n;
  const double var = std::max(0.0, (pass_sum2_[i * 3 + side] - n * m * m) / (n - 1.0));
  return std::sqrt(var / n);
}

void IlluminanceMaps::write(const std::string& stem, OutputSet* set) const {
  OutputSet own;
  OutputSet& files = set ? *set : own;
  for (size_t i = 0; i < sensors_.size(); ++i) {
    std::string base = stem + "." + (sensors_[i].name.empty() ? "sensor" + std::to_string(i) : sensors_[i].name);
    auto rs = rows(i);
    std::ofstream csv(files.stage(base + ".illuminance.csv"));
    if (!csv) throw std::runtime_error(base + ".illuminance.csv: cannot write");
    csv << "# irradiance per triangle, W/m^2, averaged over " << passes_ << " passes\n";
    csv << "triangle,area_m2,E_r,E_g,E_b,E_luminance,E_front_luminance,E_back_luminance\n";
    for (auto& r : rs)
      csv << r.triangle << "," << r.area << "," << r.e[0] << "," << r.e[1] << "," << r.e[2] << "," << lum(r.e) << ","
          << lum(r.e_front) << "," << lum(r.e_back) << "\n";
    csv << "# mean (area-weighted) luminance-weighted irradiance: " << mean_luminance(i) << " +- "
        << mean_luminance_stderr(i) << " (standard error over passes)\n";
    csv << "# from the front side: " << mean_luminance(i, kFront) << " +- " << mean_luminance_stderr(i, kFront)
        << "; from the back side: " << mean_luminance(i, kBack) << " +- " << mean_luminance_stderr(i, kBack) << "\n";
    std::vector<float> strip(rs.size() * 3);
    for (size_t k = 0; k < rs.size(); ++k)
      for (int c = 0; c < 3; ++c) strip[k * 3 + c] = (float)rs[k].e[c];
    if (!csv.flush()) throw std::runtime_error(base + ".illuminance.csv: writing failed");
    if (!rs.empty()) write_exr(base + ".illuminance.exr", (int)rs.size(), 1, {{"", &strip}}, &files);
  }
  if (!set) own.commit();
}

}  // namespace quasar
