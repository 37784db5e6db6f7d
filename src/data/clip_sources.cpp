#include "data/clip_sources.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <cstdio>
#include <filesystem>
#include <set>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace fs = std::filesystem;

namespace {

std::string words_file_for(const fs::path& dir, const std::string& stem) {
  for (const char* ext : {".TextGrid", ".textgrid", ".words.tsv", ".tsv"}) {
    const fs::path p = dir / (stem + ext);
    if (fs::is_regular_file(p)) return p.string();
  }
  return "";
}

}  // namespace

std::string StyleMapping::style_of(const std::string& stem) const {
  size_t begin = 0;
  for (int i = 0; i < token; ++i) {
    begin = stem.find('_', begin);
    if (begin == std::string::npos) return "";
    ++begin;
  }
  const std::string field = stem.substr(begin, stem.find('_', begin) - begin);
  auto it = aliases.find(field);
  return it == aliases.end() ? field : it->second;
}

int StyleMapping::index_of(const std::string& style) const {
  auto it = std::find(styles.begin(), styles.end(), style);
  return it == styles.end() ? -1 : static_cast<int>(it - styles.begin());
}

std::vector<ClipSource> scan_trimmed_folder(const std::string& dir, const std::vector<std::string>& valid_stems,
                                            TrimmedScanNotes* notes) {
  DG_CHECK(fs::is_directory(dir), "'", dir, "' is not a folder");
  std::vector<ClipSource> out;
  const std::set<std::string> valid(valid_stems.begin(), valid_stems.end());
  auto scan = [&](const fs::path& folder, const std::string& split) {
    if (!fs::is_directory(folder)) return false;
    std::vector<fs::path> bvhs;
    for (const auto& e : fs::directory_iterator(folder))
      if (e.is_regular_file() && e.path().extension() == ".bvh") bvhs.push_back(e.path());
    std::sort(bvhs.begin(), bvhs.end());
    for (const fs::path& bvh : bvhs) {
      const std::string stem = bvh.stem().string();
      ClipSource s;
      s.name = stem;
      s.split = valid.count(stem) ? "valid" : split;
      s.bvh = bvh.string();
      s.wav = (folder / (stem + ".wav")).string();  // reported as missing when none of these exists
      for (const char* ext : {".wav", ".flac", ".ogg"})
        if (fs::is_regular_file(folder / (stem + ext))) {
          s.wav = (folder / (stem + ext)).string();
          break;
        }
      s.words = words_file_for(folder, stem);
      out.push_back(std::move(s));
    }
    return true;
  };
  scan(dir, "train");
  scan(fs::path(dir) / "train", "train");
  const bool valid_folder = scan(fs::path(dir) / "valid", "valid");
  const bool test_folder = scan(fs::path(dir) / "test", "valid");
  if (notes) {
    notes->split_folders = valid_folder || test_folder;
    std::vector<std::string> skipped;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (e.is_directory() && name != "train" && name != "valid" && name != "test") skipped.push_back(e.path().string());
    }
    std::sort(skipped.begin(), skipped.end());
    notes->skipped_folders = skipped;
  }
  DG_CHECK(!out.empty(), "'", dir, "' holds no .bvh files (nor train/, valid/ or test/ subfolders with them)");
  return out;
}

int64_t hold_out_valid(std::vector<ClipSource>& sources, double fraction) {
  DG_CHECK(fraction >= 0 && fraction < 1, "the held-out fraction must be in [0, 1), got ", fraction);
  std::map<std::string, std::vector<ClipSource*>> by_style;
  for (ClipSource& s : sources) by_style[s.style].push_back(&s);
  int64_t moved = 0;
  for (auto& [style, clips] : by_style) {
    std::sort(clips.begin(), clips.end(), [](const ClipSource* a, const ClipSource* b) { return a->name < b->name; });
    const int64_t n = static_cast<int64_t>(clips.size());
    if (fraction == 0 || n < 2) continue;
    const int64_t k = std::clamp<int64_t>(static_cast<int64_t>(std::llround(fraction * n)), 1, n - 1);
    // Clip i*n/k + n/(2k) for i < k: evenly spread, never the first and last together.
    for (int64_t i = 0; i < k; ++i) {
      ClipSource& c = *clips[static_cast<size_t>((2 * i + 1) * n / (2 * k))];
      if (c.split != "valid") c.split = "valid", ++moved;
    }
  }
  return moved;
}

std::string ratio_suffix(double ratio) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", ratio);
  std::string s = buf;
  if (s.find('.') == std::string::npos) s += ".0";  // Python prints 1.0
  std::replace(s.begin(), s.end(), '.', '_');
  return "_x_" + s;
}

std::vector<ClipSource> scan_zeggs_release(const std::string& dir, const std::vector<double>& ratios,
                                           const std::string& info_csv, const std::string& transcripts_dir) {
  const fs::path root(dir), original = root / "original";
  DG_CHECK(fs::is_directory(original), "'", dir, "' is not a ZeroEGGS release folder (no original/)");
  const std::string info = info_csv.empty() ? (root / "info.csv").string() : info_csv;
  std::vector<ClipSource> out;
  for (const ZeggsTake& take : read_zeggs_info(info)) {
    const std::string stem = fs::path(take.anim_bvh).stem().string();
    for (double r : ratios) {
      ClipSource s;
      s.from_release = true;
      s.take = take;
      s.ratio = r;
      s.name = stem + ratio_suffix(r);
      s.split = take.validation ? "valid" : "train";
      s.bvh = (original / take.anim_bvh).string();
      s.wav = (original / take.audio_filename).string();
      s.speaker_csv = (original / fs::path(take.audio_filename).replace_extension(".csv")).string();
      if (!transcripts_dir.empty()) s.words = words_file_for(transcripts_dir, stem);
      out.push_back(std::move(s));
    }
  }
  return out;
}

int64_t filter_by_style(std::vector<ClipSource>& sources, StyleMapping& mapping) {
  for (ClipSource& s : sources) s.style = mapping.style_of(s.name);
  if (mapping.styles.empty()) {
    std::set<std::string> all;
    for (const ClipSource& s : sources)
      if (!s.style.empty()) all.insert(s.style);
    mapping.styles.assign(all.begin(), all.end());
  }
  const size_t before = sources.size();
  sources.erase(std::remove_if(sources.begin(), sources.end(),
                               [&](const ClipSource& s) { return mapping.index_of(s.style) < 0; }),
                sources.end());
  return static_cast<int64_t>(before - sources.size());
}

DG_NAMESPACE_END
