// Progress of a long loop: a redrawn bar with ETA on a terminal, one plain line every N items
// otherwise (logs, CI), so the output stays readable in both places.
#pragma once
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace dg {

// "42s", "3m05s", "2h07m".
std::string format_duration(double seconds);
// "[#####.....]" of `width` cells inside the brackets.
std::string render_bar(int64_t done, int64_t total, int width);

class Progress {
 public:
  // `first` is where this run starts (a resumed run counts its rate and ETA from there);
  // plain_every: items between plain lines when `out` is not a terminal.
  Progress(std::string label, int64_t total, int64_t first = 0, int64_t plain_every = 100, std::FILE* out = stderr);
  // Force the terminal or plain form (tests, --no-progress).
  Progress& set_tty(bool on) {
    tty_ = on;
    return *this;
  }
  bool tty() const { return tty_; }

  // `done` items so far; `fields` is appended after the counter ("loss 0.0312  410 samples/s").
  void update(int64_t done, const std::string& fields);
  // A line of its own (validation, checkpoint) without tearing the bar.
  void message(const std::string& line);
  // Ends the bar's line.
  void finish();

  double elapsed_seconds() const;
  // Remaining time at the rate of this run so far; negative when unknown.
  double eta_seconds(int64_t done) const;

 private:
  std::string line(int64_t done, const std::string& fields) const;
  std::string label_;
  int64_t total_, first_, plain_every_;
  std::FILE* out_;
  bool tty_;
  bool bar_open_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace dg
