// files.h: the checks and the write discipline for every file Quasar reads
// or writes (docs/production.md, "Files").
//
// Reading: a path given for a mesh, a texture or a scene must name a regular
// file of bounded size; a device (/dev/zero), a FIFO or a folder is refused
// before it is opened, so that reading never blocks or spins.
//
// Writing: every image, layer, illuminance map and checkpoint is written to a
// uniquely named temporary file in its final folder and renamed over the
// final name. An OutputSet renames a render's files together while holding a
// lock on the first file's folder, so two renders given the same --out leave
// one render's complete set, never a mix; files it did not commit are removed.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace quasar {

// The largest scene, mesh or texture file read (each is read whole into memory).
constexpr uintmax_t kMaxInputFileBytes = uintmax_t(2) << 30;

// What is wrong with reading `path` as a file, "" when nothing is: it exists
// but is not a regular file (symbolic links followed): "is a folder, not a
// file", "is a device, a FIFO or a socket, not a file"; or it holds more than
// `max_bytes`. A missing file passes: the caller's open reports it.
std::string input_file_problem(const std::string& path, uintmax_t max_bytes = kMaxInputFileBytes);

// True when `path`, made absolute with symbolic links resolved, lies inside
// the folder `dir` (the same, resolved).
bool path_is_inside(const std::string& path, const std::string& dir);

// Throws std::runtime_error, naming `option` and `path`, unless a file can be
// created at `path`: not a folder or a name ending in '/', no ancestor that is
// a file, the folder creatable and writable (tried with a temporary file,
// which is removed).
void check_output_path(const std::string& path, const std::string& option);

// Files written together and renamed into place at once (see above).
class OutputSet {
 public:
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();  // removes every temporary file not committed

  // Creates the folder of `path` if missing and a new, empty, uniquely named
  // temporary file beside it ("NAME.XXXXXX.tmp"); returns the temporary's name.
  std::string stage(const std::string& path);
  // fsyncs and renames every staged file over its final name, holding a lock
  // on the first file's folder; on failure removes what is not renamed and throws.
  void commit();

 private:
  struct Staged {
    std::string tmp, path;
  };
  std::vector<Staged> staged_;
};

// `bytes` to `path` through a one-file OutputSet.
void write_file_atomically(const std::string& path, const std::string& bytes);

}  // namespace quasar
