// The checking HDF5 driver's judgement of object header chunks and global heap collections,
// on messages built byte by byte after the file format specification (version 1 layouts, as
// libhdf5 writes by default). tests/robust runs the same checks on files libhdf5 wrote.
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "tensor/h5_checked_reader.hpp"
#include "tensor/h5_object_header_check.hpp"

using namespace dg;
using Bytes = std::vector<uint8_t>;

namespace {

void put(Bytes& b, uint64_t v, int width) {
  for (int i = 0; i < width; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

void pad8(Bytes& b) {
  while (b.size() % 8) b.push_back(0);
}

// Datatypes: a little-endian signed 64-bit integer; a variable-length string of 1-byte chars.
Bytes int64_type() { return {0x10, 0x08, 0, 0, 8, 0, 0, 0, 0, 0, 64, 0}; }
Bytes vlen_string_type(uint32_t stated = 16) {
  Bytes t = {0x19, 0x01, 0x01, 0x00};
  put(t, stated, 4);
  const Bytes base = {0x10, 0, 0, 0, 1, 0, 0, 0, 0, 0, 8, 0};  // the base type: 1-byte integers
  t.insert(t.end(), base.begin(), base.end());
  return t;
}

// Version 1 dataspaces: a scalar, or `dims`.
Bytes dataspace(const std::vector<uint64_t>& dims) {
  Bytes s = {1, static_cast<uint8_t>(dims.size()), 0, 0, 0, 0, 0, 0};
  for (uint64_t d : dims) put(s, d, 8);
  return s;
}

// A version 1 attribute message: header, then name, datatype and dataspace each padded to 8.
Bytes attribute(const std::string& name, const Bytes& type, const Bytes& space, const Bytes& data) {
  Bytes m = {1, 0};
  put(m, name.size() + 1, 2);
  put(m, type.size(), 2);
  put(m, space.size(), 2);
  m.insert(m.end(), name.begin(), name.end());
  m.push_back(0);
  pad8(m);
  m.insert(m.end(), type.begin(), type.end());
  pad8(m);
  m.insert(m.end(), space.begin(), space.end());
  pad8(m);
  m.insert(m.end(), data.begin(), data.end());
  return m;
}

Bytes vlen_value(uint32_t length, uint64_t collection, uint32_t index) {
  Bytes v;
  put(v, length, 4);
  put(v, collection, 8);
  put(v, index, 4);
  return v;
}

// A version 1 object header: prefix (16 bytes), then messages (type, size, flags, 3 reserved).
Bytes header(const std::vector<std::pair<unsigned, Bytes>>& messages) {
  Bytes body;
  for (const auto& [type, data] : messages) {
    put(body, type, 2);
    put(body, data.size() + (8 - data.size() % 8) % 8, 2);
    put(body, 0, 4);
    body.insert(body.end(), data.begin(), data.end());
    pad8(body);
  }
  Bytes h = {1, 0};
  put(h, messages.size(), 2);
  put(h, 1, 4);
  put(h, body.size(), 4);
  put(h, 0, 4);
  h.insert(h.end(), body.begin(), body.end());
  return h;
}

std::string attribute_problem(const Bytes& m, std::vector<HeapReference>* refs = nullptr) {
  return attribute_message_problem(m.data(), m.size(), H5FieldSizes{}, refs);
}

}  // namespace

TEST_CASE("h5 object header check: a well-formed attribute passes, each corrupt size is named") {
  Bytes seven;
  put(seven, 7, 8);
  CHECK(attribute_problem(attribute("version", int64_type(), dataspace({}), seven)) == "");
  CHECK(attribute_problem(attribute("window", int64_type(), dataspace({2}), Bytes(16, 0))) == "");
  // Four int64 values where the message holds one.
  CHECK_THAT(attribute_problem(attribute("window", int64_type(), dataspace({4}), seven)),
             Catch::Contains("attribute 'window'") && Catch::Contains("4 elements of 8 bytes need 32 bytes") &&
                 Catch::Contains("holds 8"));
  // An element count that overflows 64 bits, and a rank above HDF5's limit.
  CHECK_THAT(attribute_problem(attribute("w", int64_type(), dataspace({1ull << 40, 1ull << 40}), seven)),
             Catch::Contains("overflows"));
  CHECK_THAT(attribute_problem(attribute("w", int64_type(), dataspace(std::vector<uint64_t>(33, 1)), seven)),
             Catch::Contains("rank 33"));
  // A float datatype cut to 12 bytes (its class needs 20).
  Bytes f32 = {0x11, 0x20, 0x1f, 0, 4, 0, 0, 0};
  put(f32, 0, 4);
  CHECK_THAT(attribute_problem(attribute("x", f32, dataspace({}), Bytes(4, 0))),
             Catch::Contains("takes 12 bytes, fewer than the 20"));

  Bytes m = attribute("version", int64_type(), dataspace({}), seven);
  Bytes long_name = m;
  long_name[2] = 200;  // the name's size
  CHECK_THAT(attribute_problem(long_name), Catch::Contains("name of 200 bytes, past its end"));
  Bytes no_nul = m;
  no_nul[8 + 7] = 'x';  // "version\0" -> "versionx"
  CHECK_THAT(attribute_problem(no_nul), Catch::Contains("without its terminating NUL"));
  Bytes long_type = m;
  long_type[4] = 250;  // the datatype's size
  CHECK_THAT(attribute_problem(long_type), Catch::Contains("datatype of 250 bytes runs past the message"));
  // Shared datatypes live elsewhere (version 2 attribute, flags bit 0).
  Bytes shared = m;
  shared[0] = 2;
  shared[1] = 1;
  CHECK_THAT(attribute_problem(shared), Catch::Contains("shared message"));
}

TEST_CASE("h5 object header check: variable-length values, their stated size and heap references") {
  std::vector<HeapReference> refs;
  CHECK(attribute_problem(attribute("format", vlen_string_type(), dataspace({}), vlen_value(19, 2048, 1)), &refs) == "");
  REQUIRE(refs.size() == 1);
  CHECK(refs[0].collection == 2048);
  CHECK(refs[0].index == 1);
  CHECK(refs[0].bytes == 19);
  CHECK(refs[0].owner == "attribute 'format'");
  // An empty value (address 0) refers to nothing.
  refs.clear();
  CHECK(attribute_problem(attribute("format", vlen_string_type(), dataspace({}), vlen_value(0, 0, 0)), &refs) == "");
  CHECK(refs.empty());
  CHECK_THAT(attribute_problem(attribute("format", vlen_string_type(13), dataspace({}), vlen_value(19, 2048, 1))),
             Catch::Contains("states elements of 13 bytes; they take 16"));
  CHECK_THAT(attribute_problem(attribute("format", vlen_string_type(), dataspace({}), vlen_value(19, 2048, 0))),
             Catch::Contains("refers to object 0") && Catch::Contains("free space"));
}

TEST_CASE("h5 object header check: a chunk's messages, continuations and a speculative first read") {
  const H5FieldSizes sizes;
  Bytes seven;
  put(seven, 7, 8);
  Bytes continuation;
  put(continuation, 4096, 8);
  put(continuation, 224, 8);
  const Bytes good = header({{0x0C, attribute("version", int64_type(), dataspace({}), seven)}, {0x10, continuation}});
  HeaderChunkVerdict v = check_object_header_chunk(good.data(), good.size(), HeaderChunkKind::Start, false, sizes);
  CHECK(v.problem == "");
  CHECK(v.needed == 0);
  REQUIRE(v.continuations.size() == 1);
  CHECK(v.continuations[0].address == 4096);
  CHECK(v.continuations[0].length == 224);
  CHECK(v.continuations[0].kind == HeaderChunkKind::ContinuationV1);

  // libhdf5's first read of 40 bytes: not judged, the whole chunk's length asked for.
  v = check_object_header_chunk(good.data(), 40, HeaderChunkKind::Start, false, sizes);
  CHECK(v.problem == "");
  CHECK(v.needed == good.size());

  // A message claiming more bytes than the chunk holds; a corrupt attribute inside a chunk.
  Bytes past = good;
  past[16 + 2] = 0xF0;  // the first message's size
  v = check_object_header_chunk(past.data(), past.size(), HeaderChunkKind::Start, false, sizes);
  CHECK_THAT(v.problem, Catch::Contains("message at byte 16") && Catch::Contains("past the chunk's end"));
  const Bytes bad = header({{0x0C, attribute("window", int64_type(), dataspace({4}), seven)}});
  v = check_object_header_chunk(bad.data(), bad.size(), HeaderChunkKind::Start, false, sizes);
  CHECK_THAT(v.problem, Catch::Contains("attribute 'window'"));
  // A continuation chunk is a bare run of messages.
  const Bytes chunk(good.begin() + 16, good.end());
  v = check_object_header_chunk(chunk.data(), chunk.size(), HeaderChunkKind::ContinuationV1, false, sizes);
  CHECK(v.problem == "");
  CHECK(v.continuations.size() == 1);
  // What is not a version 1 or 2 header is left to libhdf5, which refuses it.
  const Bytes other = {7, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  CHECK(check_object_header_chunk(other.data(), other.size(), HeaderChunkKind::Start, false, sizes).problem == "");
}

TEST_CASE("h5 global heap check: object sizes by index for the attributes' references") {
  // "GCOL", version 1, size; object 1 (5 bytes "hello", padded to 8); the free space.
  Bytes c = {'G', 'C', 'O', 'L', 1, 0, 0, 0};
  put(c, 4096, 8);
  put(c, 1, 2);
  put(c, 1, 2);
  put(c, 0, 4);
  put(c, 5, 8);
  for (char ch : std::string("hello")) c.push_back(static_cast<uint8_t>(ch));
  pad8(c);
  const uint64_t free_size = 4096 - c.size();
  put(c, 0, 8);
  put(c, free_size, 8);
  c.resize(4096, 0);
  std::vector<uint64_t> sizes;
  CHECK(global_heap_problem(c.data(), c.size(), 8, &sizes) == "");
  REQUIRE(sizes.size() == 2);
  CHECK(sizes[0] == kNoHeapObject);
  CHECK(sizes[1] == 5);
}
