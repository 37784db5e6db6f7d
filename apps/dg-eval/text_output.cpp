#include "text_output.hpp"

#include <cstdio>

#include "tensor/atomic_file.hpp"
#include "tensor/error.hpp"

namespace dg {

void write_text_file(const std::string& path, const std::string& text) {
  write_atomically(path, [&](const std::string& tmp) {
    std::FILE* fp = std::fopen(tmp.c_str(), "w");
    DG_CHECK(fp, path, ": cannot write");
    const bool ok = std::fwrite(text.data(), 1, text.size(), fp) == text.size();
    DG_CHECK(std::fclose(fp) == 0 && ok, path, ": cannot write");
  });
}

}  // namespace dg
