// The training/sampling configuration (YAML): parsed and validated, or a dg::Error naming the
// key. Any other exception (yaml-cpp's own) escaping is a bug: it would reach the user unnamed.
#include <string>

#include "config.hpp"
#include "tensor/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const dg::Config c = dg::parse_config(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
    c.model.validate();
    (void)dg::to_yaml(c);
  } catch (const dg::Error&) {
  }
  return 0;
}
