#include "tensor/name_mismatch.hpp"

DG_NAMESPACE_BEGIN

std::string NameMismatches::report(const std::string& header) const {
  std::string msg = header;
  auto list = [&](const char* title, const std::vector<std::string>& v) {
    if (v.empty()) return;
    msg += std::string("\n  ") + title + " (" + std::to_string(v.size()) + "):";
    for (const auto& s : v) msg += "\n    " + s;
  };
  list("missing", missing);
  list("unexpected", unexpected);
  list("wrong shape", misshaped);
  list("wrong values", wrong_values);
  return msg;
}

DG_NAMESPACE_END
