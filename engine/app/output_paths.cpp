#include "output_paths.hpp"

#include <fmt/core.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "bagnold/scene/strict_table.hpp"

namespace bagnold::cli {

namespace fs = std::filesystem;

namespace {

void check_writable(const RunFile& f) {
  const fs::path p(f.path);
  std::error_code ec;
  if (fs::is_directory(p, ec)) {
    throw SceneError(fmt::format("{} `{}`: is a directory; give a file name", f.option, f.path));
  }
  const fs::path parent = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) {
    throw SceneError(fmt::format("{} `{}`: the directory `{}` does not exist", f.option, f.path, parent.string()));
  }
  // Opened for writing as the run will open it (access() would say yes to root on a file system
  // that refuses files, such as /proc); a file made only for the test is removed at once, an
  // existing one is not truncated: a refused run leaves no trace.
  const bool exists = fs::exists(p, ec);
  const int fd = open(p.c_str(), exists ? O_WRONLY : O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) {
    throw SceneError(fmt::format("{} `{}`: cannot be written ({})", f.option, f.path, std::strerror(errno)));
  }
  close(fd);
  if (!exists) fs::remove(p, ec);
}

}  // namespace

void check_run_files(const std::vector<RunFile>& files) {
  std::vector<fs::path> resolved(files.size());
  for (std::size_t a = 0; a < files.size(); ++a) {
    if (files[a].path.empty()) continue;
    std::error_code ec;
    resolved[a] = fs::weakly_canonical(fs::absolute(files[a].path), ec);
    if (ec) resolved[a] = fs::absolute(files[a].path).lexically_normal();
    for (std::size_t b = 0; b < a; ++b) {
      if (files[b].path.empty() || resolved[a] != resolved[b]) continue;
      const bool in_place = (files[a].option == "--checkpoint" && files[b].option == "--restart") ||
                            (files[a].option == "--restart" && files[b].option == "--checkpoint");
      if (in_place) continue;  // a restarted run rewrites its checkpoint atomically: intended
      throw SceneError(fmt::format("{} `{}` and {} `{}` are the same file: one would overwrite the other; give "
                                   "each its own path",
                                   files[b].option, files[b].path, files[a].option, files[a].path));
    }
  }
  for (const auto& f : files) {
    if (!f.path.empty() && f.written) check_writable(f);
  }
}

void write_text_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error(fmt::format("cannot write `{}` ({})", tmp, std::strerror(errno)));
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(fmt::format("cannot rename `{}` to `{}` ({})", tmp, path, ec.message()));
  }
}

}  // namespace bagnold::cli
