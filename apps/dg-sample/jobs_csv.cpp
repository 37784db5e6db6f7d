#include "jobs_csv.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

#include "cli.hpp"
#include "tensor/error.hpp"

namespace dg {

namespace {

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

std::vector<std::string> split_csv_line(const std::string& line, const std::string& where) {
  std::vector<std::string> fields;
  std::string cur;
  bool quoted = false, was_quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cur += '"', ++i;
      else if (c == '"') quoted = false;
      else cur += c;
    } else if (c == '"' && trim(cur).empty()) {
      quoted = was_quoted = true;
      cur.clear();
    } else if (c == ',') {
      fields.push_back(was_quoted ? cur : trim(cur));
      cur.clear();
      was_quoted = false;
    } else {
      cur += c;
    }
  }
  DG_CHECK(!quoted, where, ": unterminated quote");
  fields.push_back(was_quoted ? cur : trim(cur));
  return fields;
}

double parse_number(const std::string& text, const std::string& where, const std::string& column) {
  double v = 0;
  DG_CHECK(cli::parse_number(text, v), where, ": column '", column, "' must be a number, got '", text, "'");
  return v;
}

}  // namespace

std::vector<SampleJob> read_jobs_csv(const std::string& path, uint64_t default_seed) {
  std::ifstream in(path);
  DG_CHECK(in, path, ": cannot open the job list");
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  auto resolve = [&](const std::string& p) {
    if (p.empty() || std::filesystem::path(p).is_absolute()) return p;
    return (dir / p).lexically_normal().string();
  };
  static const std::vector<std::string> known = {"audio", "emotion", "out", "words", "emotion2",
                                                 "mix", "intensity", "seed", "features_out"};
  std::map<std::string, size_t> col;
  std::vector<SampleJob> jobs;
  std::string line;
  for (int64_t lineno = 1; std::getline(in, line); ++lineno) {
    const std::string where = path + ":" + std::to_string(lineno);
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<std::string> f = split_csv_line(line, where);
    if (col.empty()) {
      for (size_t i = 0; i < f.size(); ++i) {
        DG_CHECK(std::find(known.begin(), known.end(), f[i]) != known.end(), where, ": unknown column '", f[i],
                 "' (columns: audio, emotion, out, words, emotion2, mix, intensity, seed, features_out)");
        DG_CHECK(!col.count(f[i]), where, ": column '", f[i], "' appears twice");
        col[f[i]] = i;
      }
      for (const char* req : {"audio", "emotion", "out"})
        DG_CHECK(col.count(req), where, ": the header lacks the required column '", req, "'");
      continue;
    }
    DG_CHECK(f.size() == col.size(), where, ": ", f.size(), " fields for ", col.size(), " columns");
    auto get = [&](const char* name) { return col.count(name) ? f[col[name]] : std::string(); };
    SampleJob j;
    j.audio = resolve(get("audio"));
    j.emotion = get("emotion");
    j.out = resolve(get("out"));
    DG_CHECK(!j.audio.empty() && !j.emotion.empty() && !j.out.empty(), where, ": audio, emotion and out must be given");
    j.words = resolve(get("words"));
    j.emotion2 = get("emotion2");
    j.features_out = resolve(get("features_out"));
    j.where = where;
    DG_CHECK(get("mix").empty() || !j.emotion2.empty(), where, ": 'mix' needs an 'emotion2' to mix with");
    j.mix = get("mix").empty() ? 0.5 : parse_number(get("mix"), where, "mix");
    DG_CHECK(j.mix >= 0 && j.mix <= 1, where, ": 'mix' must be in [0, 1], got ", j.mix);
    j.intensity = get("intensity").empty() ? 1.0 : parse_number(get("intensity"), where, "intensity");
    if (get("seed").empty()) {
      j.seed = default_seed;
    } else {
      const double s = parse_number(get("seed"), where, "seed");
      DG_CHECK(s >= 0 && s == static_cast<double>(static_cast<uint64_t>(s)), where, ": seed must be a whole number >= 0");
      j.seed = static_cast<uint64_t>(s);
    }
    jobs.push_back(std::move(j));
  }
  DG_CHECK(!col.empty(), path, ": empty job list (expected a header row: audio,emotion,out,...)");
  DG_CHECK(!jobs.empty(), path, ": the job list has a header but no jobs");
  return jobs;
}

}  // namespace dg
