// Writing a file so that readers see either the old file or the complete new one, never a torn
// one: write to a temporary name beside the target, then rename() over it (atomic on POSIX
// within a file system). A failure removes the temporary and leaves the target untouched.
#pragma once
#include <functional>
#include <string>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

// Calls write(tmp_path), then renames tmp_path to `path`. If write throws, tmp_path is removed
// and the exception propagates.
void write_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

DG_NAMESPACE_END
