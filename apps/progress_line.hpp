#pragma once
/// The progress line of a long command (synth, track, export-bop, demo): on
/// a terminal it is rewritten in place on stderr and ended with a newline
/// once; when stderr is not a terminal nothing is written, and the command's
/// one-line summary on stdout is all there is.
#include <unistd.h>

#include <cstdarg>
#include <cstdio>

namespace lct::app {

class ProgressLine {
 public:
  ProgressLine() : enabled_(isatty(STDERR_FILENO) != 0) {}
  ~ProgressLine() { finish(); }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  bool enabled() const { return enabled_; }

  /// Replaces the line by the printf-formatted text.
  __attribute__((format(printf, 2, 3))) void show(const char* format, ...) {
    if (!enabled_) return;
    std::fputc('\r', stderr);
    va_list args;
    va_start(args, format);
    std::vfprintf(stderr, format, args);
    va_end(args);
    std::fputs("   ", stderr);  // clears the tail of a longer earlier text
    std::fflush(stderr);
    shown_ = true;
  }

  /// Ends a shown line with its newline (once; the destructor calls it).
  void finish() {
    if (!shown_) return;
    std::fputc('\n', stderr);
    std::fflush(stderr);
    shown_ = false;
  }

 private:
  bool enabled_;
  bool shown_ = false;
};

}  // namespace lct::app
