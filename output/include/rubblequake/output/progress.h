#pragma once
// Progress on long runs: a bar on a terminal, plain lines otherwise (every 10 %), on stderr.
#include <string>

namespace rubblequake::output {

class Progress {
 public:
  Progress(std::string label, long total);
  void update(long done);
  void finish();

 private:
  std::string label_;
  long total_;
  int last_percent_ = -1;
  bool tty_;
};

}  // namespace rubblequake::output
