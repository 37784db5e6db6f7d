// Case-insensitive matching of joint names and file extensions.
#pragma once
#include <cctype>
#include <string>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

inline std::string lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// "out.MP4" -> ".mp4"; "" when the file name has no dot.
inline std::string lowercase_extension(const std::string& path) {
  const size_t slash = path.find_last_of('/'), dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return lowercase(path.substr(dot));
}

DG_NAMESPACE_END
