#include "jsonl.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "tensor/atomic_file.hpp"
#include "tensor/error.hpp"

namespace dg {

std::string json_escape(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

void JsonRecord::key(const std::string& k) {
  if (!body_.empty()) body_ += ", ";
  body_ += json_escape(k) + ": ";
}

JsonRecord& JsonRecord::add(const std::string& k, double value) {
  key(k);
  if (!std::isfinite(value)) {
    body_ += "null";
  } else {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, value);  // shortest exact form
    body_.append(buf, r.ptr);
  }
  return *this;
}

JsonRecord& JsonRecord::add(const std::string& k, int64_t value) {
  key(k);
  body_ += std::to_string(value);
  return *this;
}

JsonRecord& JsonRecord::add(const std::string& k, const std::string& value) {
  key(k);
  body_ += json_escape(value);
  return *this;
}

namespace {
// The "step" of a record line, or −1 when it has none.
int64_t step_of_line(const std::string& line) {
  const auto at = line.find("\"step\": ");
  if (at == std::string::npos) return -1;
  int64_t step = -1;
  const char* begin = line.data() + at + 8;
  std::from_chars(begin, line.data() + line.size(), step);
  return step;
}
}  // namespace

JsonlLog::JsonlLog(const std::string& path, int64_t resume_step) : path_(path) {
  if (resume_step >= 0) {
    // Rewrite the kept records atomically, then append to them.
    std::vector<std::string> kept;
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);) {
      const int64_t step = step_of_line(line);
      if (!line.empty() && step >= 0 && step <= resume_step) kept.push_back(line);
    }
    std::string text;
    for (const auto& line : kept) text += line + '\n';
    write_file_atomically(path, text);
  }
  file_ = std::fopen(path.c_str(), resume_step >= 0 ? "a" : "w");
  DG_CHECK(file_ != nullptr, path, ": cannot open the log for writing");
}

JsonlLog::~JsonlLog() {
  if (file_) std::fclose(file_);
}

void JsonlLog::write(const JsonRecord& record) {
  const std::string line = record.str() + "\n";
  DG_CHECK(std::fwrite(line.data(), 1, line.size(), file_) == line.size(), path_, ": cannot write the log");
  std::fflush(file_);
}

}  // namespace dg
