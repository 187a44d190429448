// Struct layouts (kernels/probe.cl) and RNG streams (kernels/rng_test.cl):
// the device's view must equal the host build exactly.
#include <cstddef>
#include <cstring>
#include <sstream>

#include "check/check.h"
#include "kernels/shared/layout_fields.h"
#include "kernels/shared/rng.h"
#include "kernels/shared/types.h"

namespace quasar {

// Every sizeof and offsetof of kernels/shared/layout_fields.h, and the scalar
// sizes, as the device reports them, against the host's.
CheckResult check_layout(const DeviceInfo& dev, const CheckOptions&) {
  std::vector<int> host;
  std::vector<std::string> names;
#define QL_SIZE(T) host.push_back((int)sizeof(T)), names.push_back("sizeof(" #T ")");
#define QL_FIELD(T, f) host.push_back((int)offsetof(T, f)), names.push_back("offsetof(" #T ", " #f ")");
  QUASAR_LAYOUT_FIELDS
#undef QL_SIZE
#undef QL_FIELD
  host.push_back(4), names.push_back("sizeof(int)");
  host.push_back(4), names.push_back("sizeof(uint)");
  host.push_back(4), names.push_back("sizeof(float)");
  CheckResult r;
  if (host.size() <= 40u) {
    r.detail = "layout_fields.h lists only " + std::to_string(host.size()) + " entries: the probe is incomplete";
    return r;
  }
  ClContext cl(dev);
  cl::Program prog = cl.build("probe.cl", "");
  cl::Kernel k(prog, "probe_layout");
  std::vector<int> got(host.size() + 1, -7);
  cl::Buffer buf = cl.buffer("probe output", got.size() * sizeof(int));
  cl.queue().enqueueWriteBuffer(buf, CL_TRUE, 0, got.size() * sizeof(int), got.data());
  k.setArg(0, buf);
  cl.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(1));
  cl.queue().enqueueReadBuffer(buf, CL_TRUE, 0, got.size() * sizeof(int), got.data());
  std::ostringstream bad;
  int n_bad = 0;
  for (size_t i = 0; i < host.size(); ++i)
    if (got[i] != host[i] && n_bad++ < 4) bad << "; " << names[i] << " device " << got[i] << " host " << host[i];
  if (got[host.size()] != -1) {
    ++n_bad;
    bad << "; the probe wrote a different number of entries";
  }
  r.passed = n_bad == 0;
  r.detail = std::to_string(host.size()) + " sizes and offsets, " + std::to_string(n_bad) + " differ" + bad.str();
  return r;
}

// Philox streams for many counters, seeds, passes: u32 and u01 bit for bit
// (odd items' u01 by QMC: rng_qmc_start, as camera samples draw them).
CheckResult check_rng(const DeviceInfo& dev, const CheckOptions&) {
  const int items = 4096, per = 13;  // 13: not a multiple of 4, crosses block boundaries
  ClContext cl(dev);
  cl::Program prog = cl.build("rng_test.cl", "");
  cl::Kernel k(prog, "rng_stream");
  cl::Buffer bu = cl.buffer("u32", (size_t)items * per * 4), bf = cl.buffer("u01", (size_t)items * per * 4);
  long long compared = 0, mismatches = 0, out_of_range = 0;
  std::ostringstream first;
  first.precision(9);
  for (uint32_t seed : {check_seed(1u), 0xdeadbeefu}) {
    for (uint32_t pass : {0u, 7u, 0xffffffffu}) {
      k.setArg(0, seed);
      k.setArg(1, pass);
      k.setArg(2, (cl_uint)RNG_DOMAIN_TEST);
      k.setArg(3, per);
      k.setArg(4, bu);
      k.setArg(5, bf);
      cl.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(items));
      std::vector<uint32_t> du((size_t)items * per);
      std::vector<float> df((size_t)items * per);
      cl.queue().enqueueReadBuffer(bu, CL_TRUE, 0, du.size() * 4, du.data());
      cl.queue().enqueueReadBuffer(bf, CL_TRUE, 0, df.size() * 4, df.data());
      for (int i = 0; i < items; ++i) {
        Rng rng = rng_make(seed, pass, (uint32_t)i, RNG_DOMAIN_TEST);
        if (i & 1) rng_qmc_start(&rng, (uint32_t)(i >> 1) & 15u, rng_qmc_seed(seed, pass, (uint32_t)i, RNG_DOMAIN_TEST));
        for (int j = 0; j < per; ++j) {
          size_t at = (size_t)i * per + j;
          uint32_t hu = rng_u32(&rng);
          float hf = rng_u01(&rng);
          compared += 2;
          bool bad = hu != du[at] || as_uint(hf) != as_uint(df[at]);
          out_of_range += !(hf >= 0.0f && hf < 1.0f);
          if (bad && mismatches++ < 3)
            first << "; seed " << seed << " pass " << pass << " item " << i << " draw " << j << ": host " << hu
                  << "/" << hf << " device " << du[at] << "/" << df[at];
        }
      }
    }
  }
  CheckResult r;
  r.passed = mismatches == 0 && out_of_range == 0;
  r.detail = std::to_string(compared) + " draws, " + std::to_string(mismatches) + " differ" +
             (out_of_range ? ", " + std::to_string(out_of_range) + " host u01 outside [0,1)" : "") + first.str();
  return r;
}

}  // namespace quasar
