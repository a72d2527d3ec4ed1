// Atomic output: a file is written beside its target and renamed over it
// only when complete, so a failure or a kill never leaves a half file and
// the previous file stays intact.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "gaitlift/core/status.h"

namespace gaitlift {

// Writes `content` to `path` atomically: the bytes go into an unnamed file in
// the target's folder (O_TMPFILE where the file system has it, else a hidden
// temporary that is removed on failure) and then replace `path` in one
// rename. Like most converters it does not force them to disk (no fsync):
// after a power cut, not a kill, the newest output may be missing or empty.
Status WriteFileAtomically(const std::string& path, std::string_view content);

// Several outputs written as one: all temporaries first, then the renames.
struct PendingFile {
  std::string path;
  std::string content;
};
Status WriteFilesAtomically(const std::vector<PendingFile>& files);

// Refuses an output path that names the same file as one of the inputs, or a
// folder, or lies in a folder that does not exist. `what` names the option.
// Whether two paths name the same file (after making them absolute and
// resolving what exists of them), whether or not it exists yet.
bool SamePath(const std::string& a, const std::string& b);

Status CheckOutputPath(const std::string& output, const std::vector<std::string>& inputs,
                       const std::string& what);

}  // namespace gaitlift
