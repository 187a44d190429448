// files.cpp: input-file checks, output-path checks, atomic writes (files.h).
#include "io/files.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace quasar {
namespace fs = std::filesystem;

namespace {

std::string folder_of(const std::string& path) {
  fs::path dir = fs::path(path).parent_path();
  return dir.empty() ? "." : dir.string();
}

std::string size_text(uintmax_t bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / 1048576.0);
  return buf;
}

// A new empty file "PATH.XXXXXX.tmp" beside `path`: its name, or "" with errno set.
std::string make_temp_beside(const std::string& path) {
  std::string name = path + ".XXXXXX.tmp";
  int fd = ::mkstemps(name.data(), 4);  // suffix ".tmp": 4 characters
  if (fd < 0) return "";
  ::close(fd);
  return name;
}

void sync_file(const std::string& path, int flags) {
  int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

std::string input_file_problem(const std::string& path, uintmax_t max_bytes) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) return "";
  if (fs::is_directory(st)) return "is a folder, not a file";
  if (!fs::is_regular_file(st)) return "is a device, a FIFO or a socket, not a file";
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) return "cannot read its size: " + ec.message();
  if (size > max_bytes) return "is " + size_text(size) + ", more than the limit of " + size_text(max_bytes);
  return "";
}

bool path_is_inside(const std::string& path, const std::string& dir) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  const fs::path d = fs::weakly_canonical(fs::absolute(dir.empty() ? "." : dir, ec), ec);
  if (ec) return false;
  auto pi = p.begin();
  for (auto di = d.begin(); di != d.end(); ++di, ++pi) {
    if (di->empty()) continue;  // the trailing "" of "dir/"
    if (pi == p.end() || *pi != *di) return false;
  }
  return true;
}

void check_output_path(const std::string& path, const std::string& option) {
  const std::string where = option + " " + path + ": ";
  if (path.empty()) throw std::runtime_error(option + ": empty file name");
  if (path.back() == '/') throw std::runtime_error(where + "names a folder; give a file name");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (fs::is_directory(st)) throw std::runtime_error(where + "is a folder; give a file name");
  if (fs::exists(st) && !fs::is_regular_file(st))
    throw std::runtime_error(where + "exists and is not a regular file (a device, FIFO or socket)");
  const std::string dir = folder_of(path);
  for (fs::path a = dir; !a.empty(); a = a.parent_path()) {
    const fs::file_status s = fs::status(a, ec);
    if (fs::exists(s)) {
      if (!fs::is_directory(s)) throw std::runtime_error(where + a.string() + " is a file, not a folder");
      break;
    }
    if (a == a.parent_path()) break;
  }
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(where + "cannot create the folder " + dir + ": " + ec.message());
  const std::string probe = make_temp_beside(path);
  if (probe.empty()) throw std::runtime_error(where + "the folder " + dir + " is not writable: " + std::strerror(errno));
  ::unlink(probe.c_str());
}

OutputSet::~OutputSet() {
  for (const Staged& s : staged_) ::unlink(s.tmp.c_str());
}

std::string OutputSet::stage(const std::string& path) {
  std::error_code ec;
  fs::create_directories(folder_of(path), ec);  // a failure is reported by the creation below
  const std::string tmp = make_temp_beside(path);
  if (tmp.empty())
    throw std::runtime_error(path + ": cannot create a temporary file in " + folder_of(path) + ": " +
                             std::strerror(errno));
  staged_.push_back({tmp, path});
  return tmp;
}

void OutputSet::commit() {
  if (staged_.empty()) return;
  for (const Staged& s : staged_) sync_file(s.tmp, O_RDONLY);
  const std::string dir = folder_of(staged_.front().path);
  int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) ::flock(dfd, LOCK_EX);  // the lock goes with the descriptor
  std::string error;
  size_t done = 0;
  for (; done < staged_.size(); ++done) {
    const Staged& s = staged_[done];
    if (std::rename(s.tmp.c_str(), s.path.c_str()) != 0) {
      error = s.path + ": cannot rename " + s.tmp + " over it: " + std::strerror(errno);
      break;
    }
  }
  if (dfd >= 0) {
    ::fsync(dfd);  // the renames are durable once the folder is synced
    ::close(dfd);
  }
  for (size_t i = done; i < staged_.size(); ++i) ::unlink(staged_[i].tmp.c_str());
  staged_.clear();
  if (!error.empty()) throw std::runtime_error(error);
}

void write_file_atomically(const std::string& path, const std::string& bytes) {
  OutputSet set;
  const std::string tmp = set.stage(path);
  int fd = ::open(tmp.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(tmp + ": cannot open: " + std::strerror(errno));
  size_t done = 0;
  while (done < bytes.size()) {
    ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string e = std::strerror(errno);
      ::close(fd);
      throw std::runtime_error(path + ": write failed: " + e);
    }
    done += size_t(n);
  }
  ::close(fd);
  set.commit();
}

}  // namespace quasar
