#include "rubblequake/output/progress.h"

#include <unistd.h>

#include <cstdio>
#include <utility>

namespace rubblequake::output {

Progress::Progress(std::string label, long total)
    : label_(std::move(label)), total_(total > 0 ? total : 1), tty_(isatty(STDERR_FILENO)) {}

void Progress::update(long done) {
  const int pct = static_cast<int>(100.0 * static_cast<double>(done) / static_cast<double>(total_));
  if (tty_) {
    if (pct == last_percent_) return;
    const int width = 40, filled = pct * width / 100;
    std::fprintf(stderr, "\r%s [%s%s] %3d%%", label_.c_str(), std::string(filled, '#').c_str(),
                 std::string(width - filled, ' ').c_str(), pct);
    std::fflush(stderr);
  } else {
    if (pct / 10 == last_percent_ / 10 && last_percent_ >= 0) return;
    std::fprintf(stderr, "%s: %d%% (%ld of %ld)\n", label_.c_str(), pct, done, total_);
  }
  last_percent_ = pct;
}

void Progress::finish() {
  update(total_);
  if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace rubblequake::output
