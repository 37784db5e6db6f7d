// Helpers of the malformed-input suite: scratch folders, running a program, and the one
// assertion every case makes — a clean failure: a non-zero exit that is not a signal, a
// message naming the file/key/option at fault, and no output left behind.
#pragma once
#include <catch2/catch.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "apps/run_program.hpp"
#include "tensor/error.hpp"

namespace dgtest {

namespace fs = std::filesystem;

struct Scratch {
  fs::path path;
  explicit Scratch(const std::string& name) : path(fs::path(DG_BINARY_DIR) / "test_tmp" / "robust" / name) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  std::string operator/(const std::string& f) const { return (path / f).string(); }
};

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline void write_bytes(const std::string& path, const std::vector<unsigned char>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// A copy of `good` whose first global heap object (where libhdf5 keeps variable-length
// strings) gets index `index` and size `size`; returns the copy's path.
inline std::string with_global_heap_object(const std::string& good, const std::string& out, uint16_t index,
                                           uint64_t size) {
  std::ifstream in(good, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = bytes.find("GCOL");
  REQUIRE(at != std::string::npos);
  REQUIRE(at + 32 <= bytes.size());
  for (int i = 0; i < 2; ++i) bytes[at + 16 + i] = static_cast<char>((index >> (8 * i)) & 0xff);
  for (int i = 0; i < 8; ++i) bytes[at + 24 + i] = static_cast<char>((size >> (8 * i)) & 0xff);
  write_text(out, bytes);
  return out;
}

// A copy of `good` whose root group's object header continuation message (a version 0
// superblock and version 1 object headers, as libhdf5 writes by default) claims `length`
// bytes for the continued header; returns the copy's path. REQUIREs that there is one.
inline std::string with_root_continuation_length(const std::string& good, const std::string& out, uint64_t length) {
  std::ifstream in(good, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto le = [&](size_t at, int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(static_cast<unsigned char>(bytes.at(at + i))) << (8 * i);
    return v;
  };
  REQUIRE(bytes.size() > 0x48);
  REQUIRE(bytes[8] == 0);  // superblock version 0: the root's object header address at byte 64
  const size_t header = le(0x40, 8);
  REQUIRE(bytes.at(header) == 1);  // object header version 1: 16 bytes of prefix, then messages
  const size_t end = header + 16 + le(header + 8, 4);
  for (size_t m = header + 16; m + 8 <= end; m += 8 + le(m + 2, 2)) {
    if (le(m, 2) != 0x10) continue;  // 0x10: continuation (offset, length)
    for (int i = 0; i < 8; ++i) bytes[m + 8 + 8 + i] = static_cast<char>((length >> (8 * i)) & 0xff);
    write_text(out, bytes);
    return out;
  }
  FAIL("no continuation message in the root group's object header of " << good);
  return out;
}

// Where the parts of a version 1 attribute message (as libhdf5 writes by default) start in a
// file's bytes, found by the attribute's name: the message (version, reserved, the three
// sizes), its datatype, dataspace and data (each part padded to 8 bytes).
struct AttributeBytes {
  size_t message = 0, datatype = 0, dataspace = 0, data = 0;
};

inline AttributeBytes find_attribute(const std::string& bytes, const std::string& name) {
  const auto le = [&](size_t at) {
    return static_cast<size_t>(static_cast<unsigned char>(bytes.at(at))) |
           static_cast<size_t>(static_cast<unsigned char>(bytes.at(at + 1))) << 8;
  };
  const auto pad = [](size_t n) { return (n + 7) & ~size_t{7}; };
  for (size_t at = bytes.find(name + '\0'); at != std::string::npos; at = bytes.find(name + '\0', at + 1)) {
    if (at < 8) continue;
    const size_t m = at - 8;
    if (bytes[m] != 1 || le(m + 2) != name.size() + 1) continue;
    AttributeBytes a;
    a.message = m;
    a.datatype = at + pad(le(m + 2));
    a.dataspace = a.datatype + pad(le(m + 4));
    a.data = a.dataspace + pad(le(m + 6));
    return a;
  }
  FAIL("no version 1 attribute message named " << name);
  return {};
}

// A copy of `good` with `width` bytes at `at` (little-endian `value`) replaced; returns its path.
inline std::string with_bytes(const std::string& good, const std::string& out,
                              const std::function<size_t(const std::string&)>& at, int width, uint64_t value) {
  std::ifstream in(good, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t where = at(bytes);
  REQUIRE(where + width <= bytes.size());
  for (int i = 0; i < width; ++i) bytes[where + i] = static_cast<char>((value >> (8 * i)) & 0xff);
  write_text(out, bytes);
  return out;
}

// Files in `dir` (recursively) whose names contain ".tmp." — a temporary left behind.
inline std::vector<std::string> temporaries_in(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) out.push_back(e.path().string());
  return out;
}

// Words that mean the failure was not handled: a crash, an escaped library exception, or an
// error that does not say what is wrong.
inline void check_no_raw_failure(const std::string& output) {
  for (const char* bad : {"Segmentation", "Aborted", "terminate called", "std::bad_alloc", "bad_alloc", "stoll",
                          "stoi", "stod", "core dumped", "AddressSanitizer", "runtime error:"})
    CHECK_THAT(output, !Catch::Contains(bad));
}

// A program run that must fail cleanly: exit 1 or 2 (not 126+, which the shell reports for a
// signal), output naming every needle, and `output_path` (if given) not created.
inline void expect_program_fails(const std::string& program, const std::string& args,
                                 const std::vector<std::string>& needles, const std::string& output_path = "") {
  INFO(program << " " << args);
  const ProgramResult r = run_program(program, args);
  INFO(r.output);
  CHECK(r.exit_code >= 1);
  CHECK(r.exit_code <= 2);
  for (const std::string& needle : needles) CHECK_THAT(r.output, Catch::Contains(needle));
  check_no_raw_failure(r.output);
  if (!output_path.empty()) {
    CHECK_FALSE(fs::exists(output_path));
    const fs::path parent = fs::path(output_path).parent_path();
    if (!parent.empty()) CHECK(temporaries_in(parent.string()).empty());
  }
}

inline void expect_program_fails(const std::string& program, const std::string& args, const std::string& needle,
                                 const std::string& output_path = "") {
  expect_program_fails(program, args, std::vector<std::string>{needle}, output_path);
}

// A library call that must throw dg::Error whose message contains every needle.
inline void expect_error(const std::function<void()>& call, const std::vector<std::string>& needles) {
  try {
    call();
  } catch (const dg::Error& e) {
    INFO(e.what());
    for (const auto& n : needles) CHECK_THAT(std::string(e.what()), Catch::Contains(n));
    check_no_raw_failure(e.what());
    return;
  }
  FAIL("no dg::Error (expected one naming " << (needles.empty() ? std::string() : needles[0]) << ")");
}

// The pid of a process that has exited (for temporaries "of a dead process").
inline pid_t dead_pid() {
  const pid_t p = fork();
  if (p == 0) _exit(0);
  int status = 0;
  waitpid(p, &status, 0);
  return p;
}

}  // namespace dgtest
