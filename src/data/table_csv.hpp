// Comma-separated tables: the ZeroEGGS info.csv and speaker-timing files (text cells, a header
// row) and numeric matrices (fixtures, exports). Quoted cells ("a,b") are supported; CRLF too.
#pragma once
#include <string>
#include <vector>

#include "data/feature_matrix.hpp"

DG_NAMESPACE_BEGIN

struct CsvTable {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // each as long as the header
  std::vector<int> line_of_row;                // 1-based file line, for messages

  // Index of a column; a dg::Error naming the file when absent.
  int column(const std::string& name) const;
  const std::string& cell(size_t row, const std::string& name) const;
};

// Reads a table with a header row. Rows shorter than the header are padded with empty cells;
// longer rows are an error naming file and line. Blank lines are skipped.
CsvTable read_csv_table(const std::string& path);

// Splits one CSV line into cells.
std::vector<std::string> split_csv_line(const std::string& line);

// A matrix of numbers without header; every row must have the same width. (rows, cols)
FeatureMatrix read_numeric_csv(const std::string& path);

DG_NAMESPACE_END
