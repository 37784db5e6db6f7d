#include "data/word_vectors.hpp"

#include <fasttext/fasttext.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

FastTextBin::FastTextBin(const std::string& path, bool subword_vectors_for_unknown)
    : model_(std::make_unique<fasttext::FastText>()), subwords_(subword_vectors_for_unknown) {
  DG_CHECK(std::filesystem::is_regular_file(path), "cannot open fastText model '", path, "'");
  try {
    model_->loadModel(path);
  } catch (const std::exception& e) {
    DG_FAIL("'", path, "' is not a fastText .bin model: ", e.what());
  }
}

FastTextBin::~FastTextBin() = default;

int FastTextBin::dim() const { return model_->getDimension(); }

bool FastTextBin::in_vocabulary(const std::string& word) const { return model_->getDictionary()->getId(word) >= 0; }

bool FastTextBin::lookup(const std::string& word, float* out) const {
  if (!subwords_ && !in_vocabulary(word)) return false;
  fasttext::Vector v(dim());
  model_->getWordVector(v, word);
  bool any = false;
  for (int i = 0; i < dim(); ++i) out[i] = v[i], any |= v[i] != 0;
  return any;  // a word without known n-grams gets fastText's zero vector: unknown
}

VecFileVectors::VecFileVectors(const std::string& path, const std::set<std::string>& wanted) {
  std::ifstream in(path);
  DG_CHECK(in, "cannot open word vectors '", path, "'");
  std::string line;
  DG_CHECK(std::getline(in, line), "'", path, "' is empty");
  {
    long long count = 0;
    int dim = 0;
    const char* p = line.data();
    const char* end = p + line.size();
    auto r1 = std::from_chars(p, end, count);
    while (r1.ptr < end && *r1.ptr == ' ') ++r1.ptr;
    auto r2 = std::from_chars(r1.ptr, end, dim);
    DG_CHECK(r1.ec == std::errc() && r2.ec == std::errc() && dim > 0, path,
             ":1: expected the .vec header 'count dim', got '", line.substr(0, 40), "'");
    dim_ = dim;
  }
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t space = line.find(' ');
    if (space == std::string::npos || space == 0) continue;
    std::string word = line.substr(0, space);
    if (!wanted.empty() && !wanted.count(word)) continue;  // skip without parsing the numbers
    if (vectors_.count(word)) continue;                   // the first occurrence wins
    std::vector<float> v(dim_);
    const char* p = line.data() + space;
    const char* end = line.data() + line.size();
    for (int i = 0; i < dim_; ++i) {
      while (p < end && *p == ' ') ++p;
      auto [next, ec] = std::from_chars(p, end, v[i]);
      DG_CHECK(ec == std::errc(), path, ":", line_no, ": word '", word, "' has ", i, " of ", dim_, " values");
      p = next;
    }
    vectors_.emplace(std::move(word), std::move(v));
    if (!wanted.empty() && vectors_.size() == wanted.size()) break;  // everything found
  }
}

bool VecFileVectors::lookup(const std::string& word, float* out) const {
  auto it = vectors_.find(word);
  if (it == vectors_.end()) return false;
  std::copy(it->second.begin(), it->second.end(), out);
  return true;
}

std::unique_ptr<WordVectors> open_word_vectors(const std::string& path, const std::set<std::string>& wanted,
                                               bool subword_vectors_for_unknown) {
  if (std::filesystem::path(path).extension() == ".bin")
    return std::make_unique<FastTextBin>(path, subword_vectors_for_unknown);
  return std::make_unique<VecFileVectors>(path, wanted);
}

FeatureMatrix align_word_vectors(const std::vector<TimedWord>& words, const WordVectors& vectors, int64_t n_frames,
                                 double fps) {
  DG_CHECK(n_frames >= 0 && fps > 0, "align_word_vectors: bad frame grid");
  const int dim = vectors.dim();
  FeatureMatrix out = FeatureMatrix::Zero(n_frames, dim);  // (n_frames, dim)
  std::vector<float> v(dim);
  for (const TimedWord& w : words) {
    const int64_t first = std::max<int64_t>(0, static_cast<int64_t>(std::floor(fps * w.start)));
    const int64_t last = std::min<int64_t>(n_frames, static_cast<int64_t>(std::floor(fps * w.end)));
    if (first >= last) continue;
    const bool known = vectors.lookup(w.text, v.data());
    for (int64_t t = first; t < last; ++t)
      for (int i = 0; i < dim; ++i) out(t, i) = known ? v[i] : 0.0;
  }
  return out;
}

std::set<std::string> vocabulary_of(const std::vector<std::vector<TimedWord>>& transcripts) {
  std::set<std::string> words;
  for (const auto& t : transcripts)
    for (const TimedWord& w : t) words.insert(w.text);
  return words;
}

DG_NAMESPACE_END
