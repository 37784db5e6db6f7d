// Word vectors for the text condition (fastText, 300-d in DeepGesture) and their alignment to
// motion frames (SPEC §7): word w covers frames [⌊fps·start⌋, ⌊fps·end⌋), later words overwrite
// earlier ones, silence and unknown words are zero vectors.
//
// Two sources:
//  - a fastText .bin model through libfasttext; unknown words are zero (the reference) unless
//    subword vectors are enabled, in which case fastText composes them from character n-grams;
//  - the text .vec format ("count dim" header, then "word v1 … vdim" per line), streamed once
//    keeping only the words asked for (real files have 2 M lines and several GB).
#pragma once
#include <memory>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "data/feature_matrix.hpp"
#include "data/word_timings.hpp"

namespace fasttext {
class FastText;
}

DG_NAMESPACE_BEGIN

class WordVectors {
 public:
  virtual ~WordVectors() = default;
  virtual int dim() const = 0;
  // Writes dim() values to `out` and returns true, or returns false for an unknown word.
  virtual bool lookup(const std::string& word, float* out) const = 0;
};

class FastTextBin final : public WordVectors {
 public:
  FastTextBin(const std::string& path, bool subword_vectors_for_unknown);
  ~FastTextBin() override;
  int dim() const override;
  bool lookup(const std::string& word, float* out) const override;
  bool in_vocabulary(const std::string& word) const;

 private:
  std::unique_ptr<fasttext::FastText> model_;
  bool subwords_;
};

class VecFileVectors final : public WordVectors {
 public:
  // Reads `path`, keeping the vectors of `wanted` only (all of them when `wanted` is empty).
  VecFileVectors(const std::string& path, const std::set<std::string>& wanted);
  int dim() const override { return dim_; }
  bool lookup(const std::string& word, float* out) const override;
  size_t size() const { return vectors_.size(); }

 private:
  int dim_ = 0;
  std::unordered_map<std::string, std::vector<float>> vectors_;
};

// By extension: .bin → FastTextBin, otherwise the .vec reader restricted to `wanted`.
std::unique_ptr<WordVectors> open_word_vectors(const std::string& path, const std::set<std::string>& wanted,
                                               bool subword_vectors_for_unknown = false);

// (n_frames, dim): the words (already normalised) placed on the frame grid.
FeatureMatrix align_word_vectors(const std::vector<TimedWord>& words, const WordVectors& vectors, int64_t n_frames,
                                 double fps = 20.0);

// The distinct words of a set of transcripts (what a .vec file must provide).
std::set<std::string> vocabulary_of(const std::vector<std::vector<TimedWord>>& transcripts);

DG_NAMESPACE_END
