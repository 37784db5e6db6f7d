#include "eval_dataset.hpp"

#include <stdlib.h>

#include <cctype>
#include <cmath>
#include <filesystem>

#include "data/motion_inverse.hpp"
#include "tensor/error.hpp"
#include "tensor/npy.hpp"

namespace dg {

namespace fs = std::filesystem;

namespace {
constexpr int kUpsample = 3;  // 20 -> 60 fps, as dg-sample

std::string lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}
}  // namespace

EvalDataset::EvalDataset(const std::string& path, const SamplingModel& m) : path_(path), model_(m) {
  DG_CHECK(fs::exists(path), path, ": no such dataset");
  file_ = std::make_unique<H5File>(path, H5File::Mode::Read);
  info_ = read_dataset_info(*file_);
  const DatasetHeader& h = info_.header;
  const DenoiserConfig& cfg = m.config();
  DG_CHECK(h.motion_dim == cfg.motion_dim, path, ": ", h.motion_dim, "-d motion, but ", m.path, " makes ",
           cfg.motion_dim, "-d");
  DG_CHECK(h.audio_dim == cfg.audio_dim, path, ": ", h.audio_dim, "-d speech features, but ", m.path, " takes ",
           cfg.audio_dim, "-d");
  DG_CHECK(std::abs(h.fps - 20) < 1e-9, path, ": stored at ", h.fps, " fps; the models work at 20");
}

std::vector<StoredClip> EvalDataset::clips(const std::string& split) const {
  std::vector<StoredClip> out;
  for (const std::string& name : info_.clip_names) {
    const std::string g = "/clips/" + name;
    DG_CHECK(file_->exists(g), path_, ":", g, ": the clip listed in /clip_names is missing");
    StoredClip c;
    c.name = name;
    c.split = file_->attr_string(g, "split");
    if (c.split != split) continue;
    c.style = file_->attr_string(g, "style");
    c.source = file_->has_attr(g, "source") ? file_->attr_string(g, "source") : "";
    c.frames = file_->attr_int(g, "frames");
    out.push_back(std::move(c));
  }
  return out;
}

int EvalDataset::emotion_of(const StoredClip& c) const {
  const auto& styles = model_.config().styles;
  for (size_t e = 0; e < styles.size(); ++e)
    if (lower(styles[e]) == lower(c.style)) return static_cast<int>(e);
  return -1;
}

Bvh EvalDataset::truth_bvh(const StoredClip& c, const SampleSettings& s) const {
  Shape shape;
  MotionFeatures feat;
  feat.values = file_->read_f64("/clips/" + c.name + "/motion", &shape);
  DG_CHECK(shape.ndim() == 2 && shape[1] == model_.config().motion_dim, path_, ":/clips/", c.name,
           "/motion: not (frames, ", model_.config().motion_dim, ")");
  feat.frames = shape[0];
  feat.dim = static_cast<int>(shape[1]);
  feat.fps = info_.header.fps;
  feat.dt = 1.0 / info_.header.fps;
  InverseOptions inv;
  inv.smooth = false;  // the recording as it is
  inv.upsample = parse_upsample(s.upsample);
  inv.upsample_factor = kUpsample;
  Bvh bvh = features_to_bvh(feat, model_.skeleton, inv);
  bvh.source = path_ + ":" + c.name;
  return bvh;
}

std::vector<double> EvalDataset::speech(const StoredClip& c, Shape* shape) const {
  return file_->read_f64("/clips/" + c.name + "/audio", shape);
}

void EvalDataset::write_speech_npy(const StoredClip& c, const std::string& path) const {
  Shape shape;
  const std::vector<double> a = speech(c, &shape);
  write_npy(path, shape, a);
}

std::string EvalDataset::waveform(const StoredClip& c) const {
  if (c.source.size() < 4 || c.source.substr(c.source.size() - 4) != ".bvh") return "";
  const fs::path wav = fs::path(c.source).replace_extension(".wav");
  if (fs::exists(wav)) return wav.string();
  if (wav.is_relative()) {
    const fs::path beside = fs::path(path_).parent_path() / wav;
    if (fs::exists(beside)) return beside.string();
  }
  return "";
}

ScratchFolder::ScratchFolder(const std::string& dir) {
  if (!dir.empty()) {
    fs::create_directories(dir);
    path_ = dir;
    return;
  }
  std::string tmpl = (fs::temp_directory_path() / "dg-eval-XXXXXX").string();
  DG_CHECK(mkdtemp(tmpl.data()) != nullptr, "cannot create a temporary folder in ", fs::temp_directory_path().string());
  path_ = tmpl;
  owned_ = true;
}

ScratchFolder::~ScratchFolder() {
  std::error_code ec;
  if (owned_) fs::remove_all(path_, ec);
}

}  // namespace dg
