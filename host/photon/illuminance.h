// Illuminance maps: every mesh flagged "sensor" records the irradiance it
// receives (W/m^2 per triangle, RGB and luminance-weighted) from the photons
// of every pass, direct ones included, split by the side the light arrives
// from (front: the side the geometric normal points to). A transparent sensor
// (an index-matched surface) records the photons crossing it and changes
// nothing: the flux through a plane, upward and downward apart. Each sensor's
// mean also gets a standard error from its pass-to-pass spread. Written as CSV
// (one row per triangle and the area-weighted means) and as an EXR strip (one
// pixel per triangle).
#pragma once
#include <string>
#include <vector>

#include "kernels/shared/types.h"
#include "device/device_scene.h"
#include "scene/scene.h"

namespace quasar {

class OutputSet;  // io/files.h

class IlluminanceMaps {
 public:
  IlluminanceMaps(const Scene& scene, const DeviceScene& dev);
  bool empty() const { return sensors_.empty(); }

  // Adds one pass: photons as read back (before the canonical ordering,
  // tag still carrying the event number), with the triangle each lies on as
  // the photon kernel wrote it (`leaf_prims[i]`, a BVH leaf index, -1 for a
  // volume photon: kernels/shared/photon_tracer.h, photon_write). Removes from
  // `photons` those that only the sensors needed: direct photons (event 0)
  // unless `keep_direct`, and every crossing of a transparent sensor (no
  // scattering event).
  void add_pass(std::vector<Photon>& photons, const std::vector<int>& leaf_prims, bool keep_direct);

  enum Side { kBoth = 0, kFront = 1, kBack = 2 };

  struct Row {
    int triangle;  // index within the sensor mesh
    double area;
    double e[3];        // W/m^2, all the light received (both sides)
    double e_front[3];  // from the front side (light travelling against ng)
    double e_back[3];   // from the back side
  };
  // Irradiance of each triangle of sensor `i`, averaged over passes.
  std::vector<Row> rows(size_t i) const;
  // Area-weighted mean luminance-weighted irradiance of sensor `i`, from `side`.
  double mean_luminance(size_t i, Side side = kBoth) const;
  // Its standard error: the spread of the per-pass means over sqrt(passes)
  // (passes are independent); 0 with fewer than two passes.
  double mean_luminance_stderr(size_t i, Side side = kBoth) const;
  long long passes() const { return passes_; }
  const std::vector<SensorMesh>& sensors() const { return sensors_; }

  // The accumulators (flux per scene triangle and side, the per-pass sums
  // and sums of squares behind the standard errors, then the pass count as a
  // double), for the reduction of a distributed render; set_sums replaces
  // them with the reduced ones.
  std::vector<double> sums() const;
  void set_sums(const std::vector<double>& sums);

  // Writes STEM.<sensor>.illuminance.csv and .exr for every sensor, renamed
  // into place by set->commit() when `set` is given (io/files.h).
  void write(const std::string& stem, OutputSet* set = nullptr) const;

 private:
  const DeviceScene& dev_;
  std::vector<SensorMesh> sensors_;
  std::vector<int> sensor_of_;     // per scene triangle: sensor index or -1
  std::vector<double> area_;       // per scene triangle
  std::vector<double> flux_;       // per scene triangle, 2 sides x RGB, summed over passes
  std::vector<vec3> ng_;           // per scene triangle, unit geometric normal (sensors only)
  std::vector<double> pass_sum_, pass_sum2_;  // per sensor x side (kBoth..kBack): per-pass mean luminance
  long long passes_ = 0;
};

}  // namespace quasar
