#include "photon/illuminance.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "image/image_io.h"
#include "kernels/shared/intersect.h"

namespace quasar {

IlluminanceMaps::IlluminanceMaps(const Scene& scene, const DeviceScene& dev)
    : dev_(dev), sensors_(scene.sensors) {
  const size_t n = scene.triangle_count();
  sensor_of_.assign(n, -1);
  area_.assign(n, 0.0);
  flux_.assign(n * 3, 0.0);
  for (size_t t = 0; t < n; ++t) area_[t] = scene.shade[t].area;
  for (size_t i = 0; i < sensors_.size(); ++i)
    for (int t = sensors_[i].first_prim; t < sensors_[i].first_prim + sensors_[i].prim_count; ++t)
      sensor_of_[t] = (int)i;
  probe_ = 1e-4f * dev.radius;
}

std::vector<double> IlluminanceMaps::sums() const {
  std::vector<double> s = flux_;
  s.push_back((double)passes_);
  return s;
}

void IlluminanceMaps::set_sums(const std::vector<double>& sums) {
  if (sums.size() != flux_.size() + 1)
    throw std::invalid_argument("IlluminanceMaps::set_sums: " + std::to_string(sums.size()) + " values, expected " +
                                std::to_string(flux_.size() + 1));
  std::copy(sums.begin(), sums.end() - 1, flux_.begin());
  passes_ = (long long)sums.back();
}

void IlluminanceMaps::add_pass(std::vector<Photon>& photons, bool keep_direct) {
  // Which triangle each photon lies on: a short ray from just above the
  // photon back along its incoming direction, through the host build of the
  // traversal (the photon does not carry its triangle).
  std::vector<int> tri(photons.size(), -1);
  tbb::parallel_for(size_t(0), photons.size(), [&](size_t i) {
    const Photon& p = photons[i];
    vec3 wi = v3a(p.wi), pos = v3a(p.pos);
    vec3 o = vmadd(pos, wi, probe_);
    Hit h;
    if (bvh_intersect(dev_.bvh.nodes.data(), dev_.bvh.tris.data(), o, vneg(wi), 2.0f * probe_, &h))
      tri[i] = dev_.leaf_to_scene[h.prim];
  });
  size_t out = 0;
  for (size_t i = 0; i < photons.size(); ++i) {
    const Photon& p = photons[i];
    int t = tri[i];
    bool on_sensor = t >= 0 && sensor_of_[t] >= 0;
    if (on_sensor)
      for (int c = 0; c < 3; ++c) flux_[(size_t)t * 3 + c] += p.power[c];
    int event = p.tag >> PHOTON_EVENT_SHIFT;
    bool keep = keep_direct || event > 0;
    // A photon on a sensor whose material scatters nothing non-specularly
    // stays in the map harmlessly: every gather convolves it with a zero BSDF.
    if (keep) photons[out++] = p;
  }
  photons.resize(out);
  ++passes_;
}

std::vector<IlluminanceMaps::Row> IlluminanceMaps::rows(size_t i) const {
  std::vector<Row> r;
  const SensorMesh& s = sensors_[i];
  for (int t = s.first_prim; t < s.first_prim + s.prim_count; ++t) {
    Row row{t - s.first_prim, area_[t], {0, 0, 0}};
    for (int c = 0; c < 3; ++c)
      row.e[c] = passes_ > 0 && area_[t] > 0 ? flux_[(size_t)t * 3 + c] / (area_[t] * (double)passes_) : 0.0;
    r.push_back(row);
  }
  return r;
}

double IlluminanceMaps::mean_luminance(size_t i) const {
  double a = 0, e = 0;
  for (auto& row : rows(i)) {
    a += row.area;
    e += row.area * (0.2126 * row.e[0] + 0.7152 * row.e[1] + 0.0722 * row.e[2]);
  }
  return a > 0 ? e / a : 0.0;
}

void IlluminanceMaps::write(const std::string& stem) const {
  for (size_t i = 0; i < sensors_.size(); ++i) {
    std::string base = stem + "." + (sensors_[i].name.empty() ? "sensor" + std::to_string(i) : sensors_[i].name);
    auto rs = rows(i);
    ensure_parent_dir(base);
    std::ofstream csv(base + ".illuminance.csv");
    if (!csv) throw std::runtime_error(base + ".illuminance.csv: cannot write");
    csv << "# irradiance per triangle, W/m^2, averaged over " << passes_ << " passes\n";
    csv << "triangle,area_m2,E_r,E_g,E_b,E_luminance\n";
    for (auto& r : rs)
      csv << r.triangle << "," << r.area << "," << r.e[0] << "," << r.e[1] << "," << r.e[2] << ","
          << 0.2126 * r.e[0] + 0.7152 * r.e[1] + 0.0722 * r.e[2] << "\n";
    csv << "# mean (area-weighted) luminance-weighted irradiance: " << mean_luminance(i) << "\n";
    std::vector<float> strip(rs.size() * 3);
    for (size_t k = 0; k < rs.size(); ++k)
      for (int c = 0; c < 3; ++c) strip[k * 3 + c] = (float)rs[k].e[c];
    if (!rs.empty()) write_exr(base + ".illuminance.exr", (int)rs.size(), 1, {{"", &strip}});
  }
}

}  // namespace quasar
