// Shared by the fuzz targets: the input as a file (most readers take a path), removed after.
#pragma once
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

namespace dgfuzz {

// Writes the input to /tmp/dg-fuzz-<pid><ext>; the file is removed when this goes away.
class InputFile {
 public:
  InputFile(const uint8_t* data, size_t size, const std::string& ext)
      : path_("/tmp/dg-fuzz-" + std::to_string(::getpid()) + ext) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  ~InputFile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace dgfuzz
