#include "data/table_csv.hpp"

#include <charconv>
#include <fstream>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {
void strip_cr(std::string& line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
}
bool blank(const std::string& line) { return line.find_first_not_of(" \t") == std::string::npos; }
}  // namespace

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cells.back() += '"', ++i;
      else if (c == '"') quoted = false;
      else cells.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  return cells;
}

int CsvTable::column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  DG_FAIL("'", path, "': no column '", name, "'");
}

const std::string& CsvTable::cell(size_t row, const std::string& name) const { return rows.at(row)[column(name)]; }

CsvTable read_csv_table(const std::string& path) {
  std::ifstream in(path);
  DG_CHECK(in, "cannot open '", path, "'");
  CsvTable t;
  t.path = path;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    strip_cr(line);
    if (line_no == 1 && line.size() >= 3 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);  // BOM
    if (blank(line)) continue;
    std::vector<std::string> cells = split_csv_line(line);
    if (t.header.empty()) {
      t.header = std::move(cells);
      continue;
    }
    DG_CHECK(cells.size() <= t.header.size(), path, ":", line_no, ": ", cells.size(), " cells, the header has ",
             t.header.size());
    cells.resize(t.header.size());
    t.rows.push_back(std::move(cells));
    t.line_of_row.push_back(line_no);
  }
  DG_CHECK(!t.header.empty(), "'", path, "' is empty");
  return t;
}

FeatureMatrix read_numeric_csv(const std::string& path) {
  std::ifstream in(path);
  DG_CHECK(in, "cannot open '", path, "'");
  std::vector<double> values;
  int64_t cols = -1, rows = 0;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    strip_cr(line);
    if (blank(line)) continue;
    int64_t n = 0;
    const char* p = line.data();
    const char* end = p + line.size();
    while (p < end) {
      while (p < end && (*p == ' ' || *p == '\t')) ++p;
      double v = 0;
      auto [next, ec] = std::from_chars(p, end, v);
      DG_CHECK(ec == std::errc(), path, ":", line_no, ": not a number near '", std::string(p, std::min<size_t>(20, end - p)), "'");
      values.push_back(v);
      ++n;
      p = next;
      while (p < end && (*p == ' ' || *p == '\t')) ++p;
      if (p < end) {
        DG_CHECK(*p == ',', path, ":", line_no, ": expected ',' near '", std::string(p, std::min<size_t>(20, end - p)), "'");
        ++p;
      }
    }
    DG_CHECK(cols < 0 || n == cols, path, ":", line_no, ": ", n, " values, earlier rows have ", cols);
    cols = n;
    ++rows;
  }
  DG_CHECK(rows > 0, "'", path, "' has no rows");
  FeatureMatrix m(rows, cols);
  std::copy(values.begin(), values.end(), m.data());
  return m;
}

DG_NAMESPACE_END
