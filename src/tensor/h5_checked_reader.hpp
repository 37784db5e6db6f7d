// An HDF5 file driver for reading files we did not write ourselves: POSIX reads (as HDF5's
// default "sec2" driver) plus a check of every global heap collection before libhdf5 decodes it.
//
// Why: libhdf5 1.10.8 decodes a global heap collection (where variable-length strings live:
// our string attributes and string datasets) without checking that each object's size moves
// the decoder forward. An object of index 0 and size 0 makes H5HG__cache_heap_deserialize loop
// forever, and an object whose size runs past the collection makes H5HG_read copy from beyond
// it. The driver sees the collection's bytes first (H5FD_MEM_GHEAP reads) and fails the read
// instead, so H5Aread / H5Dread return an error and the caller reports the file as corrupt.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

// A file access property list (hid_t) selecting the checking driver, read-only use. The caller
// closes it with H5Pclose.
int64_t checked_read_fapl();

// Why the last global heap collection this thread read was refused ("" if none since the last
// call); cleared by the call. Error messages append it so the user learns what is corrupt.
std::string take_heap_complaint();

// The check itself, on a global heap collection's bytes as read from the file (`size_of_lengths`
// is the superblock's, 8 in practice): "" if libhdf5 can decode it safely, else what is wrong.
// A read shorter than the collection (libhdf5's first, speculative read) is not judged.
std::string global_heap_problem(const uint8_t* bytes, size_t len, unsigned size_of_lengths = 8);

DG_NAMESPACE_END
