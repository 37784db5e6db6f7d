// A check of HDF5 object header chunks before libhdf5 decodes them, for the checking file
// driver (h5_checked_reader.hpp).
//
// Why: libhdf5 1.10.8 decodes an attribute message trusting the sizes inside it. A name,
// datatype or dataspace size running past the message, or a dataspace whose element count
// times the element size exceeds the bytes the message holds, makes it copy from beyond the
// object header's buffer (H5O__attr_decode's memcpy, reached from H5Aexists, H5Aopen and
// H5Aiterate), and a name without its terminating NUL makes it strdup past it. Version 1
// object headers (what libhdf5 writes by default, and what our files hold) carry no checksum,
// so one flipped byte gets there. The check walks the chunk's messages, refuses those libhdf5
// would read past, and reports the continuation chunks the header points to, which the driver
// checks when libhdf5 reads them.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

// An n-byte little-endian unsigned field of the file format (n <= 8).
inline uint64_t le_field(const uint8_t* p, unsigned n) {
  uint64_t v = 0;
  for (unsigned i = 0; i < n; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}

// The superblock's field widths: "size of offsets" (addresses) and "size of lengths".
struct H5FieldSizes {
  unsigned offsets = 8;
  unsigned lengths = 8;
};

// Which part of an object header a read holds: the header's start (prefix and first chunk),
// or a continuation chunk of a version 1 or version 2 header.
enum class HeaderChunkKind { Start, ContinuationV1, ContinuationV2 };

struct HeaderChunkRef {
  uint64_t address = 0;
  uint64_t length = 0;
  HeaderChunkKind kind = HeaderChunkKind::ContinuationV1;
  bool creation_order = false;  // version 2: whether its messages carry a creation order
};

// A variable-length value an attribute holds: `bytes` in object `index` of the global heap
// collection at `collection`. libhdf5 allocates `bytes` for it and copies the object's size into
// them (H5HG_read), without checking that the collection has that object or that its size is
// `bytes`; the driver checks both once it has seen the collection.
struct HeapReference {
  uint64_t collection = 0;
  uint64_t index = 0;
  uint64_t bytes = 0;
  std::string owner;  // whose value it is, for the error: "attribute 'format'"
};

struct HeaderChunkVerdict {
  std::string problem;                        // "" when libhdf5 may decode the chunk
  uint64_t needed = 0;                        // > len: the read was libhdf5's speculative first part
  std::vector<HeaderChunkRef> continuations;  // the chunks its continuation messages point to
  std::vector<HeapReference> heap_references;  // what its attributes' variable-length values refer to
};

// Checks one object header chunk as read from the file. A chunk that is not an object header
// libhdf5 can decode (an unknown version, a missing signature) is not judged: libhdf5 refuses
// it itself. When `len` is shorter than the chunk the header declares, only `needed` is set.
// `creation_order` is that of the header a version 2 continuation chunk belongs to (a start
// chunk says it itself).
HeaderChunkVerdict check_object_header_chunk(const uint8_t* p, size_t len, HeaderChunkKind kind, bool creation_order,
                                             H5FieldSizes sizes);

// The checks of single messages, exposed for the tests. Each returns "" or what is wrong.
// `elements` (when not null) receives the dataspace's element count, or UINT64_MAX when the
// message is of a version libhdf5 refuses.
std::string dataspace_message_problem(const uint8_t* p, size_t len, H5FieldSizes sizes, uint64_t* elements);
// `references` (when not null) receives the global heap objects a variable-length attribute's
// values refer to.
std::string attribute_message_problem(const uint8_t* p, size_t len, H5FieldSizes sizes,
                                      std::vector<HeapReference>* references = nullptr);

// One stored variable-length value (its length in elements of `base_size` bytes, a global heap
// collection's address, an object index) as the reference libhdf5 will follow: "" and *out
// (collection 0: the empty value, which refers to nothing), or what is wrong with it.
std::string read_heap_reference(const uint8_t* value, H5FieldSizes sizes, uint64_t base_size, std::string owner,
                                HeapReference* out);

DG_NAMESPACE_END
