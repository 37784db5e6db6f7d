// One exception type for every user-facing error: bad shapes, bad files, bad configuration.
// Messages name the thing at fault (tensor name and shapes, file and line, config key).
#pragma once
#include <sstream>
#include <stdexcept>
#include <string>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

namespace detail {
template <class... Args>
std::string concat(const Args&... args) {
  std::ostringstream os;
  (os << ... << args);
  return os.str();
}
}  // namespace detail

DG_NAMESPACE_END

// DG_CHECK(cond, "message parts", value, ...) throws dg::Error with the parts concatenated.
#define DG_CHECK(cond, ...)                                     \
  do {                                                          \
    if (!(cond)) throw ::dg::Error(::dg::detail::concat(__VA_ARGS__)); \
  } while (0)

#define DG_FAIL(...) throw ::dg::Error(::dg::detail::concat(__VA_ARGS__))
