#include "cl/runtime.h"

#include <openssl/evp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "cl/kernel_sources.h"

namespace quasar {

const char* cl_error_name(cl_int c) {
  switch (c) {
#define Q(x) case x: return #x;
    Q(CL_SUCCESS) Q(CL_DEVICE_NOT_FOUND) Q(CL_DEVICE_NOT_AVAILABLE) Q(CL_COMPILER_NOT_AVAILABLE)
    Q(CL_MEM_OBJECT_ALLOCATION_FAILURE) Q(CL_OUT_OF_RESOURCES) Q(CL_OUT_OF_HOST_MEMORY)
    Q(CL_BUILD_PROGRAM_FAILURE) Q(CL_INVALID_VALUE) Q(CL_INVALID_DEVICE) Q(CL_INVALID_BINARY)
    Q(CL_INVALID_BUILD_OPTIONS) Q(CL_INVALID_PROGRAM) Q(CL_INVALID_KERNEL_NAME) Q(CL_INVALID_KERNEL_ARGS)
    Q(CL_INVALID_ARG_INDEX) Q(CL_INVALID_ARG_VALUE) Q(CL_INVALID_ARG_SIZE) Q(CL_INVALID_MEM_OBJECT)
    Q(CL_INVALID_WORK_GROUP_SIZE) Q(CL_INVALID_WORK_ITEM_SIZE) Q(CL_INVALID_GLOBAL_WORK_SIZE)
    Q(CL_INVALID_BUFFER_SIZE) Q(CL_INVALID_COMMAND_QUEUE) Q(CL_INVALID_CONTEXT) Q(CL_PLATFORM_NOT_FOUND_KHR)
    Q(CL_INVALID_PLATFORM) Q(CL_INVALID_OPERATION) Q(CL_INVALID_PROGRAM_EXECUTABLE)
    Q(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST) Q(CL_MISALIGNED_SUB_BUFFER_OFFSET)
#undef Q
    default: return "CL_UNKNOWN_ERROR";
  }
}

void throw_cl(const std::string& what, const cl::Error& e) {
  std::ostringstream ss;
  ss << what << ": " << e.what() << " failed: " << cl_error_name(e.err()) << " (" << e.err() << ")";
  throw ClError(ss.str());
}

std::string DeviceInfo::type_name() const {
  if (type & CL_DEVICE_TYPE_GPU) return "GPU";
  if (type & CL_DEVICE_TYPE_CPU) return "CPU";
  if (type & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  return "other";
}

// PoCL code-generates each kernel twice in a cold build: a generic work-group
// function when the program's binary is read for the program cache, and one
// specialised to the launch's local size at the first launch. The generic one
// renders as fast on this project's kernels and a cold build costs about a
// third less without the second (docs/performance.md, "Cold builds"), so
// PoCL uses it unless the user sets the variable. Other drivers ignore it.
static void apply_driver_defaults() { ::setenv("POCL_WORK_GROUP_SPECIALIZATION", "0", 0); }

std::vector<DeviceInfo> list_devices() {
  apply_driver_defaults();
  std::vector<DeviceInfo> out;
  std::vector<cl::Platform> platforms;
  try {
    cl::Platform::get(&platforms);
  } catch (const cl::Error&) {
    return out;  // no ICD installed: no platform, not an error here
  }
  for (auto& p : platforms) {
    std::vector<cl::Device> devs;
    try {
      p.getDevices(CL_DEVICE_TYPE_ALL, &devs);
    } catch (const cl::Error&) {
      continue;
    }
    for (auto& d : devs) {
      DeviceInfo i;
      i.index = (int)out.size();
      i.platform = p;
      i.device = d;
      i.platform_name = p.getInfo<CL_PLATFORM_NAME>();
      i.platform_version = p.getInfo<CL_PLATFORM_VERSION>();
      i.name = d.getInfo<CL_DEVICE_NAME>();
      i.vendor = d.getInfo<CL_DEVICE_VENDOR>();
      i.version = d.getInfo<CL_DEVICE_VERSION>();
      i.driver_version = d.getInfo<CL_DRIVER_VERSION>();
      i.opencl_c_version = d.getInfo<CL_DEVICE_OPENCL_C_VERSION>();
      i.type = d.getInfo<CL_DEVICE_TYPE>();
      i.compute_units = d.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
      i.global_mem = d.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
      i.max_alloc = d.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
      i.max_work_group = d.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
      for (auto& s : {&i.name, &i.vendor, &i.version, &i.driver_version, &i.platform_name, &i.opencl_c_version})
        while (!s->empty() && (s->back() == '\0' || s->back() == ' ')) s->pop_back();
      out.push_back(i);
    }
  }
  return out;
}

static std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return (char)std::tolower(c); });
  return s;
}

DeviceInfo select_device(const std::string& sel, int local_rank) {
  auto devs = list_devices();
  if (devs.empty())
    throw ClError("no OpenCL device found: install an OpenCL driver (scripts/setup.sh installs PoCL), "
                  "or point OCL_ICD_VENDORS at a folder with the vendor's .icd file");
  auto describe = [&] {
    std::ostringstream ss;
    for (auto& d : devs) ss << "\n  [" << d.index << "] " << d.name << " (" << d.platform_name << ", " << d.type_name() << ")";
    return ss.str();
  };
  if (sel.empty()) {
    // The processes of a distributed render on one node take the GPUs in
    // turn (docs/distributed.md); they share the CPU device.
    std::vector<const DeviceInfo*> gpus;
    for (auto& d : devs)
      if (d.type & CL_DEVICE_TYPE_GPU) gpus.push_back(&d);
    if (!gpus.empty()) return *gpus[(size_t)std::max(local_rank, 0) % gpus.size()];
    for (auto& d : devs)
      if (d.type & CL_DEVICE_TYPE_CPU) return d;
    return devs[0];
  }
  bool numeric = std::all_of(sel.begin(), sel.end(), [](unsigned char c) { return std::isdigit(c); });
  if (numeric) {
    long idx = std::strtol(sel.c_str(), nullptr, 10);
    if (sel.size() < 6 && idx >= 0 && idx < (long)devs.size()) return devs[idx];
    throw ClError("--device " + sel + ": no device with that index; devices:" + describe());
  }
  for (auto& d : devs)
    if (lower(d.name).find(lower(sel)) != std::string::npos || lower(d.platform_name).find(lower(sel)) != std::string::npos)
      return d;
  throw ClError("--device " + sel + ": no device name contains \"" + sel + "\"; devices:" + describe());
}

ClContext::ClContext(const DeviceInfo& info) : info_(info) {
  try {
    context_ = cl::Context(info.device);
    // Profiling timestamps on every command: per-kernel device times for
    // POCL_TRACING=text and scripts/kernel-times.sh (docs/performance.md);
    // the cost is two clock reads per command.
    queue_ = cl::CommandQueue(context_, info.device, CL_QUEUE_PROFILING_ENABLE);
  } catch (const cl::Error& e) {
    throw_cl("creating a context on " + info.name, e);
  }
}

size_t ClContext::allocated_bytes() const {
  size_t s = 0;
  for (auto& a : allocations_) s += a.bytes;
  return s;
}

cl::Buffer ClContext::buffer(const std::string& what, size_t bytes, const void* host, cl_mem_flags flags) {
  size_t n = std::max<size_t>(bytes, 16);
  auto mib = [](double b) {
    char s[64];
    std::snprintf(s, sizeof s, "%.1f MiB", b / (1024.0 * 1024.0));
    return std::string(s);
  };
  if (n > info_.max_alloc)
    throw ClError("allocating " + what + ": " + mib((double)n) + " exceeds the largest buffer " + info_.name +
                  " allows (" + mib((double)info_.max_alloc) + ", device memory " + mib((double)info_.global_mem) + ")");
  try {
    cl::Buffer b;
    if (host && bytes > 0) {
      b = cl::Buffer(context_, flags | CL_MEM_COPY_HOST_PTR, n == bytes ? n : bytes, const_cast<void*>(host));
    } else {
      b = cl::Buffer(context_, flags, n);
    }
    allocations_.push_back({what, n});
    return b;
  } catch (const cl::Error& e) {
    throw_cl("allocating " + what + " (" + mib((double)n) + ") on " + info_.name, e);
  }
}

// ---- Program cache --------------------------------------------------------

std::string program_cache_dir() {
  if (const char* d = std::getenv("QUASAR_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/quasar";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/quasar";
  return "/tmp/quasar-cache";
}

static std::string sha256_hex(const std::string& data) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(data.data(), data.size(), md, &len, EVP_sha256(), nullptr);
  static const char* hex = "0123456789abcdef";
  std::string s;
  for (unsigned i = 0; i < len; ++i) {
    s += hex[md[i] >> 4];
    s += hex[md[i] & 15];
  }
  return s;
}

std::string program_cache_key(const std::string& source, const std::string& options, const DeviceInfo& dev) {
  // Every input that changes the binary; fields separated so that no two
  // different inputs concatenate to the same text.
  std::ostringstream ss;
  ss << "quasar " << QUASAR_VERSION << '\x1f' << options << '\x1f' << dev.platform_name << '\x1f'
     << dev.platform_version << '\x1f' << dev.name << '\x1f' << dev.vendor << '\x1f' << dev.version << '\x1f'
     << dev.driver_version << '\x1f' << source;
  return sha256_hex(ss.str());
}

static void mkdirs(const std::string& path) {
  std::string cur;
  std::istringstream in(path);
  std::string part;
  if (!path.empty() && path[0] == '/') cur = "/";
  while (std::getline(in, part, '/')) {
    if (part.empty()) continue;
    cur += part + "/";
    ::mkdir(cur.c_str(), 0755);
  }
}

// Cache file: magic, payload length, SHA-256 of the payload, payload. A file
// that fails any check is treated as absent (and overwritten after rebuild).
static const char kMagic[8] = {'Q', 'S', 'R', 'B', 'I', 'N', '0', '1'};

static bool read_cached(const std::string& file, std::vector<unsigned char>& bin) {
  std::ifstream f(file, std::ios::binary);
  if (!f) return false;
  char magic[8];
  uint64_t len = 0;
  char digest[64];
  if (!f.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0) return false;
  if (!f.read(reinterpret_cast<char*>(&len), 8) || len == 0 || len > (1ull << 31)) return false;
  if (!f.read(digest, 64)) return false;
  bin.resize(len);
  if (!f.read(reinterpret_cast<char*>(bin.data()), (std::streamsize)len)) return false;
  return sha256_hex(std::string(bin.begin(), bin.end())) == std::string(digest, 64);
}

static void write_cached(const std::string& file, const std::vector<unsigned char>& bin) {
  std::string tmp = file + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) return;  // an unwritable cache only costs time
    uint64_t len = bin.size();
    std::string digest = sha256_hex(std::string(bin.begin(), bin.end()));
    f.write(kMagic, 8);
    f.write(reinterpret_cast<const char*>(&len), 8);
    f.write(digest.data(), 64);
    f.write(reinterpret_cast<const char*>(bin.data()), (std::streamsize)bin.size());
    if (!f) {
      std::remove(tmp.c_str());
      return;
    }
  }
  std::rename(tmp.c_str(), file.c_str());  // atomic: readers see the old or the new file
}

static std::string build_log(const cl::Program& p, const cl::Device& d) {
  try {
    std::string log = p.getBuildInfo<CL_PROGRAM_BUILD_LOG>(d);
    while (!log.empty() && (log.back() == '\0' || log.back() == '\n' || log.back() == ' ')) log.pop_back();
    return log;
  } catch (const cl::Error&) {
    return "(no build log)";
  }
}

cl::Program ClContext::build(const std::string& main_file, const std::string& options, BuildReport* report) {
  auto t0 = std::chrono::steady_clock::now();
  BuildReport rep;
  rep.options = options;
  std::string source = expand_kernel_source(main_file);
  bool use_cache = !(std::getenv("QUASAR_NO_CACHE") && std::string(std::getenv("QUASAR_NO_CACHE")) == "1");
  std::string dir = program_cache_dir();
  std::string key = program_cache_key(source, options, info_);
  rep.cache_file = dir + "/" + key + ".bin";

  cl::Program program;
  bool built = false;
  if (use_cache) {
    std::vector<unsigned char> bin;
    if (read_cached(rep.cache_file, bin)) {
      try {
        cl::Program::Binaries bins{bin};
        program = cl::Program(context_, {info_.device}, bins);
        program.build({info_.device}, options.c_str());
        built = true;
        rep.from_cache = true;
      } catch (const cl::Error&) {
        rep.cache_rejected = true;  // stale or foreign binary: rebuild from source below
      }
    } else if (access(rep.cache_file.c_str(), F_OK) == 0) {
      rep.cache_rejected = true;  // corrupt entry
    }
  }
  if (!built) {
    program = cl::Program(context_, source);
    try {
      program.build({info_.device}, options.c_str());
    } catch (const cl::Error& e) {
      std::ostringstream ss;
      ss << "building kernels/" << main_file << " for " << info_.name << " (" << info_.platform_name << ")"
         << " with options \"" << options << "\" failed: " << cl_error_name(e.err()) << "\nbuild log:\n"
         << build_log(program, info_.device);
      throw ClError(ss.str());
    }
    if (use_cache) {
      try {
        auto bins = program.getInfo<CL_PROGRAM_BINARIES>();
        if (!bins.empty() && !bins[0].empty()) {
          mkdirs(dir);
          write_cached(rep.cache_file, bins[0]);
        }
      } catch (const cl::Error&) {
      }
    }
  }
  rep.log = build_log(program, info_.device);
  rep.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (std::getenv("QUASAR_VERBOSE_BUILD") && !rep.log.empty())
    std::fprintf(stderr, "build log of kernels/%s (%s):\n%s\n", main_file.c_str(), options.c_str(), rep.log.c_str());
  // One line a build, appended (a write under PIPE_BUF is atomic, so test
  // processes running side by side do not interleave): which programs a run
  // builds, from source or from the cache (docs/performance.md, "Cold builds").
  if (const char* trace = std::getenv("QUASAR_BUILD_TRACE"); trace && *trace) {
    if (FILE* f = std::fopen(trace, "a")) {
      std::fprintf(f, "%s\t%s\t%s\t%.0f\n", main_file.c_str(), options.c_str(), rep.from_cache ? "cache" : "source", rep.ms);
      std::fclose(f);
    }
  }
  if (report) *report = rep;
  return program;
}

}  // namespace quasar
