// Illuminance maps: every mesh flagged "sensor" records the irradiance it
// receives (W/m^2 per triangle, RGB and luminance-weighted) from the photons
// of every pass, direct ones included. Written as CSV (one row per triangle
// and the area-weighted mean) and as an EXR strip (one pixel per triangle).
#pragma once
#include <string>
#include <vector>

#include "kernels/shared/types.h"
#include "render/device_scene.h"
#include "scene/scene.h"

namespace quasar {

class IlluminanceMaps {
 public:
  IlluminanceMaps(const Scene& scene, const DeviceScene& dev);
  bool empty() const { return sensors_.empty(); }

  // Adds one pass: photons as read back (before the canonical ordering,
  // tag still carrying the event number). Removes from `photons` those that
  // only the sensors needed: direct photons (event 0) unless `keep_direct`,
  // and photons on sensor triangles whose material scatters nothing.
  void add_pass(std::vector<Photon>& photons, bool keep_direct);

  struct Row {
    int triangle;  // index within the sensor mesh
    double area;
    double e[3];   // W/m^2
  };
  // Irradiance of each triangle of sensor `i`, averaged over passes.
  std::vector<Row> rows(size_t i) const;
  double mean_luminance(size_t i) const;  // area-weighted
  const std::vector<SensorMesh>& sensors() const { return sensors_; }

  // The accumulators (flux per scene triangle, RGB, then the pass count as a
  // double), for the reduction of a distributed render; set_sums replaces
  // them with the reduced ones.
  std::vector<double> sums() const;
  void set_sums(const std::vector<double>& sums);

  // Writes STEM.<sensor>.illuminance.csv and .exr for every sensor.
  void write(const std::string& stem) const;

 private:
  const DeviceScene& dev_;
  std::vector<SensorMesh> sensors_;
  std::vector<int> sensor_of_;     // per scene triangle: sensor index or -1
  std::vector<double> area_;       // per scene triangle
  std::vector<double> flux_;       // per scene triangle, RGB, summed over passes
  long long passes_ = 0;
  float probe_ = 1e-4f;            // ray probe length to find a photon's triangle
};

}  // namespace quasar
