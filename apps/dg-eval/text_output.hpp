// dg-eval's outputs: a text file (JSON) written atomically, so a failed run leaves no half file.
#pragma once
#include <string>

namespace dg {

void write_text_file(const std::string& path, const std::string& text);

}  // namespace dg
