// OpenCL runtime: devices, a context and queue on one device, programs built
// from the embedded kernel sources through an on-disk binary cache, buffers
// with named, size-reporting allocation errors.
#pragma once
#ifndef CL_HPP_ENABLE_EXCEPTIONS  // also a compile definition of quasar_core (its precompiled header)
#define CL_HPP_ENABLE_EXCEPTIONS
#endif
#include <CL/opencl.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace quasar {

// Any OpenCL failure, with the call, the error name and what was being done.
class ClError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

const char* cl_error_name(cl_int code);

struct DeviceInfo {
  int index = -1;  // position in list_devices(), across platforms
  cl::Platform platform;
  cl::Device device;
  std::string platform_name, platform_version;
  std::string name, vendor, version, driver_version, opencl_c_version;
  cl_device_type type = 0;
  cl_uint compute_units = 0;
  cl_ulong global_mem = 0, max_alloc = 0;
  size_t max_work_group = 0;
  std::string type_name() const;
};

// Every device of every platform; empty when no platform is installed.
std::vector<DeviceInfo> list_devices();

// `sel`: "" = a GPU if any (GPU number local_rank modulo their count, so
// that the ranks of an MPI job on one node spread over its GPUs), else the
// first CPU device; a number = the index in list_devices(); otherwise a
// case-insensitive substring of the device or platform name. Throws ClError
// listing the devices when nothing matches.
DeviceInfo select_device(const std::string& sel, int local_rank = 0);

// What a program build did (for --stats, tests and the benchmark).
struct BuildReport {
  bool from_cache = false;
  bool cache_rejected = false;  // a cached binary existed but failed to load: rebuilt
  double ms = 0.0;
  std::string log;              // the build log, always read
  std::string cache_file;
  std::string options;
};

class ClContext {
 public:
  explicit ClContext(const DeviceInfo& info);

  // Builds kernels/<main_file> (includes expanded) with `options`, through the
  // program cache. On failure throws ClError naming program, options, device
  // and the build log.
  cl::Program build(const std::string& main_file, const std::string& options, BuildReport* report = nullptr);

  // A device buffer of `bytes` (at least 16: OpenCL refuses empty buffers),
  // initialised from `host` when given. `what` names the buffer in errors
  // ("photon buffer (2.0e7 photons)") and in the allocation statistics.
  cl::Buffer buffer(const std::string& what, size_t bytes, const void* host = nullptr,
                    cl_mem_flags flags = CL_MEM_READ_WRITE);
  template <class T>
  cl::Buffer buffer_from(const std::string& what, const std::vector<T>& v, cl_mem_flags flags = CL_MEM_READ_ONLY) {
    return buffer(what, v.size() * sizeof(T), v.empty() ? nullptr : v.data(), flags);
  }

  struct Allocation {
    std::string what;
    size_t bytes;
  };
  const std::vector<Allocation>& allocations() const { return allocations_; }
  size_t allocated_bytes() const;

  const DeviceInfo& info() const { return info_; }
  cl::Context& context() { return context_; }
  cl::CommandQueue& queue() { return queue_; }

 private:
  DeviceInfo info_;
  cl::Context context_;
  cl::CommandQueue queue_;
  std::vector<Allocation> allocations_;
};

// The program cache folder: $QUASAR_CACHE_DIR, else $XDG_CACHE_HOME/quasar,
// else ~/.cache/quasar. QUASAR_NO_CACHE=1 disables the cache.
std::string program_cache_dir();

// The hex SHA-256 of everything that affects a compiled program.
std::string program_cache_key(const std::string& source, const std::string& options, const DeviceInfo& dev);

// Throws ClError "<what>: <call> failed: <CL_ERROR_NAME> (<code>)".
[[noreturn]] void throw_cl(const std::string& what, const cl::Error& e);

}  // namespace quasar
