#pragma once
// The files a `bagnold run` reads and writes, checked before the run starts: a run that would
// lose its result at the end (an unwritable summary) or overwrite one of its own files (the
// same path given twice) is refused as bad input, not discovered after hours of stepping.
#include <string>
#include <vector>

namespace bagnold::cli {

struct RunFile {
  std::string option;  ///< "--out", "--summary", "--checkpoint", "--restart", "scene"
  std::string path;    ///< "" = not given
  bool written = true;
};

/// Throws SceneError naming the option and the path if two files are the same (except a
/// checkpoint rewritten in place by the run it restarts) or an output cannot be written there.
void check_run_files(const std::vector<RunFile>& files);

/// Write `text` to `path` through a temporary file and a rename, so that a reader never sees a
/// half-written file; throws std::runtime_error naming the path if any step fails.
void write_text_atomically(const std::string& path, const std::string& text);

}  // namespace bagnold::cli
