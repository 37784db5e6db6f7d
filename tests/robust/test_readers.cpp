// Every reader given malformed input: a dg::Error naming the file (and the line, dataset or
// key), never a crash, std::bad_alloc or a bare library message.
#include <cmath>
#include <cstring>

#include <hdf5.h>

#include "config.hpp"
#include "data/audio_io.hpp"
#include "data/bvh.hpp"
#include "data/csv_matrix.hpp"
#include "data/dataset_file.hpp"
#include "data/precomputed_features.hpp"
#include "data/word_timings.hpp"
#include "nn/checkpoint.hpp"
#include "apps/tiny_dataset.hpp"
#include "common/test_configs.hpp"
#include "robust_util.hpp"
#include "tensor/h5.hpp"
#include "tensor/npy.hpp"

using namespace dgtest;

namespace {

// A .npy file with the given header dict text (version 1, or 2 with a 4-byte length).
void write_npy_raw(const std::string& path, const std::string& dict, size_t data_bytes, int version = 1,
                   uint32_t claimed_len = 0) {
  std::string header = dict;
  header.push_back('\n');
  std::string out = std::string("\x93NUMPY", 6) + static_cast<char>(version) + '\0';
  const uint32_t len = claimed_len ? claimed_len : static_cast<uint32_t>(header.size());
  out.push_back(static_cast<char>(len & 0xff));
  out.push_back(static_cast<char>((len >> 8) & 0xff));
  if (version >= 2) {
    out.push_back(static_cast<char>((len >> 16) & 0xff));
    out.push_back(static_cast<char>((len >> 24) & 0xff));
  }
  out += header;
  out.append(data_bytes, '\0');
  write_text(path, out);
}

std::string npy_dict(const std::string& shape) {
  return "{'descr': '<f4', 'fortran_order': False, 'shape': (" + shape + "), }";
}

const char* kBvhHead = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n";

std::string bvh_with(const std::string& frames_and_time, const std::string& motion) {
  return std::string(kBvhHead) + "  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\n" + frames_and_time + "\n" + motion;
}

}  // namespace

TEST_CASE("npy: malformed headers and shapes are errors naming the file", "[robust][npy]") {
  const Scratch d("npy");
  const std::string p = d / "bad.npy";
  write_npy_raw(p, npy_dict("-41, 1141"), 41 * 1141 * 4);
  expect_error([&] { dg::read_npy(p); }, {p, "-41"});
  write_npy_raw(p, npy_dict("100000000000000000000000, 3"), 16);  // 1e23 rows
  expect_error([&] { dg::read_npy(p); }, {p, "too large"});
  write_npy_raw(p, npy_dict("1000000000000, 1141"), 64);  // 1e12 rows, 64 bytes of data
  expect_error([&] { dg::read_npy(p); }, {p, "truncated"});
  write_npy_raw(p, npy_dict("4294967296, 4294967296, 4294967296"), 64);  // the product overflows 64 bits
  expect_error([&] { dg::read_npy(p); }, {p, "too large"});
  // An empty array whose other entries overflow an element count (found by fuzz_npy: the shape's
  // numel() overflowed, undefined behaviour).
  write_npy_raw(p, npy_dict("11616000014734896, 9563, 0"), 0);
  expect_error([&] { dg::read_npy(p); }, {p, "too large"});
  write_npy_raw(p, npy_dict("3, 4"), 16, 2, 0xFFFFFFFFu);  // v2 header length 0xFFFFFFFF
  expect_error([&] { dg::read_npy(p); }, {p, "header"});
  write_npy_raw(p, npy_dict("3, x"), 48);
  expect_error([&] { dg::read_npy(p); }, {p, "'x'"});
  write_npy_raw(p, npy_dict("3,, 4"), 48);
  expect_error([&] { dg::read_npy(p); }, {p, "bad shape"});
  write_npy_raw(p, "{'descr': '<i8', 'fortran_order': False, 'shape': (3,), }", 24);
  expect_error([&] { dg::read_npy(p); }, {p, "<i8"});
  write_npy_raw(p, "{'descr': '<f4', 'shape': (3,), }", 12);
  expect_error([&] { dg::read_npy(p); }, {p, "fortran_order"});
  write_npy_raw(p, npy_dict("3, 4"), 47);  // one byte short
  expect_error([&] { dg::read_npy(p); }, {p, "truncated"});
  write_text(p, std::string("\x93NUMPY\x01\x00\xff", 9));  // ends inside the length
  expect_error([&] { dg::read_npy(p); }, {p});
  write_text(p, "not numpy");
  expect_error([&] { dg::read_npy(p); }, {p, "not a .npy"});
  // Still fine: (5,) and a scalar ().
  write_npy_raw(p, npy_dict("5,"), 20);
  CHECK(dg::read_npy(p).shape == dg::Shape{5});
  write_npy_raw(p, npy_dict(""), 4);
  CHECK(dg::read_npy(p).values.size() == 1);
}

TEST_CASE("BVH: a hierarchy nested 100,000 joints deep is an error, not a stack overflow", "[robust][bvh]") {
  std::string s = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n";
  const int depth = 100000;
  for (int i = 1; i < depth; ++i) s += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 0\n";
  for (int i = 0; i < depth; ++i) s += "}\n";
  s += "MOTION\nFrames: 1\nFrame Time: 0.05\n0 0 0\n";
  expect_error([&] { dg::parse_bvh(s, "deep.bvh"); }, {"deep.bvh:", "nested", "levels deep"});
}

TEST_CASE("BVH: many joints side by side parse quickly (no quadratic name check)", "[robust][bvh]") {
  std::string s = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  for (int i = 0; i < 20000; ++i) s += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 0\n}\n";
  s += "}\nMOTION\nFrames: 1\nFrame Time: 0.05\n\n";
  s += "0.5\n";  // no channels, so one value is one too many
  expect_error([&] { dg::parse_bvh(s, "wide.bvh"); }, {"wide.bvh:", "values"});
}

TEST_CASE("BVH: absurd frame times and frame counts are errors naming the file and line", "[robust][bvh]") {
  const std::string row = "0 0 0 0 0 0\n";
  expect_error([&] { dg::parse_bvh(bvh_with("Frames: 1\nFrame Time: 1e9", row), "t.bvh"); }, {"t.bvh:13", "frame time"});
  expect_error([&] { dg::parse_bvh(bvh_with("Frames: 1\nFrame Time: 1e-9", row), "t.bvh"); }, {"t.bvh:13", "frame time"});
  expect_error([&] { dg::parse_bvh(bvh_with("Frames: 1\nFrame Time: 0", row), "t.bvh"); }, {"t.bvh:13", "positive"});
  expect_error([&] { dg::parse_bvh(bvh_with("Frames: 1\nFrame Time: nan", row), "t.bvh"); }, {"t.bvh:13"});
  expect_error([&] { dg::parse_bvh(bvh_with("Frames: 1000000000000\nFrame Time: 0.05", row), "t.bvh"); },
               {"t.bvh:", "truncated"});
  expect_error([&] { dg::parse_bvh(bvh_with("Frames: 99999999999999999999\nFrame Time: 0.05", row), "t.bvh"); },
               {"t.bvh:12"});
  expect_error([&] { dg::parse_bvh(bvh_with("Frames: 1\nFrame Time: 0.05", "0 0 nan 0 0 0\n"), "t.bvh"); },
               {"t.bvh:14", "not finite"});
  CHECK(dg::parse_bvh(bvh_with("Frames: 1\nFrame Time: 0.05", row), "t.bvh").frames == 1);
}

TEST_CASE("precomputed features: NaN is named with file, dataset, frame and dimension", "[robust][features]") {
  const Scratch d("features");
  dg::write_npy(d / "f.npy", dg::Shape{3, 2}, {0, 1, 2, NAN, 4, 5});
  expect_error([&] { dg::read_precomputed_features(d / "f.npy"); }, {d / "f.npy", "frame 1", "dimension 1"});
  dg::write_h5_atomically(d / "f.h5", [](dg::H5File& f) { f.write_f64("/feat", {0, INFINITY}, dg::Shape{1, 2}); });
  expect_error([&] { dg::read_precomputed_features(d / "f.h5", "/feat"); }, {d / "f.h5", ":/feat", "frame 0"});
  expect_error([&] { dg::read_precomputed_features(d / "f.h5", "/nothing"); }, {d / "f.h5", "/nothing"});
}

TEST_CASE("HDF5: a dataset file with broken attributes or index is an error naming the attribute", "[robust][h5]") {
  const Scratch d("dataset_info");
  dgtest::write_tiny_dataset(d / "good.h5");
  {
    dg::H5File f(d / "good.h5", dg::H5File::Mode::Read);
    CHECK(dg::read_dataset_info(f).clip_names.size() == 6);
  }
  const auto broken = [&](const std::string& name, const std::function<void(dg::H5File&)>& edit) {
    const std::string p = d / (name + ".h5");
    fs::copy_file(d / "good.h5", p, fs::copy_options::overwrite_existing);
    {
      dg::H5File f(p, dg::H5File::Mode::ReadWrite);
      edit(f);
      f.close();
    }
    return p;
  };
  std::string p = broken("fps", [](dg::H5File& f) { f.set_attr("/", "fps", std::nan("")); });
  expect_error([&] { dg::H5File f(p, dg::H5File::Mode::Read); dg::read_dataset_info(f); }, {p, "'fps'"});
  p = broken("dim", [](dg::H5File& f) { f.set_attr("/", "motion_dim", int64_t{-5}); });
  expect_error([&] { dg::H5File f(p, dg::H5File::Mode::Read); dg::read_dataset_info(f); }, {p, "'motion_dim'"});
  p = broken("stride", [](dg::H5File& f) { f.set_attr("/", "stride", int64_t{0}); });
  expect_error([&] { dg::H5File f(p, dg::H5File::Mode::Read); dg::read_dataset_info(f); }, {p, "'window'"});
  p = broken("format", [](dg::H5File& f) { f.set_attr("/", "format", std::string("something else")); });
  expect_error([&] { dg::H5File f(p, dg::H5File::Mode::Read); dg::read_dataset_info(f); }, {p, "not a deepgesture dataset"});
  // Not HDF5 at all, and an HDF5 file cut in half.
  write_text(d / "text.h5", "hello");
  expect_error([&] { dg::H5File f(d / "text.h5", dg::H5File::Mode::Read); }, {d / "text.h5", "not an HDF5 file"});
  const std::string cut = d / "cut.h5";
  fs::copy_file(d / "good.h5", cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, fs::file_size(cut) / 2);
  expect_error([&] {
    dg::H5File f(cut, dg::H5File::Mode::Read);
    const auto info = dg::read_dataset_info(f);
    for (const auto& c : info.clip_names) f.read("/clips/" + c + "/motion");
  }, {cut});
}

TEST_CASE("checkpoint: a NaN weight is named with file and dataset", "[robust][checkpoint]") {
  const Scratch d("checkpoint");
  const dg::DenoiserConfig c = dgtest::gradcheck_config(0);  // any small model will do
  dg::Generator init(1);
  dg::Denoiser model(c, init);
  dg::save_checkpoint(d / "ok.h5", model);
  CHECK(dg::load_denoiser(d / "ok.h5") != nullptr);
  // The same checkpoint with one parameter value NaN (a corrupt file, or a diverged run).
  auto params = model.named_parameters();
  dg::Tensor p = params.back().second.value();
  p[0] = NAN;
  dg::save_checkpoint(d / "nan.h5", model);
  expect_error([&] { dg::load_denoiser(d / "nan.h5"); }, {d / "nan.h5", "/model/" + params.back().first, "nan"});
}

TEST_CASE("model configuration: absurd sizes are refused naming the key before any allocation", "[robust][config]") {
  const auto base = [] {
    dg::DenoiserConfig c;
    c.motion_dim = 6;
    c.audio_dim = 3;
    c.styles = {"A"};
    return c;
  };
  auto c = base();
  c.latent_dim = 1 << 30;
  expect_error([&] { c.validate(); }, {"latent_dim", "too large"});
  c = base();
  c.ff_size = 1000000000;
  expect_error([&] { c.validate(); }, {"ff_size"});
  c = base();
  c.layers = 1000000;
  expect_error([&] { c.validate(); }, {"layers"});
  c = base();
  c.max_timesteps = 1000000000;
  expect_error([&] { c.validate(); }, {"max_timesteps"});
  c = base();
  c.layers = 4000;
  c.ff_size = 1 << 20;
  c.latent_dim = 4096;  // each within its cap, together terabytes
  expect_error([&] { c.validate(); }, {"config: the model", "latent_dim 4096", "memory"});
}

TEST_CASE("YAML config: absurd model sizes are errors naming the file and key", "[robust][config]") {
  const std::string yaml = "model:\n  latent_dim: 1000000000\n";
  expect_error([&] { dg::parse_config(yaml, "big.yaml"); }, {"big.yaml", "latent_dim"});
  expect_error([&] { dg::parse_config("model:\n  layers: 100000000\n", "big.yaml"); }, {"big.yaml", "layers"});
  expect_error([&] { dg::parse_config("model: [1, 2\n", "broken.yaml"); }, {"broken.yaml"});
}


// A fuzz finding (fuzz_yaml_config): YAML allows a mapping or a list as a key ("? ..."), and
// converting one to a name threw yaml-cpp's own exception past the reader (std::terminate).
TEST_CASE("YAML config: a section or key that is a mapping or a list names the file and line", "[robust][config]") {
  // The crashing input, reduced: "? styl mot layedrs: C" is a section whose key is a mapping.
  expect_error([&] { dg::parse_config("? style mot layers: C\n", "key.yaml"); },
               {"key.yaml:1", "section name", "a mapping"});
  expect_error([&] { dg::parse_config("? [model, train]\n: {}\n", "key.yaml"); }, {"key.yaml:1", "a list"});
  expect_error([&] { dg::parse_config("model:\n  ? {layers: 2}\n  : 3\n", "key.yaml"); },
               {"key.yaml:2", "key name", "a mapping"});
  expect_error([&] { dg::parse_config("train:\n  ? [lr]\n", "key.yaml"); }, {"key.yaml:2", "key name", "a list"});
}
TEST_CASE("audio: a truncated or fake WAV is an error naming the file", "[robust][audio]") {
  const Scratch d("audio");
  dg::write_wav(d / "ok.wav", std::vector<float>(1600, 0.1f), 16000);
  CHECK(dg::read_audio(d / "ok.wav").samples.size() == 1600);
  fs::copy_file(d / "ok.wav", d / "cut.wav");
  fs::resize_file(d / "cut.wav", 30);
  expect_error([&] { dg::read_audio(d / "cut.wav"); }, {d / "cut.wav"});
  write_text(d / "fake.wav", "RIFF\xff\xff\xff\xffWAVEfmt garbage");
  expect_error([&] { dg::read_audio(d / "fake.wav"); }, {d / "fake.wav"});
  expect_error([&] { dg::read_audio(d / "missing.wav"); }, {d / "missing.wav"});
}

TEST_CASE("word timings: malformed TextGrid and TSV lines name file and line", "[robust][words]") {
  const Scratch d("words");
  write_text(d / "a.words.tsv", "0.0\t0.5\thello\n0.5\tx\tworld\n");
  expect_error([&] { dg::read_word_timings(d / "a.words.tsv"); }, {d / "a.words.tsv", ":2"});
  write_text(d / "b.words.tsv", "0.9\t0.5\tbackwards\n");
  expect_error([&] { dg::read_word_timings(d / "b.words.tsv"); }, {d / "b.words.tsv", ":1"});
  write_text(d / "c.TextGrid", "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\nxmin = 0\nxmax = 1\n"
                               "tiers? <exists>\nsize = 1\nitem []:\n item [1]:\n  class = \"IntervalTier\"\n"
                               "  name = \"words\"\n  xmin = 0\n  xmax = 1\n  intervals: size = 99999999999\n");
  expect_error([&] { dg::read_word_timings(d / "c.TextGrid"); }, {d / "c.TextGrid", "end of file"});
  write_text(d / "d.TextGrid", "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\nxmin = 0\nxmax = 1\n"
                               "tiers? <exists>\nsize = 1\nitem []:\n item [1]:\n  class = \"IntervalTier\"\n"
                               "  name = \"words\n");
  expect_error([&] { dg::read_word_timings(d / "d.TextGrid"); }, {d / "d.TextGrid", "unterminated"});
}

TEST_CASE("CSV matrices: ragged rows and non-numbers name file and line", "[robust][csv]") {
  const Scratch d("csv");
  write_text(d / "m.csv", "1,2,3\n4,5\n");
  expect_error([&] { dg::read_csv_matrix(d / "m.csv"); }, {d / "m.csv", ":2"});
  write_text(d / "n.csv", "1,2\n3,abc\n");
  expect_error([&] { dg::read_csv_matrix(d / "n.csv"); }, {d / "n.csv", ":2", "abc"});
}

TEST_CASE("HDF5: a corrupt global heap (libhdf5 1.10.8 loops forever on it) is an error, not a hang",
          "[robust][h5]") {
  const Scratch d("global_heap");
  const std::string good = d / "good.h5";
  dg::write_h5_atomically(good, [](dg::H5File& f) {
    f.set_attr("/", "format", std::string("deepgesture-checkpoint"));
    f.write_strings("/names", {"alpha", "beta"});
  });
  {
    dg::H5File f(good, dg::H5File::Mode::Read);
    CHECK(f.attr_string("/", "format") == "deepgesture-checkpoint");
    CHECK(f.read_strings("/names") == std::vector<std::string>{"alpha", "beta"});
  }
  // The free-space object (index 0) with size 0: the decoder would never move forward.
  const std::string loop = with_global_heap_object(good, d / "loop.h5", 0, 0);
  expect_error([&] { dg::H5File f(loop, dg::H5File::Mode::Read); f.attr_string("/", "format"); },
               {loop, "'format'", "global heap", "loop forever"});
  // The attribute's value lives in the same collection: the file is refused as it opens.
  expect_error([&] { dg::H5File f(loop, dg::H5File::Mode::Read); f.read_strings("/names"); }, {loop, "global heap"});
  // A free-space object smaller than its own header (a fuzz finding: libhdf5 would copy nearly
  // 2^64 bytes for a string referring to it).
  const std::string tiny = with_global_heap_object(good, d / "tiny.h5", 0, 8);
  expect_error([&] { dg::H5File f(tiny, dg::H5File::Mode::Read); f.read_strings("/names"); },
               {tiny, "global heap", "smaller than its own header"});
  // An object claiming more bytes than its collection holds (libhdf5 would copy past it).
  const std::string big = with_global_heap_object(good, d / "big.h5", 1, uint64_t{1} << 40);
  expect_error([&] { dg::H5File f(big, dg::H5File::Mode::Read); f.attr_string("/", "format"); },
               {big, "global heap", "past the collection's end"});
}

// A fuzz finding (fuzz_h5): libhdf5 1.10.8 allocates an object header's continuation chunk at
// the length the file claims before checking it against the file's end (ASan:
// allocation-size-too-big inside H5Fopen). The allocation fails, libhdf5 fails the open, and
// the reader must say which file.
TEST_CASE("HDF5: an object header continuation claiming exabytes is an error naming the file", "[robust][h5]") {
  const Scratch d("continuation");
  const std::string good = d / "good.h5";
  dg::write_h5_atomically(good, [](dg::H5File& f) {
    for (int i = 0; i < 12; ++i) f.set_attr("/", "attribute_" + std::to_string(i), std::string(40, 'x'));
    f.write_i64("/values", {1, 2, 3}, dg::Shape({3}));
  });
  {
    dg::H5File f(good, dg::H5File::Mode::Read);
    CHECK(f.attr_string("/", "attribute_11") == std::string(40, 'x'));
  }
  // The crashing input's length: bytes "em" of a dataset name over the high end of the field.
  const std::string bad = with_root_continuation_length(good, d / "bad.h5", 0x6d650000000000e0);
  expect_error([&] { dg::H5File f(bad, dg::H5File::Mode::Read); f.read_i64("/values"); }, {bad});
}

// A dataset whose header claims a large shape the file holds no data for (never written, or a
// corrupt shape): refused from the stored size before the reader allocates for the shape.
TEST_CASE("HDF5: a dataset claiming far more data than the file stores is refused before allocating", "[robust][h5]") {
  const Scratch d("unwritten");
  const std::string p = d / "sparse.h5";
  {
    // HDF5's C API: our writer always writes what it creates. Chunked, nothing written: a
    // 400 MB float32 (100000, 1000) that stores no bytes (HDF5 reads it as fill values).
    const hid_t file = H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t dims[2] = {100000, 1000}, chunk[2] = {1000, 1000};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    REQUIRE(H5Pset_chunk(dcpl, 2, chunk) >= 0);
    const hid_t ds = H5Dcreate2(file, "/motion", H5T_IEEE_F32LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    REQUIRE(ds >= 0);
    H5Dclose(ds);
    H5Pclose(dcpl);
    H5Sclose(space);
    REQUIRE(H5Fclose(file) >= 0);
  }
  dg::H5File f(p, dg::H5File::Mode::Read);
  expect_error([&] { f.read("/motion"); }, {p + ":/motion", "claims 400000000 bytes", "stores 0"});
  expect_error([&] { f.read_rows("/motion", 0, 1); }, {p + ":/motion", "stores 0"});
}

// A fuzz finding (fuzz_h5): an attribute we read as one value but which holds many (a corrupt
// dataspace) made H5Aread write every value past the variable (1883 strings of a MB each).
TEST_CASE("HDF5: an attribute holding several values where one is read is an error naming it", "[robust][h5]") {
  const Scratch d("vector_attr");
  const std::string p = d / "vector.h5";
  {
    const hid_t file = H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hsize_t n = 4;
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const int64_t values[4] = {1, 2, 3, 4};
    const hid_t ints = H5Acreate2(file, "window", H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(H5Awrite(ints, H5T_NATIVE_INT64, values) >= 0);
    H5Aclose(ints);
    const hid_t str = H5Tcopy(H5T_C_S1);
    H5Tset_size(str, H5T_VARIABLE);
    const char* names[4] = {"a", "b", "c", "d"};
    const hid_t strings = H5Acreate2(file, "format", str, space, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(H5Awrite(strings, str, names) >= 0);
    H5Aclose(strings);
    H5Tclose(str);
    H5Sclose(space);
    REQUIRE(H5Fclose(file) >= 0);
  }
  dg::H5File f(p, dg::H5File::Mode::Read);
  expect_error([&] { f.attr_int("/", "window"); }, {"attribute 'window'", p, "holds 4 values, expected one"});
  expect_error([&] { f.attr_double("/", "window"); }, {"attribute 'window'", p, "holds 4 values"});
  expect_error([&] { f.attr_string("/", "format"); }, {"attribute 'format'", p, "holds 4 values"});
}

// A fuzz finding (fuzz_h5): a collection larger than libhdf5's first 4096-byte read arrives in
// two reads, the second not starting with "GCOL"; the check must judge the parts together.
TEST_CASE("HDF5: a corrupt global heap collection larger than 4 KiB is an error, not a copy past it", "[robust][h5]") {
  const Scratch d("global_heap_large");
  const std::string good = d / "good.h5";
  const std::string long_name(6000, 'x');  // one object: a collection of more than 6000 bytes
  dg::write_h5_atomically(good, [&](dg::H5File& f) { f.write_strings("/names", {long_name}); });
  {
    dg::H5File f(good, dg::H5File::Mode::Read);
    CHECK(f.read_strings("/names") == std::vector<std::string>{long_name});
  }
  const std::string big = with_global_heap_object(good, d / "big.h5", 1, uint64_t{1} << 40);
  expect_error([&] { dg::H5File f(big, dg::H5File::Mode::Read); f.read_strings("/names"); },
               {big, "/names", "global heap", "past the collection's end"});
}

// Fuzz findings (fuzz_h5): libhdf5 1.10.8 decodes an attribute message trusting its sizes and
// copies from past the object header (H5Aexists, H5Aread: ASan heap-buffer-overflow, wild
// reads), and copies a variable-length value's heap object without checking that the heap has
// it at the value's size. The checking driver refuses such headers and heap references.
TEST_CASE("HDF5: an attribute message whose sizes or heap reference are corrupt is an error naming it",
          "[robust][h5]") {
  const Scratch d("attribute_message");
  const std::string good = d / "good.h5";
  dg::write_h5_atomically(good, [](dg::H5File& f) {
    f.set_attr("/", "format", std::string("deepgesture-dataset"));  // 19 bytes: a 20-byte string
    f.set_attr("/", "version", int64_t{3});
  });
  {
    dg::H5File f(good, dg::H5File::Mode::Read);
    CHECK(f.attr_string("/", "format") == "deepgesture-dataset");
    CHECK(f.attr_int("/", "version") == 3);
  }
  const auto format = [](const std::string& b) { return find_attribute(b, "format"); };
  const auto open = [](const std::string& p) { dg::H5File f(p, dg::H5File::Mode::Read); f.attr_string("/", "format"); };
  // The variable-length type's element size (16 on disk) stated as 13: the fuzz finding.
  const std::string size13 = with_bytes(good, d / "size13.h5", [&](auto& b) { return format(b).datatype + 4; }, 4, 13);
  expect_error([&] { open(size13); }, {size13, "object header", "attribute 'format'", "states elements of 13 bytes"});
  // A name running past the message, and one without its terminating NUL.
  const std::string name = with_bytes(good, d / "name.h5", [&](auto& b) { return format(b).message + 2; }, 2, 400);
  expect_error([&] { open(name); }, {name, "object header", "name of 400 bytes, past its end"});
  const std::string nul = with_bytes(good, d / "nul.h5", [&](auto& b) { return format(b).message + 8 + 6; }, 1, 'x');
  expect_error([&] { open(nul); }, {nul, "object header", "without its terminating NUL"});
  // A dataspace of 2^20 elements where the message holds one.
  const std::string rank = with_bytes(good, d / "rank.h5", [&](auto& b) { return find_attribute(b, "version").dataspace + 1; }, 1, 1);
  expect_error([&] { dg::H5File f(rank, dg::H5File::Mode::Read); }, {rank, "attribute 'version'", "rank 1 needs 16 bytes"});
  // The value's heap reference: the free space (object 0), an object the heap does not hold,
  // and a length (in characters) other than the object's size.
  const std::string free_space = with_bytes(good, d / "free.h5", [&](auto& b) { return format(b).data + 12; }, 4, 0);
  expect_error([&] { open(free_space); }, {free_space, "attribute 'format'", "object 0", "free space"});
  const std::string absent = with_bytes(good, d / "absent.h5", [&](auto& b) { return format(b).data + 12; }, 4, 7);
  expect_error([&] { open(absent); }, {absent, "attribute 'format'", "object 7", "does not hold"});
  const std::string longer = with_bytes(good, d / "longer.h5", [&](auto& b) { return format(b).data; }, 4, 300);
  expect_error([&] { open(longer); }, {longer, "attribute 'format'", "holds 19 bytes, not the value's 300"});
  // A length of 4 GiB: libhdf5 would allocate it before reading the heap; refused at the header.
  const std::string huge = with_bytes(good, d / "huge.h5", [&](auto& b) { return format(b).data; }, 4, 0xFFFFFFF0u);
  expect_error([&] { dg::H5File f(huge, dg::H5File::Mode::Read); }, {huge, "object 1", "not the value's 4294967280"});
  // A reference to where the file holds no collection.
  const std::string nowhere = with_bytes(good, d / "nowhere.h5", [&](auto& b) { return format(b).data + 4; }, 8, 64);
  expect_error([&] { dg::H5File f(nowhere, dg::H5File::Mode::Read); }, {nowhere, "attribute 'format'", "where the file holds none"});
}

// libhdf5 allocates what each variable-length string of a dataset claims (up to 4 GiB) before
// it reads the heap: read_strings checks the stored values against the heap first.
TEST_CASE("HDF5: a string dataset whose values claim what the heap does not hold is an error naming it",
          "[robust][h5]") {
  const Scratch d("string_values");
  const std::string good = d / "good.h5";
  dg::write_h5_atomically(good, [](dg::H5File& f) { f.write_strings("/names", {"alpha", "beta"}); });
  {
    dg::H5File f(good, dg::H5File::Mode::Read);
    CHECK(f.read_strings("/names") == std::vector<std::string>{"alpha", "beta"});
  }
  // The stored values (16 bytes each): length, collection address, index; "alpha", "beta".
  const auto value = [](const std::string& b, int i) {
    const size_t gcol = b.find("GCOL");
    REQUIRE(gcol != std::string::npos);
    std::string v(12, '\0');  // the length and the address; libhdf5 picks the index
    v[0] = i == 0 ? 5 : 4;
    for (int k = 0; k < 8; ++k) v[4 + k] = static_cast<char>((gcol >> (8 * k)) & 0xff);
    const size_t at = b.find(v);
    REQUIRE(at != std::string::npos);
    return at;
  };
  const std::string huge = with_bytes(good, d / "huge.h5", [&](auto& b) { return value(b, 1); }, 4, 0xFFFFFFF0u);
  expect_error([&] { dg::H5File f(huge, dg::H5File::Mode::Read); f.read_strings("/names"); },
               {huge, "/names", "value 1", "holds 4 bytes, not the value's 4294967280"});
  const std::string absent = with_bytes(good, d / "absent.h5", [&](auto& b) { return value(b, 0) + 12; }, 4, 9);
  expect_error([&] { dg::H5File f(absent, dg::H5File::Mode::Read); f.read_strings("/names"); },
               {absent, "/names", "value 0", "object 9", "does not hold"});
  const std::string free_space = with_bytes(good, d / "free.h5", [&](auto& b) { return value(b, 1) + 12; }, 4, 0);
  expect_error([&] { dg::H5File f(free_space, dg::H5File::Mode::Read); f.read_strings("/names"); },
               {free_space, "/names", "value 1", "free space"});
  const std::string nowhere = with_bytes(good, d / "nowhere.h5", [&](auto& b) { return value(b, 0) + 4; }, 8, 64);
  expect_error([&] { dg::H5File f(nowhere, dg::H5File::Mode::Read); f.read_strings("/names"); },
               {nowhere, "/names", "value 0", "where the file holds none"});
}

TEST_CASE("checkpoint: a corrupt global heap in the configuration is an error naming the file", "[robust][checkpoint][h5]") {
  const Scratch d("checkpoint_heap");
  const dg::DenoiserConfig c = dgtest::gradcheck_config(0);
  dg::Generator init(1);
  dg::Denoiser model(c, init);
  dg::save_checkpoint(d / "ok.h5", model);
  const std::string bad = with_global_heap_object(d / "ok.h5", d / "loop.h5", 0, 0);
  expect_error([&] { dg::load_denoiser(bad); }, {bad, "global heap"});
}
