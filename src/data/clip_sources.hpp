// Where the clips of a dataset come from, and their style and split:
//  - a folder of trimmed takes: <stem>.bvh + <stem>.wav [+ <stem>.TextGrid | <stem>.words.tsv],
//    directly in the folder or in train/ and valid/ (or test/) subfolders (ZeroEGGS `clean/`,
//    DSG's `trimmed/{train,valid}`, ZeroEGGS' own `trimmed/{train,test}`);
//  - the raw ZeroEGGS release: original/ + info.csv (+ <wav stem>.csv speaker timings), each
//    take giving one clip per speed ratio (docs/datasets.md).
#pragma once
#include <map>
#include <string>
#include <vector>

#include "data/zeggs_release.hpp"

DG_NAMESPACE_BEGIN

// Style from the file name: the `token`-th '_'-separated field (ZeroEGGS "003_Neutral_2_x_1_0"
// → "Neutral"), renamed through `aliases`, kept only if listed in `styles` (the one-hot order).
struct StyleMapping {
  int token = 1;
  std::map<std::string, std::string> aliases;
  std::vector<std::string> styles;  // empty = every style found (sorted)

  std::string style_of(const std::string& stem) const;  // "" when the name has too few fields
  int index_of(const std::string& style) const;          // -1 when filtered out
};

struct ClipSource {
  std::string name;   // the clip name in the dataset
  std::string split;  // "train" | "valid"
  std::string style;
  // A trimmed take:
  std::string bvh, wav, words;  // words may be empty (no transcript)
  // A release take (bvh/wav are then the original files, words relative to the 1.0 clip):
  bool from_release = false;
  ZeggsTake take;
  std::string speaker_csv;
  double ratio = 1.0;
};

// What a scan of a trimmed folder did not read, for the user to see.
struct TrimmedScanNotes {
  std::vector<std::string> skipped_folders;  // subfolders other than train/, valid/, test/
  bool split_folders = false;                // a valid/ or test/ subfolder gave the valid split
};

// Trimmed folder: the folder itself and train/ are train, valid/ and test/ are valid. Stems
// listed in `valid_stems` go to valid too. A .bvh without a speech file beside it is a source
// whose speech file does not exist, so it fails (is reported and skipped) like any bad clip.
std::vector<ClipSource> scan_trimmed_folder(const std::string& dir, const std::vector<std::string>& valid_stems = {},
                                            TrimmedScanNotes* notes = nullptr);

// A deterministic held-out split for a folder without one: within each style (after
// filter_by_style), `fraction` of its clips, evenly spread over the name order and at least
// one for a style with two or more clips, move to valid. Returns how many moved.
int64_t hold_out_valid(std::vector<ClipSource>& sources, double fraction);

// The release: info.csv rows × ratios, named <bvh stem>_x_0_9 | _x_1_0 | _x_1_1. Transcripts,
// if `transcripts_dir` is given, are <bvh stem>.TextGrid (or .words.tsv) in it.
std::vector<ClipSource> scan_zeggs_release(const std::string& dir, const std::vector<double>& ratios = {0.9, 1.0, 1.1},
                                           const std::string& info_csv = "", const std::string& transcripts_dir = "");

// "_x_0_9" for 0.9 (ZeroEGGS' str(ratio).replace('.', '_')).
std::string ratio_suffix(double ratio);

// Keeps the sources whose style maps into `mapping.styles` (filling `style`), returning how
// many were dropped. With an empty style list, the list becomes every style found, sorted.
int64_t filter_by_style(std::vector<ClipSource>& sources, StyleMapping& mapping);

DG_NAMESPACE_END
