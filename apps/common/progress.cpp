#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace dg {

std::string format_duration(double seconds) {
  if (!(seconds >= 0) || !std::isfinite(seconds)) return "?";
  const auto s = static_cast<int64_t>(std::llround(seconds));
  char buf[32];
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%llds", static_cast<long long>(s));
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%lldm%02llds", static_cast<long long>(s / 60), static_cast<long long>(s % 60));
  else
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", static_cast<long long>(s / 3600), static_cast<long long>(s / 60 % 60));
  return buf;
}

std::string render_bar(int64_t done, int64_t total, int width) {
  const double frac = total > 0 ? std::clamp(static_cast<double>(done) / static_cast<double>(total), 0.0, 1.0) : 0.0;
  const int filled = static_cast<int>(frac * width);
  return "[" + std::string(static_cast<size_t>(filled), '#') + std::string(static_cast<size_t>(width - filled), '.') + "]";
}

Progress::Progress(std::string label, int64_t total, int64_t first, int64_t plain_every, std::FILE* out)
    : label_(std::move(label)),
      total_(total),
      first_(first),
      plain_every_(std::max<int64_t>(1, plain_every)),
      out_(out),
      tty_(isatty(fileno(out)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::hours(1)) {}

double Progress::elapsed_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double Progress::eta_seconds(int64_t done) const {
  const double elapsed = elapsed_seconds();
  if (done <= first_ || elapsed <= 0) return -1;
  return static_cast<double>(total_ - done) * elapsed / static_cast<double>(done - first_);
}

std::string Progress::line(int64_t done, const std::string& fields) const {
  const int digits = static_cast<int>(std::to_string(total_).size());
  char counter[96];
  std::snprintf(counter, sizeof counter, "%*lld/%lld", digits, static_cast<long long>(done), static_cast<long long>(total_));
  std::string s = label_ + " " + (tty_ ? render_bar(done, total_, 24) + " " : std::string()) + counter;
  if (!fields.empty()) s += "  " + fields;
  s += "  elapsed " + format_duration(elapsed_seconds()) + "  ETA " + format_duration(eta_seconds(done));
  return s;
}

void Progress::update(int64_t done, const std::string& fields) {
  if (tty_) {
    const auto now = std::chrono::steady_clock::now();
    // Redraw at most 10 times a second, and always at the end.
    if (done < total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    std::fprintf(out_, "\r%s\033[K", line(done, fields).c_str());
    bar_open_ = true;
  } else if (done % plain_every_ == 0 || done == total_) {
    std::fprintf(out_, "%s\n", line(done, fields).c_str());
  }
  std::fflush(out_);
}

void Progress::message(const std::string& text) {
  if (bar_open_) std::fprintf(out_, "\r\033[K");
  std::fprintf(out_, "%s\n", text.c_str());
  bar_open_ = false;
  last_draw_ = start_ - std::chrono::hours(1);  // redraw the bar on the next update
  std::fflush(out_);
}

void Progress::finish() {
  if (bar_open_) std::fprintf(out_, "\n");
  bar_open_ = false;
  std::fflush(out_);
}

}  // namespace dg
