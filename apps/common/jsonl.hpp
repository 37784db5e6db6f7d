// A JSON-lines log: one flat JSON object per line, flushed as written, so a run can be plotted
// (or tailed) while it trains and survives a crash up to its last line.
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>

namespace dg {

// One record, keys in insertion order. Non-finite numbers are written as null.
class JsonRecord {
 public:
  JsonRecord& add(const std::string& key, double value);
  JsonRecord& add(const std::string& key, int64_t value);
  JsonRecord& add(const std::string& key, int value) { return add(key, static_cast<int64_t>(value)); }
  JsonRecord& add(const std::string& key, const std::string& value);
  std::string str() const { return "{" + body_ + "}"; }

 private:
  void key(const std::string& k);
  std::string body_;
};

std::string json_escape(const std::string& s);

class JsonlLog {
 public:
  // Starts a new log (truncating), or — when resuming at `resume_step` ≥ 0 — keeps the records
  // whose "step" is at most resume_step and appends after them, so a log continued after an
  // interruption has each step once.
  explicit JsonlLog(const std::string& path, int64_t resume_step = -1);
  ~JsonlLog();
  JsonlLog(const JsonlLog&) = delete;
  JsonlLog& operator=(const JsonlLog&) = delete;

  void write(const JsonRecord& record);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

}  // namespace dg
