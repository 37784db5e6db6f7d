// One error that lists every way a set of named tensors fails to fit a model (checkpoint loads,
// PyTorch imports), so a user sees all the problems of a file at once.
#pragma once
#include <string>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

struct NameMismatches {
  std::vector<std::string> missing, unexpected, misshaped, wrong_values;
  bool empty() const { return missing.empty() && unexpected.empty() && misshaped.empty() && wrong_values.empty(); }
  // "<header>\n  missing (n):\n    name\n ..." for the non-empty lists.
  std::string report(const std::string& header) const;
};

DG_NAMESPACE_END
