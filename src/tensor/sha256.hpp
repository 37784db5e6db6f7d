// SHA-256 (FIPS 180-4) of a file, so users can check which model file they loaded (WavLM-Large.pt
// is 1.26 GB from a third party) and checkpoints can record it. Streams the file.
#pragma once
#include <string>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

// Lower-case hex digest, as `sha256sum` prints it; a dg::Error naming the file if unreadable.
std::string file_sha256(const std::string& path);

DG_NAMESPACE_END
