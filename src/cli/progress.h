// A progress line on stderr, redrawn in place when stderr is a terminal
// (nothing otherwise, or with --quiet).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <iostream>
#include <string>

namespace gaitlift::cli {

struct Progress {
  bool quiet = false;
  std::string label;
  int last = -1;
  void operator()(size_t done, size_t total) {
    if (quiet || total == 0 || !isatty(STDERR_FILENO)) return;
    const int pct = static_cast<int>(100 * done / total);
    if (pct == last) return;
    last = pct;
    std::cerr << "\r" << label << " " << pct << " % (" << done << "/" << total << ")" << (done >= total ? "\n" : "")
              << std::flush;
  }
};

}  // namespace gaitlift::cli
