// The render queue records profiling timestamps (host/cl/runtime.cpp), which
// per-kernel timing depends on (scripts/kernel-times.sh, docs/performance.md):
// a kernel's event on ClContext's queue has a start and an end, end >= start.
#include "device_harness.h"

namespace quasar {

TEST(QueueProfiling, KernelEventsCarryTimestamps) {
  FOR_EACH_DEVICE(d) {
    ClContext cl(d);
    cl::Program prog = cl.build("rng_test.cl", "");
    cl::Kernel k(prog, "rng_stream");
    const int items = 64, per = 4;
    cl::Buffer bu = cl.buffer("u32", (size_t)items * per * 4), bf = cl.buffer("u01", (size_t)items * per * 4);
    k.setArg(0, (cl_uint)1u);
    k.setArg(1, (cl_uint)0u);
    k.setArg(2, (cl_uint)3u);
    k.setArg(3, per);
    k.setArg(4, bu);
    k.setArg(5, bf);
    cl::Event ev;
    cl.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(items), cl::NullRange, nullptr, &ev);
    ev.wait();
    cl_ulong start = 0, end = 0;
    try {
      start = ev.getProfilingInfo<CL_PROFILING_COMMAND_START>();
      end = ev.getProfilingInfo<CL_PROFILING_COMMAND_END>();
    } catch (const cl::Error& e) {
      ADD_FAILURE() << d.name << ": no profiling timestamps (" << e.what() << " " << e.err()
                    << "): queue without CL_QUEUE_PROFILING_ENABLE?";
    }
    EXPECT_GT(start, 0u) << d.name;
    EXPECT_GE(end, start) << d.name;
  }
}

}  // namespace quasar
