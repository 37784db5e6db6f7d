// An HDF5 file driver for reading files we did not write ourselves: POSIX reads (as HDF5's
// default "sec2" driver) plus a check of every global heap collection and every object header
// chunk before libhdf5 decodes it.
//
// Why: libhdf5 1.10.8 decodes a global heap collection (where variable-length strings live:
// our string attributes and string datasets) without checking that each object's size moves
// the decoder forward. An object of index 0 and size 0 makes H5HG__cache_heap_deserialize loop
// forever, and an object whose size runs past the collection makes H5HG_read copy from beyond
// it. The driver sees the collection's bytes first (H5FD_MEM_GHEAP reads) and fails the read
// instead, so H5Aread / H5Dread return an error and the caller reports the file as corrupt.
// Object headers (H5FD_MEM_OHDR reads) get the same treatment: libhdf5 copies attribute data
// from past the header when an attribute message's sizes are corrupt (h5_object_header_check.hpp).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "tensor/h5_object_header_check.hpp"
#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

// A file access property list (hid_t) selecting the checking driver, read-only use. The caller
// closes it with H5Pclose.
int64_t checked_read_fapl();

// Why the driver last refused a read on this thread (a global heap collection or an object
// header it found corrupt; "" if none since the last call); cleared by the call. Error messages
// append it so the user learns what is corrupt.
std::string take_read_complaint();

// The check itself, on a global heap collection's bytes as read from the file (`size_of_lengths`
// is the superblock's, 8 in practice): "" if libhdf5 can decode it safely, else what is wrong.
// A read shorter than the collection (libhdf5's first, speculative read) is not judged.
// `object_sizes` (when not null) receives the size of each object by index, kNoHeapObject for
// an index the collection does not hold (index 0, the free space, is never an object).
constexpr uint64_t kNoHeapObject = UINT64_MAX;
std::string global_heap_problem(const uint8_t* bytes, size_t len, unsigned size_of_lengths = 8,
                                std::vector<uint64_t>* object_sizes = nullptr);

// The `count` variable-length values of a contiguous dataset stored at byte `offset` of the file
// (each: its length in elements of `base_size` bytes, then a global heap collection's address
// and an object index): "" when each refers to an object its collection holds at the value's
// size, else what is wrong. libhdf5 allocates what a value claims (up to 4 GiB) and copies the
// object's size into it without checking either; H5File::read_strings checks first.
std::string variable_length_values_problem(const std::string& filename, uint64_t offset, uint64_t count,
                                          H5FieldSizes sizes, uint64_t base_size);

DG_NAMESPACE_END
