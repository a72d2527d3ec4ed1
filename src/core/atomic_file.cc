#include "gaitlift/core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>

namespace gaitlift {
namespace {

namespace fs = std::filesystem;

std::string ParentDir(const std::string& path) {
  fs::path p(path);
  const fs::path parent = p.parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

// A file being written: an fd plus, when O_TMPFILE was not available, the
// name of the hidden temporary.
struct TempFile {
  int fd = -1;
  std::string named_temp;  // Empty for an O_TMPFILE file.
  std::string target;
};

Status WriteAll(int fd, std::string_view content, const std::string& path) {
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return IoError(path + ": write failed: " + std::strerror(errno));
    }
    done += static_cast<size_t>(n);
  }
  return Status::Ok();
}

std::string RandomSuffix() {
  std::random_device rd;
  static const char kHex[] = "0123456789abcdef";
  std::string s;
  for (int i = 0; i < 12; ++i) s += kHex[rd() % 16];
  return s;
}

void Discard(TempFile& t) {
  if (t.fd >= 0) ::close(t.fd);
  if (!t.named_temp.empty()) ::unlink(t.named_temp.c_str());
  t.fd = -1;
}

StatusOr<TempFile> WriteTemp(const std::string& path, std::string_view content) {
  TempFile t;
  t.target = path;
  const std::string dir = ParentDir(path);
#ifdef O_TMPFILE
  t.fd = ::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0644);
#endif
  if (t.fd < 0) {
    const fs::path p(path);
    t.named_temp = (fs::path(dir) / ("." + p.filename().string() + ".tmp-" + RandomSuffix())).string();
    t.fd = ::open(t.named_temp.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0644);
    if (t.fd < 0) {
      return IoError(path + ": cannot create a file in " + dir + ": " + std::strerror(errno));
    }
  }
  // Not fsync'd: a kill or a failure still never leaves a half file (the
  // rename comes after the last byte), and a sync cost 1.4-4.6 ms a file
  // here, up to 7 % of a 270-frame clip's whole reconstruct (atomic_file.h).
  Status s = WriteAll(t.fd, content, path);
  if (!s.ok()) {
    Discard(t);
    return s;
  }
  // The file mode follows the umask like an ordinary new file.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(t.fd, 0666 & ~mask);
  return t;
}

Status Publish(TempFile& t) {
  if (t.named_temp.empty()) {
    // Give the unnamed file a hidden name, then rename it over the target.
    const fs::path p(t.target);
    const std::string dir = ParentDir(t.target);
    const std::string linked = (fs::path(dir) / ("." + p.filename().string() + ".tmp-" + RandomSuffix())).string();
    const std::string proc = "/proc/self/fd/" + std::to_string(t.fd);
    if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, linked.c_str(), AT_SYMLINK_FOLLOW) != 0) {
      const std::string err = std::strerror(errno);
      Discard(t);
      return IoError(t.target + ": cannot link the written file: " + err);
    }
    t.named_temp = linked;
  }
  if (::rename(t.named_temp.c_str(), t.target.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    Discard(t);
    return IoError(t.target + ": cannot replace the file: " + err);
  }
  t.named_temp.clear();
  ::close(t.fd);
  t.fd = -1;
  return Status::Ok();
}

}  // namespace

Status WriteFileAtomically(const std::string& path, std::string_view content) {
  return WriteFilesAtomically({PendingFile{path, std::string(content)}});
}

// Fault injection for the tests: GAITLIFT_TEST_PAUSE_BEFORE_RENAME_MS makes the
// process wait with every temporary written and none renamed, so a test can
// kill it exactly mid-write.
void PauseForTests() {
  const char* ms = std::getenv("GAITLIFT_TEST_PAUSE_BEFORE_RENAME_MS");
  if (ms) ::usleep(static_cast<useconds_t>(std::atoi(ms)) * 1000u);
}

Status WriteFilesAtomically(const std::vector<PendingFile>& files) {
  std::vector<TempFile> temps;
  for (const PendingFile& f : files) {
    auto t = WriteTemp(f.path, f.content);
    if (!t.ok()) {
      for (TempFile& done : temps) Discard(done);
      return t.status();
    }
    temps.push_back(*t);
  }
  PauseForTests();
  for (size_t i = 0; i < temps.size(); ++i) {
    Status s = Publish(temps[i]);
    if (!s.ok()) {
      for (size_t k = i + 1; k < temps.size(); ++k) Discard(temps[k]);
      return s;
    }
  }
  return Status::Ok();
}

bool SamePath(const std::string& a, const std::string& b) {
  if (a == b) return true;
  std::error_code ec, ec2;
  const fs::path pa = fs::weakly_canonical(fs::absolute(a, ec), ec);
  const fs::path pb = fs::weakly_canonical(fs::absolute(b, ec2), ec2);
  if (ec || ec2) return false;
  return pa == pb;
}

Status CheckOutputPath(const std::string& output, const std::vector<std::string>& inputs, const std::string& what) {
  if (output.empty()) return InvalidArgument(what + ": empty output path");
  std::error_code ec;
  if (fs::is_directory(output, ec)) return InvalidArgument(what + " " + output + ": is a folder, expected a file path");
  const std::string dir = ParentDir(output);
  if (!fs::is_directory(dir, ec)) {
    return InvalidArgument(what + " " + output + ": folder " + dir + " does not exist (create it first)");
  }
  for (const std::string& in : inputs) {
    if (in.empty()) continue;
    if (SamePath(output, in) || (fs::exists(output, ec) && fs::exists(in, ec) && fs::equivalent(output, in, ec))) {
      return InvalidArgument(what + " " + output + ": is also an input file or another output (" + in +
                             "); choose another path");
    }
  }
  return Status::Ok();
}

}  // namespace gaitlift
