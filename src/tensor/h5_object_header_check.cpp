#include "tensor/h5_object_header_check.hpp"

#include <algorithm>
#include <cstring>

DG_NAMESPACE_BEGIN

// Layouts are the HDF5 file format specification's ("Data Object Headers", "Header Message
// Types"); where it leaves room, the rules follow libhdf5 1.10.8's decoders.
namespace {

constexpr uint64_t kUnknown = UINT64_MAX;
constexpr unsigned kMaxRank = 32;  // H5S_MAX_RANK
constexpr unsigned kMessageDataspace = 0x0001, kMessageAttribute = 0x000C, kMessageContinuation = 0x0010;
constexpr unsigned kMessageFlagShared = 0x02;

uint64_t le(const uint8_t* p, unsigned n) { return le_field(p, n); }

uint64_t align8(uint64_t n) { return (n + 7) & ~uint64_t{7}; }

// a * b, or kUnknown when it overflows (no message holds that much).
uint64_t times(uint64_t a, uint64_t b) { return (a != 0 && b > kUnknown / a) ? kUnknown : a * b; }

constexpr unsigned kClassVariableLength = 9;

// Whether a datatype message holds the properties its class needs, and the size one element
// takes on disk. Compound, enumeration, array and opaque types have a layout of their own,
// which is not walked here.
std::string datatype_problem(const uint8_t* p, size_t len, H5FieldSizes sizes, int depth, uint64_t* element_size) {
  if (len < 8) return "its datatype takes " + std::to_string(len) + " bytes, fewer than a datatype's 8-byte header";
  const unsigned type_class = p[0] & 0x0F;
  uint64_t properties;
  switch (type_class) {
    case 0: properties = 4; break;   // fixed-point: bit offset, precision
    case 1: properties = 12; break;  // floating-point: offsets, sizes, exponent bias
    case 2: properties = 2; break;   // time: precision
    case 3: properties = 0; break;   // string
    case 4: properties = 4; break;   // bitfield
    case 7: properties = 0; break;   // reference
    case kClassVariableLength: {  // the base type follows
      if (depth >= 8) return "its datatype nests variable-length types more than 8 deep";
      uint64_t base_size = 0;
      const std::string base = datatype_problem(p + 8, len - 8, sizes, depth + 1, &base_size);
      if (!base.empty()) return base;
      // On disk an element is a length and a global heap ID (address, index). libhdf5 sizes the
      // attribute's buffer by the message's size field but copies the on-disk size into it.
      const uint64_t stated = le(p + 4, 4), on_disk = 4 + sizes.offsets + 4;
      if (stated != on_disk)
        return "its variable-length datatype states elements of " + std::to_string(stated) + " bytes; they take " +
               std::to_string(on_disk);
      *element_size = on_disk;
      return "";
    }
    default: properties = 0; break;  // walked by libhdf5 alone (see above)
  }
  if (8 + properties > len)
    return "its datatype of class " + std::to_string(type_class) + " takes " + std::to_string(len) +
           " bytes, fewer than the " + std::to_string(8 + properties) + " that class needs";
  *element_size = le(p + 4, 4);
  return "";
}

HeaderChunkVerdict refused(std::string why) {
  HeaderChunkVerdict v;
  v.problem = std::move(why);
  return v;
}

}  // namespace

std::string dataspace_message_problem(const uint8_t* p, size_t len, H5FieldSizes sizes, uint64_t* elements) {
  if (elements) *elements = kUnknown;
  if (len < 4) return "its dataspace takes " + std::to_string(len) + " bytes, fewer than a dataspace's header";
  const unsigned version = p[0], rank = p[1], flags = p[2];
  if (version != 1 && version != 2) return "";  // libhdf5 refuses other versions
  if (rank > kMaxRank) return "its dataspace has rank " + std::to_string(rank) + ", above HDF5's 32";
  const uint64_t header = version == 1 ? 8 : 4;
  const uint64_t dims_bytes = uint64_t{rank} * sizes.lengths * ((flags & 0x01) ? 2 : 1);  // sizes, then maxima
  if (header + dims_bytes > len)
    return "its dataspace of rank " + std::to_string(rank) + " needs " + std::to_string(header + dims_bytes) +
           " bytes and has " + std::to_string(len);
  uint64_t n = 1;
  for (unsigned d = 0; d < rank; ++d) {
    n = times(n, le(p + header + uint64_t{d} * sizes.lengths, sizes.lengths));
    if (n == kUnknown) return "its dataspace's element count overflows 64 bits";
  }
  if (version == 2 && p[3] == 2) n = 0;  // the null dataspace: no elements
  if (elements) *elements = n;
  return "";
}

std::string attribute_message_problem(const uint8_t* p, size_t len, H5FieldSizes sizes,
                                      std::vector<HeapReference>* references) {
  if (len < 1) return "an attribute message is empty";
  const unsigned version = p[0];
  if (version < 1 || version > 3) return "";  // libhdf5 refuses other versions
  const uint64_t header = version == 3 ? 9 : 8;  // version 3 adds the name's character set
  if (header > len) return "an attribute message of " + std::to_string(len) + " bytes is shorter than its header";
  if (version >= 2 && (p[1] & 0x03) != 0)
    return "an attribute's datatype or dataspace is a shared message, which this reader does not accept";
  const uint64_t name_len = le(p + 2, 2), type_len = le(p + 4, 2), space_len = le(p + 6, 2);
  // Version 1 pads each of the three parts to 8 bytes.
  const auto padded = [&](uint64_t n) { return version == 1 ? align8(n) : n; };
  const std::string whose = "an attribute message of " + std::to_string(len) + " bytes";
  uint64_t at = header;
  if (name_len == 0 || at + padded(name_len) > len)
    return whose + " has a name of " + std::to_string(name_len) + " bytes, past its end";
  if (!std::memchr(p + at, 0, name_len)) return whose + " has a name without its terminating NUL";
  const std::string name(reinterpret_cast<const char*>(p + at));
  at += padded(name_len);
  if (at + padded(type_len) > len)
    return "attribute '" + name + "': its datatype of " + std::to_string(type_len) + " bytes runs past the message";
  uint64_t element_size = 0;
  std::string problem = datatype_problem(p + at, type_len, sizes, 0, &element_size);
  if (!problem.empty()) return "attribute '" + name + "': " + problem;
  const bool variable_length = (p[at] & 0x0F) == kClassVariableLength;
  const uint64_t base_size = variable_length ? le(p + at + 8 + 4, 4) : 0;  // validated by datatype_problem
  at += padded(type_len);
  if (at + padded(space_len) > len)
    return "attribute '" + name + "': its dataspace of " + std::to_string(space_len) + " bytes runs past the message";
  uint64_t elements = 0;
  problem = dataspace_message_problem(p + at, space_len, sizes, &elements);
  if (!problem.empty()) return "attribute '" + name + "': " + problem;
  at += padded(space_len);
  if (elements == kUnknown) return "";  // a dataspace version libhdf5 refuses
  const uint64_t data = times(elements, element_size);
  if (data > len - at)
    return "attribute '" + name + "': " + (data == kUnknown ? std::string("its element count overflows") :
           std::to_string(elements) + " elements of " + std::to_string(element_size) + " bytes need " +
           std::to_string(data) + " bytes, the message holds " + std::to_string(len - at));
  if (!variable_length) return "";
  // Each value: its length in base elements, then the global heap collection's address and the
  // object's index. Address 0 is the empty value.
  for (uint64_t i = 0; i < elements; ++i) {
    HeapReference r;
    problem = read_heap_reference(p + at + i * element_size, sizes, base_size, "attribute '" + name + "'", &r);
    if (!problem.empty()) return problem;
    if (references && r.collection != 0) references->push_back(std::move(r));
  }
  return "";
}

std::string read_heap_reference(const uint8_t* value, H5FieldSizes sizes, uint64_t base_size, std::string owner,
                                HeapReference* out) {
  out->collection = le(value + 4, sizes.offsets);
  out->index = le(value + 4 + sizes.offsets, 4);
  out->bytes = times(le(value, 4), base_size);
  out->owner = std::move(owner);
  if (out->collection != 0 && out->index == 0)
    return out->owner + " refers to object 0 of a global heap collection, its free space";
  return "";
}

HeaderChunkVerdict check_object_header_chunk(const uint8_t* p, size_t len, HeaderChunkKind kind, bool creation_order,
                                             H5FieldSizes sizes) {
  HeaderChunkVerdict v;
  bool v2 = kind == HeaderChunkKind::ContinuationV2;
  uint64_t begin = 0, end = len;  // the messages' bytes
  if (kind == HeaderChunkKind::Start) {
    if (len >= 4 && std::memcmp(p, "OHDR", 4) == 0) {
      v2 = true;
      if (len < 6) return v;
      const unsigned flags = p[5];
      uint64_t at = 6 + ((flags & 0x20) ? 16 : 0) + ((flags & 0x10) ? 4 : 0);  // times; attribute phase change
      const unsigned width = 1u << (flags & 0x03);
      if (at + width > len) {
        v.needed = at + width;
        return v;
      }
      const uint64_t chunk = le(p + at, width);
      at += width;
      if (chunk > kUnknown - at - 4) return refused("its first chunk claims " + std::to_string(chunk) + " bytes");
      begin = at;
      end = at + chunk;  // the checksum follows
      if (end + 4 > len) {
        v.needed = end + 4;
        return v;
      }
    } else if (len >= 1 && p[0] == 1) {
      if (len < 16) {
        v.needed = 16;
        return v;
      }
      begin = 16;  // version, reserved, message count, reference count, chunk size, padding
      end = begin + le(p + 8, 4);
      if (end > len) {
        v.needed = end;
        return v;
      }
    } else {
      return v;  // not an object header libhdf5 decodes
    }
  } else if (v2) {
    if (len < 8 || std::memcmp(p, "OCHK", 4) != 0) return v;  // libhdf5 refuses it
    begin = 4;
    end = len - 4;
  }
  // Version 2 message headers carry a creation order when the header's flags say so.
  if (kind == HeaderChunkKind::Start && v2) creation_order = (p[5] & 0x04) != 0;
  const uint64_t message_header = v2 ? (creation_order ? 6 : 4) : 8;
  uint64_t at = begin;
  while (end - at >= message_header) {
    const unsigned type = v2 ? p[at] : static_cast<unsigned>(le(p + at, 2));
    const uint64_t size = le(p + at + (v2 ? 1 : 2), 2);
    const unsigned flags = p[at + (v2 ? 3 : 4)];
    const uint64_t data = at + message_header;
    const std::string where = "the message at byte " + std::to_string(at) + " of the chunk";
    if (size > end - data)
      return refused(where + " claims " + std::to_string(size) + " bytes, past the chunk's end");
    std::string problem;
    if (type == kMessageAttribute && !(flags & kMessageFlagShared)) {
      problem = attribute_message_problem(p + data, size, sizes, &v.heap_references);
    } else if (type == kMessageDataspace && !(flags & kMessageFlagShared)) {
      problem = dataspace_message_problem(p + data, size, sizes, nullptr);
    } else if (type == kMessageContinuation) {
      if (size < uint64_t{sizes.offsets} + sizes.lengths)
        problem = "a continuation message of " + std::to_string(size) + " bytes";
      else
        v.continuations.push_back({le(p + data, sizes.offsets), le(p + data + sizes.offsets, sizes.lengths),
                                   v2 ? HeaderChunkKind::ContinuationV2 : HeaderChunkKind::ContinuationV1,
                                   creation_order});
    }
    if (!problem.empty()) return refused(where + ": " + problem);
    at = data + size;
  }
  return v;
}

DG_NAMESPACE_END
