#include "gaitlift/core/status.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace gaitlift {
namespace {
std::atomic<bool> g_check_throws{false};
}

void SetCheckThrows(bool throws) { g_check_throws = throws; }

namespace internal {
void CheckFailed(const char* file, int line, const char* cond, const std::string& msg) {
  std::string text = std::string(file) + ":" + std::to_string(line) + ": check failed: " + cond;
  if (!msg.empty()) text += ": " + msg;
  if (g_check_throws) throw std::logic_error(text);
  std::fprintf(stderr, "gaitlift internal error (please report): %s\n", text.c_str());
  std::abort();
}
}  // namespace internal
}  // namespace gaitlift
