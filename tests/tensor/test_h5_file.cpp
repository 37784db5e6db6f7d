// H5File's writer: files that depend on their content only.
#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include "tensor/h5.hpp"

namespace {
std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_sample(const std::string& path) {
  dg::write_h5_atomically(path, [](dg::H5File& f) {
    f.set_attr("/", "format", std::string("deepgesture-checkpoint"));
    f.create_group("/model");
    f.write("/model/w", dg::Tensor::full(dg::Shape({2, 3}), 0.5f));
    f.write_i64("/windows/train", {1, 2, 3}, dg::Shape({3}));
    f.write_strings("/names", {"a", "b"});
  });
}
}  // namespace

TEST_CASE("H5File: the same content written a second apart is the same bytes (no timestamps)") {
  const std::filesystem::path dir = std::filesystem::path(DG_BINARY_DIR) / "test_tmp" / "h5_file";
  std::filesystem::create_directories(dir);
  const std::string a = (dir / "a.h5").string(), b = (dir / "b.h5").string();
  write_sample(a);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // HDF5's times have whole seconds
  write_sample(b);
  const std::string x = bytes_of(a), y = bytes_of(b);
  REQUIRE(x.size() > 1000);
  CHECK(x == y);
  dg::H5File f(a, dg::H5File::Mode::Read);
  CHECK(f.attr_string("/", "format") == "deepgesture-checkpoint");
  CHECK(f.read_i64("/windows/train") == std::vector<int64_t>{1, 2, 3});
}
