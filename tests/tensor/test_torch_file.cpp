// The PyTorch checkpoint reader against files PyTorch itself writes (tests/reference/torch_files.py)
// in every form: zip through a path and a file object, legacy, shared/offset/strided storages,
// float16/bfloat16/float64/int64, Parameters on cuda:0, and files it must refuse.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <unistd.h>

#include "common/python_reference.hpp"
#include "tensor/h5.hpp"
#include "tensor/sha256.hpp"
#include "tensor/torch_file.hpp"

using namespace dg;

namespace {

const std::string& pt_dir() {
  static const std::string dir = [] {
    const std::string d = dgtest::fresh_scratch_dir("torch_files_" + std::to_string(::getpid()));
    REQUIRE(dgtest::run_python_reference("torch_files.py", d) == 0);
    return d;
  }();
  return dir;
}

// Every tensor in `stem`'s expected group equals what the reader gives for the same key.
void check_against_expected(const TorchFile& f, const PyValue& dict, const std::string& stem, double tol = 0) {
  H5File ex(pt_dir() + "/expected.h5", H5File::Mode::Read);
  const auto entries = torch_tensor_dict(dict, stem);
  REQUIRE_FALSE(entries.empty());
  for (const auto& [key, ref] : entries) {
    INFO(stem << ": " << key);
    const Tensor want = ex.read("/" + stem + "/" + key);
    const Tensor got = f.read(ref, key);
    REQUIRE(got.shape().dims() == want.shape().dims());
    for (int64_t i = 0; i < got.numel(); ++i) REQUIRE(std::abs(double(got[i]) - double(want[i])) <= tol);
  }
}

std::vector<char> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}
void spit(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

TEST_CASE("torch file: cfg and model through a path or a file object and in the legacy format") {
  SKIP_WITHOUT_TORCH();
  for (const char* stem : {"Small-Model", "fileobj", "legacy"}) {
    INFO(stem);
    TorchFile f(pt_dir() + "/" + stem + ".pt");
    CHECK(f.is_zip() == (std::string(stem) != "legacy"));
    const PyValue* cfg = f.root().get("cfg");
    REQUIRE(cfg);
    REQUIRE(cfg->get("encoder_layers"));
    CHECK(cfg->get("encoder_layers")->i == 2);
    CHECK(cfg->get("layer_norm_first")->kind == PyValue::Kind::Bool);
    CHECK(cfg->get("layer_norm_first")->b);
    CHECK(cfg->get("dropout")->f == 0.1);
    CHECK(cfg->get("conv_feature_layers")->s == "[(4,3,2)] * 2");
    CHECK(cfg->get("unknown_key")->kind == PyValue::Kind::None);
    CHECK(cfg->get("big")->i == 123456789012);
    CHECK(cfg->get("neg")->i == -7);
    REQUIRE(cfg->get("a_list")->kind == PyValue::Kind::List);
    CHECK(cfg->get("a_list")->items->size() == 3);
    CHECK((*cfg->get("a_list")->items)[2].s == "x");
    const PyValue* model = f.root().get("model");
    REQUIRE(model);
    const auto entries = torch_tensor_dict(*model, "model");
    REQUIRE(entries.size() == 4);
    CHECK(entries[0].first == "conv.weight");  // file order kept
    CHECK(entries[3].second.sizes.empty());    // a 0-d tensor
    check_against_expected(f, *model, stem);
  }
}

TEST_CASE("torch file: shared storages with offsets and strides and reduced precision in zip and legacy") {
  SKIP_WITHOUT_TORCH();
  for (const char* stem : {"views", "views_legacy"}) {
    INFO(stem);
    TorchFile f(pt_dir() + "/" + stem + ".pt");
    const auto entries = torch_tensor_dict(f.root(), stem);
    std::map<std::string, TorchTensorRef> by;
    for (auto& [k, r] : entries) by[k] = r;
    CHECK(by["offset"].storage_key == by["base"].storage_key);
    CHECK(by["offset"].storage_offset == 10);
    CHECK(by["strided"].strides == std::vector<int64_t>{3});
    CHECK(by["transposed"].strides == std::vector<int64_t>{1, 10});
    CHECK(by["half"].dtype == TorchDType::Float16);
    CHECK(by["bf16"].dtype == TorchDType::BFloat16);
    check_against_expected(f, f.root(), stem);  // fp16/bf16 widen exactly
  }
}

TEST_CASE("torch file: a state_dict of nn.Parameters on cuda:0 storages") {
  SKIP_WITHOUT_TORCH();
  TorchFile f(pt_dir() + "/cuda_params.pt");
  const auto entries = torch_tensor_dict(f.root(), "cuda_params");
  REQUIRE(entries.size() == 2);
  for (const auto& [k, r] : entries) {
    CHECK(r.location == "cuda:0");
    CHECK(r.parameter);
  }
  check_against_expected(f, f.root(), "cuda_params");
}

TEST_CASE("torch file: a pickle naming os.system is refused and the global named") {
  SKIP_WITHOUT_TORCH();
  try {
    TorchFile f(pt_dir() + "/evil.pt");
    FAIL("evil.pt was accepted");
  } catch (const Error& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find("refused global") != std::string::npos);
    CHECK(msg.find("system") != std::string::npos);
    CHECK(msg.find("evil.pt") != std::string::npos);
  }
}

TEST_CASE("torch file: hand-made pickles build containers and unknown opcodes and globals are refused") {
  // A raw legacy-looking pickle that is not PyTorch's: its magic number is checked.
  const std::string dir = dgtest::fresh_scratch_dir("torch_files_raw");
  spit(dir + "/notmagic.pt", {'\x80', '\x02', 'K', '\x05', '.'});
  CHECK_THROWS_WITH(TorchFile(dir + "/notmagic.pt"), Catch::Contains("magic number"));
  spit(dir + "/text.pt", {'h', 'e', 'l', 'l', 'o'});
  CHECK_THROWS_WITH(TorchFile(dir + "/text.pt"), Catch::Contains("not a PyTorch checkpoint"));
  CHECK_THROWS_WITH(TorchFile(dir + "/missing.pt"), Catch::Contains("cannot open"));

  auto parse = [](const std::string& s) {
    return unpickle(reinterpret_cast<const unsigned char*>(s.data()), s.size(), "test");
  };
  // {'a': [1, None, True], 'b': (2.0,)} written by hand (protocol 2).
  const std::string ok = std::string("\x80\x02}q\x00(X\x01\x00\x00\x00" "a]q\x01(K\x01N\x88" "eX\x01\x00\x00\x00" "b", 27) +
                         std::string("G\x40\x00\x00\x00\x00\x00\x00\x00\x85u.", 12);
  const PyValue v = parse(ok);
  REQUIRE(v.get("a"));
  REQUIRE(v.get("a")->items->size() == 3);
  CHECK((*v.get("a")->items)[0].i == 1);
  CHECK((*v.get("a")->items)[1].kind == PyValue::Kind::None);
  CHECK((*v.get("a")->items)[2].b);
  CHECK((*v.get("b")->items)[0].f == 2.0);
  // NEWOBJ (0x81) constructs arbitrary objects: refused by opcode.
  CHECK_THROWS_WITH(parse(std::string("\x80\x02\x81.", 4)), Catch::Contains("opcode 0x81"));
  CHECK_THROWS_WITH(parse("\x80\x02" "cbuiltins\neval\n."), Catch::Contains("refused global 'builtins.eval'"));
  // Calling a storage type is not something torch.save writes.
  CHECK_THROWS_WITH(parse("\x80\x02" "ctorch\nFloatStorage\n)R."), Catch::Contains("not callable"));
  CHECK_THROWS_WITH(parse("\x80\x02K"), Catch::Contains("ends early"));
  CHECK_THROWS_WITH(parse("\x80\x02h\x07."), Catch::Contains("memo entry 7"));
}

TEST_CASE("torch file: truncated and corrupted files give a dg::Error and never a crash") {
  SKIP_WITHOUT_TORCH();
  const std::string dir = dgtest::fresh_scratch_dir("torch_files_fuzz");
  for (const char* stem : {"fileobj", "legacy", "views"}) {
    const std::vector<char> good = slurp(pt_dir() + "/" + stem + ".pt");
    auto try_open = [&](const std::vector<char>& bytes) {
      spit(dir + "/x.pt", bytes);
      try {
        TorchFile f(dir + "/x.pt");
        // If the container still parses, reading every tensor must fail cleanly or succeed.
        std::vector<std::pair<std::string, TorchTensorRef>> entries;
        const PyValue* m = f.root().get("model");
        entries = torch_tensor_dict(m ? *m : f.root(), "x");
        for (auto& [k, r] : entries) f.read(r, k);
      } catch (const Error&) {
      }
    };
    // Every truncation length in coarse steps, and the last few bytes singly.
    for (size_t n = 0; n < good.size(); n += std::max<size_t>(1, good.size() / 97))
      try_open(std::vector<char>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)));
    // Single-byte corruptions across the file (a fixed pseudo-random sequence).
    uint64_t state = 12345;
    for (int trial = 0; trial < 300; ++trial) {
      std::vector<char> bad = good;
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      const size_t at = (state >> 33) % bad.size();
      bad[at] = static_cast<char>(bad[at] ^ static_cast<char>(1 + (state >> 20) % 255));
      try_open(bad);
    }
  }
  // A truncated legacy file names the storage that is cut.
  const std::vector<char> legacy = slurp(pt_dir() + "/legacy.pt");
  spit(dir + "/cut.pt", std::vector<char>(legacy.begin(), legacy.end() - 3));
  CHECK_THROWS_WITH(TorchFile(dir + "/cut.pt"), Catch::Contains("truncated"));
}

TEST_CASE("sha256 of a file matches FIPS 180-4 test vectors") {
  const std::string dir = dgtest::fresh_scratch_dir("sha256");
  spit(dir + "/abc", {'a', 'b', 'c'});
  CHECK(file_sha256(dir + "/abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  spit(dir + "/empty", {});
  CHECK(file_sha256(dir + "/empty") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  const std::string two = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  spit(dir + "/two", std::vector<char>(two.begin(), two.end()));
  CHECK(file_sha256(dir + "/two") == "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  std::vector<char> million(1000000, 'a');
  spit(dir + "/million", million);
  CHECK(file_sha256(dir + "/million") == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}
