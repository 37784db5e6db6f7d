// Numeric matrices as comma-separated text: one row per line, no header. Used for feature dumps,
// normalisation statistics and the conformance fixtures.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

struct CsvMatrix {
  int64_t rows = 0, cols = 0;
  std::vector<double> values;  // (rows, cols), row-major
  double at(int64_t r, int64_t c) const { return values[r * cols + c]; }
};

// Every row must have the same number of values; blank lines are skipped; "nan"/"inf" are read
// as such (a matrix may legitimately hold them). Errors name the file and line.
CsvMatrix read_csv_matrix(const std::string& path);
// Shortest round-trip formatting of every double; written atomically.
void write_csv_matrix(const std::string& path, int64_t rows, int64_t cols, const std::vector<double>& values);

DG_NAMESPACE_END
