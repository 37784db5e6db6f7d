// A guard before allocating a buffer whose size comes from an input file or the configuration:
// a corrupt header or a typo ("latent_dim: 1e9") must be a clear error naming the value, not
// std::bad_alloc (or the kernel's OOM killer) after a minute of work.
#pragma once
#include <cstdint>
#include <string>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

// Bytes this process can still allocate: the smaller of the system's available memory and
// what its cgroup allows; UINT64_MAX when neither can be read.
uint64_t available_memory_bytes();

// Fails (dg::Error naming `what` and both sizes) if `bytes` exceed available_memory_bytes().
void check_fits_in_memory(uint64_t bytes, const std::string& what);

// elements * element_bytes, or UINT64_MAX on overflow (which check_fits_in_memory refuses).
uint64_t checked_bytes(uint64_t elements, uint64_t element_bytes);

DG_NAMESPACE_END
