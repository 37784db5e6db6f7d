#include "data/csv_matrix.hpp"

#include <charconv>
#include <fstream>
#include <sstream>

#include "tensor/atomic_file.hpp"
#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

CsvMatrix read_csv_matrix(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  DG_CHECK(in, "cannot open '", path, "'");
  CsvMatrix m;
  std::string line;
  int64_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    int64_t count = 0;
    const char* p = line.data();
    const char* end = p + line.size();
    while (true) {
      while (p < end && (*p == ' ' || *p == '\t')) ++p;
      const char* tok = p;
      while (p < end && *p != ',') ++p;
      const char* tok_end = p;
      while (tok_end > tok && (tok_end[-1] == ' ' || tok_end[-1] == '\t')) --tok_end;
      if (tok < tok_end && *tok == '+') ++tok;
      double v;
      const auto [ptr, ec] = std::from_chars(tok, tok_end, v);
      DG_CHECK(ec == std::errc() && ptr == tok_end && tok < tok_end, path, ":", line_no, ": value ", count + 1, " ('",
               std::string(tok, tok_end), "') is not a number");
      m.values.push_back(v);
      ++count;
      if (p >= end) break;
      ++p;  // the comma
    }
    if (m.rows == 0) m.cols = count;
    DG_CHECK(count == m.cols, path, ":", line_no, ": ", count, " values; the first row has ", m.cols);
    ++m.rows;
  }
  DG_CHECK(!in.bad(), "error reading '", path, "'");
  return m;
}

void write_csv_matrix(const std::string& path, int64_t rows, int64_t cols, const std::vector<double>& values) {
  DG_CHECK(static_cast<int64_t>(values.size()) == rows * cols, "write_csv_matrix: ", values.size(), " values for (",
           rows, ", ", cols, ")");
  std::string text;
  text.reserve(values.size() * 12);
  char buf[64];
  for (int64_t r = 0; r < rows; ++r) {
    for (int64_t c = 0; c < cols; ++c) {
      const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, values[r * cols + c]);
      text.append(buf, ptr);
      text += c + 1 < cols ? ',' : '\n';
    }
  }
  write_file_atomically(path, text);
}

DG_NAMESPACE_END
