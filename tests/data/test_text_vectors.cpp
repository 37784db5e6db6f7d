// fastText vectors (.bin through libfasttext, streamed .vec) and their frame alignment. The
// model is trained here on a small corpus with the fasttext CLI, so nothing is downloaded.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <fstream>

#include "data/word_vectors.hpp"
#include "speech_test_util.hpp"
#include "tensor/error.hpp"

using namespace dg;

namespace {

// Trains once per test run; returns the model prefix (prefix.bin, prefix.vec) or "" if the
// fasttext CLI is unavailable.
std::string tiny_model() {
  static std::string prefix = [] {
    const auto dir = dg_test::scratch_dir("fasttext_model");
    {
      std::ofstream corpus(dir / "corpus.txt");
      const char* lines[] = {"the quick brown fox jumps over the lazy dog",
                             "we are happy to meet you all today",
                             "this is a synthesized voice that speaks slowly",
                             "do not worry the dog is lazy and happy",
                             "gestures follow the rhythm of speech and words"};
      for (int rep = 0; rep < 40; ++rep)
        for (const char* l : lines) corpus << l << "\n";
    }
    const std::string p = (dir / "tiny").string();
    const std::string cmd = "fasttext skipgram -input " + (dir / "corpus.txt").string() + " -output " + p +
                            " -dim 8 -epoch 3 -minCount 1 -minn 2 -maxn 4 -thread 1 -verbose 0 > /dev/null 2>&1";
    return std::system(cmd.c_str()) == 0 ? p : std::string();
  }();
  return prefix;
}

}  // namespace

TEST_CASE("text: fastText .bin and .vec give the same vectors and .vec reads only wanted words", "[text]") {
  const std::string p = tiny_model();
  if (p.empty()) {
    WARN("fasttext CLI not available: skipping");
    return;
  }
  FastTextBin bin(p + ".bin", false);
  REQUIRE(bin.dim() == 8);
  VecFileVectors vec(p + ".vec", {"happy", "dog", "not-in-corpus"});
  CHECK(vec.size() == 2);
  CHECK(vec.dim() == 8);
  std::vector<float> a(8), b(8);
  for (const char* w : {"happy", "dog"}) {
    REQUIRE(bin.lookup(w, a.data()));
    REQUIRE(vec.lookup(w, b.data()));
    for (int i = 0; i < 8; ++i) REQUIRE(a[i] == Approx(b[i]).margin(1e-4));  // .vec keeps 5 digits
  }
  CHECK_FALSE(vec.lookup("quick", b.data()));  // in the file but not asked for
  CHECK_FALSE(bin.lookup("gesturing", a.data()));
  FastTextBin subwords(p + ".bin", true);
  CHECK(subwords.lookup("gesturing", a.data()));  // composed from n-grams of "gestures"
  VecFileVectors all(p + ".vec", {});
  CHECK(all.size() > 30);
  auto opened = open_word_vectors(p + ".vec", {"dog"});
  CHECK(opened->lookup("dog", b.data()));
}

TEST_CASE("text: bad word-vector files are errors naming the file", "[text]") {
  const auto dir = dg_test::scratch_dir("fasttext_bad");
  std::ofstream(dir / "bad.bin") << "not a model";
  CHECK_THROWS_WITH(FastTextBin((dir / "bad.bin").string(), false), Catch::Contains("bad.bin"));
  std::ofstream(dir / "bad.vec") << "2 3\nhello 0.1 0.2\n";
  CHECK_THROWS_WITH(VecFileVectors((dir / "bad.vec").string(), {"hello"}), Catch::Contains("bad.vec:2"));
  std::ofstream(dir / "nohead.vec") << "hello 0.1 0.2\n";
  CHECK_THROWS_WITH(VecFileVectors((dir / "nohead.vec").string(), {}), Catch::Contains("nohead.vec:1"));
}

namespace {
// Two-dimensional vectors for the alignment tests.
struct FixedVectors : WordVectors {
  int dim() const override { return 2; }
  bool lookup(const std::string& w, float* out) const override {
    if (w == "unknown") return false;
    out[0] = static_cast<float>(w.size());
    out[1] = 1;
    return true;
  }
};
}  // namespace

TEST_CASE("text: frame alignment from floor(20 start) to floor(20 end), later words overwrite, unknown words are zero", "[text]") {
  FixedVectors v;
  std::vector<TimedWord> words = {{0.13, 0.43, "nice"},   // frames 2..7
                                  {0.40, 0.56, "to"},     // 8..10, overwrites nothing before 8
                                  {0.30, 0.36, "unknown"}, // frames 6..6 → zero (overwrites "nice")
                                  {0.9, 5.0, "long"}};    // clipped to the grid
  FeatureMatrix f = align_word_vectors(words, v, 30);
  REQUIRE(f.rows() == 30);
  for (int t = 0; t < 30; ++t) {
    INFO("frame " << t);
    double expect = 0;
    if (t >= 2 && t < 8) expect = 4;
    if (t >= 8 && t < 11) expect = 2;
    if (t == 6) expect = 0;
    if (t >= 18) expect = 4;
    CHECK(f(t, 0) == expect);
    CHECK(f(t, 1) == (expect != 0 ? 1.0 : 0.0));
  }
}
