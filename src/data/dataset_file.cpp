#include "data/dataset_file.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "tensor/error.hpp"
#include "tensor/h5.hpp"

DG_NAMESPACE_BEGIN

namespace {

Tensor to_float_tensor(const FeatureMatrix& m, const std::string& name) {
  std::vector<real> v(m.data(), m.data() + m.size());
  return Tensor::from(Shape{m.rows(), m.cols()}, v, name);
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  return out;
}

}  // namespace

const std::vector<std::string>& zeggs_emotions() {
  static const std::vector<std::string> e = {"Happy", "Sad", "Neutral", "Old", "Angry", "Relaxed"};
  return e;
}

int64_t WindowSpec::count(int64_t frames) const {
  DG_CHECK(window > 0 && stride > 0, "window and stride must be positive (", window, ", ", stride, ")");
  return frames < window ? 0 : (frames - window) / stride;
}

DatasetWriter::DatasetWriter(H5File& file, DatasetHeader header)
    : file_(file), header_(std::move(header)), motion_stats_(header_.motion_dim), audio_stats_(header_.audio_dim) {
  DG_CHECK(header_.motion_dim > 0 && header_.audio_dim > 0, "dataset: motion and audio widths must be positive");
  H5File& f = file_;
  f.set_attr("/", "format", std::string(kDatasetFormat));
  f.set_attr("/", "version", kDatasetVersion);
  f.set_attr("/", "fps", header_.fps);
  f.set_attr("/", "window", header_.windows.window);
  f.set_attr("/", "stride", header_.windows.stride);
  f.set_attr("/", "motion_dim", header_.motion_dim);
  f.set_attr("/", "audio_dim", header_.audio_dim);
  f.set_attr("/", "text_dim", header_.text_dim);
  f.set_attr("/", "audio_feature", header_.audio_feature);
  f.set_attr("/", "styles", join(header_.styles));
  f.set_attr("/", "config", header_.config_yaml);
  if (header_.audio_windows) f.set_attr("/", "audio_windows", int64_t{1});
  if (!header_.wavlm.empty()) {
    f.set_attr("/", "wavlm_mode", header_.wavlm.mode);
    f.set_attr("/", "wavlm_sha256", header_.wavlm.sha256);
    f.set_attr("/", "wavlm_file", header_.wavlm.file);
  }
  f.create_group("/clips");
}

void DatasetWriter::check(const PreparedClip& clip) const {
  const std::string where = "clip " + clip.name;
  const int64_t F = clip.frames();
  DG_CHECK(F > 0, where, ": no frames");
  DG_CHECK(clip.motion.cols() == header_.motion_dim, where, ": motion width ", clip.motion.cols(), ", expected ",
           header_.motion_dim);
  DG_CHECK(clip.audio.rows() == F && clip.audio.cols() == header_.audio_dim, where, ": audio is (", clip.audio.rows(),
           ", ", clip.audio.cols(), "), expected (", F, ", ", header_.audio_dim, ")");
  if (header_.audio_windows) {
    const int64_t n = header_.windows.count(F) * header_.windows.window;
    DG_CHECK(clip.audio_windows.rows() == n && clip.audio_windows.cols() == header_.audio_dim, where,
             ": per-window audio is (", clip.audio_windows.rows(), ", ", clip.audio_windows.cols(), "), expected (", n,
             ", ", header_.audio_dim, ")");
  }
  DG_CHECK(header_.text_dim == 0 || (clip.text.rows() == F && clip.text.cols() == header_.text_dim), where,
           ": text is (", clip.text.rows(), ", ", clip.text.cols(), "), expected (", F, ", ", header_.text_dim, ")");
  DG_CHECK(clip.split == "train" || clip.split == "valid", where, ": split must be train or valid, got '", clip.split, "'");
  DG_CHECK(clip.style_index >= 0 && clip.style_index < static_cast<int>(header_.styles.size()), where,
           ": style index ", clip.style_index, " outside the ", header_.styles.size(), " styles");
  DG_CHECK(clip.name.find('/') == std::string::npos && !clip.name.empty(), where, ": bad clip name");
  DG_CHECK(std::find(names_.begin(), names_.end(), clip.name) == names_.end(), where, ": duplicate clip name");
  if (have_skeleton_)
    DG_CHECK(clip.skeleton.names == skeleton_.names && clip.skeleton.parents == skeleton_.parents, where,
             ": its skeleton differs from the first clip's");
  // NaN or inf in a feature would make the statistics and then every training loss NaN.
  const auto check_finite = [&](const FeatureMatrix& m, const char* key) {
    for (int64_t t = 0; t < m.rows(); ++t)
      for (int64_t c = 0; c < m.cols(); ++c)
        DG_CHECK(std::isfinite(m(t, c)), where, " (", clip.source.empty() ? std::string("no source") : clip.source,
                 "): /clips/", clip.name, "/", key, " would hold ", m(t, c), " at frame ", t, ", dimension ", c);
  };
  check_finite(clip.motion, "motion");
  check_finite(clip.audio, "audio");
  check_finite(clip.text, "text");
  check_finite(clip.audio_windows, "audio_windows");
}

void DatasetWriter::add(const PreparedClip& clip) {
  check(clip);
  if (!have_skeleton_) {
    skeleton_ = clip.skeleton;
    have_skeleton_ = true;
  }
  const int64_t F = clip.frames();
  const std::string g = "/clips/" + clip.name;
  file_.create_group(g);
  file_.write(g + "/motion", to_float_tensor(clip.motion, g + "/motion"));
  file_.write(g + "/audio", to_float_tensor(clip.audio, g + "/audio"));
  if (header_.text_dim > 0) file_.write(g + "/text", to_float_tensor(clip.text, g + "/text"));
  if (header_.audio_windows) {
    std::vector<real> v(clip.audio_windows.data(), clip.audio_windows.data() + clip.audio_windows.size());
    const int64_t M = header_.windows.window;
    file_.write(g + "/audio_windows", Tensor::from(Shape{clip.audio_windows.rows() / M, M, header_.audio_dim}, v,
                                                   g + "/audio_windows"));  // (n, window, A)
  }
  file_.set_attr(g, "style", clip.style);
  file_.set_attr(g, "style_index", static_cast<int64_t>(clip.style_index));
  file_.set_attr(g, "split", clip.split);
  file_.set_attr(g, "source", clip.source);
  file_.set_attr(g, "frames", F);

  const int64_t index = static_cast<int64_t>(names_.size());
  names_.push_back(clip.name);
  std::vector<int64_t>& w = clip.split == "train" ? train_windows_ : valid_windows_;
  for (int64_t k = 0; k < header_.windows.count(F); ++k) w.push_back(index), w.push_back(k * header_.windows.stride);
  if (clip.split == "train") {
    motion_stats_.add(clip.motion.data(), F);
    audio_stats_.add(clip.audio.data(), F);
  }
}

int64_t DatasetWriter::windows(const std::string& split) const {
  return static_cast<int64_t>((split == "train" ? train_windows_ : valid_windows_).size() / 2);
}

void DatasetWriter::finish() {
  DG_CHECK(motion_stats_.frames() > 0, "no training clips: nothing to compute statistics from");
  file_.write_strings("/clip_names", names_);
  file_.write_i64("/windows/train", train_windows_, {windows("train"), 2});
  file_.write_i64("/windows/valid", valid_windows_, {windows("valid"), 2});
  write_norm_stats(file_, "/stats/motion", motion_stats_.finish());
  write_norm_stats(file_, "/stats/audio", audio_stats_.finish());
  write_skeleton(file_, "/skeleton", skeleton_);
}

DatasetInfo read_dataset_info(const H5File& f) {
  DG_CHECK(f.has_attr("/", "format") && f.attr_string("/", "format") == kDatasetFormat, f.filename(),
           " is not a deepgesture dataset");
  DG_CHECK(f.attr_int("/", "version") == kDatasetVersion, f.filename(), ": dataset version ", f.attr_int("/", "version"),
           " is not supported (expected ", kDatasetVersion, ")");
  DatasetInfo info;
  DatasetHeader& h = info.header;
  h.fps = f.attr_double("/", "fps");
  h.windows.window = f.attr_int("/", "window");
  h.windows.stride = f.attr_int("/", "stride");
  h.motion_dim = f.attr_int("/", "motion_dim");
  h.audio_dim = f.attr_int("/", "audio_dim");
  h.text_dim = f.attr_int("/", "text_dim");
  h.audio_feature = f.attr_string("/", "audio_feature");
  h.styles = split_commas(f.attr_string("/", "styles"));
  h.config_yaml = f.attr_string("/", "config");
  h.audio_windows = f.has_attr("/", "audio_windows") && f.attr_int("/", "audio_windows") == 1;
  if (f.has_attr("/", "wavlm_mode")) {
    h.wavlm.mode = f.attr_string("/", "wavlm_mode");
    h.wavlm.sha256 = f.has_attr("/", "wavlm_sha256") ? f.attr_string("/", "wavlm_sha256") : "";
    h.wavlm.file = f.has_attr("/", "wavlm_file") ? f.attr_string("/", "wavlm_file") : "";
  }
  const auto attr = [&](const char* name) { return f.filename() + ": attribute '" + name + "'"; };
  DG_CHECK(std::isfinite(h.fps) && h.fps > 0 && h.fps <= 1000, attr("fps"), " is ", h.fps,
           " (expected a frame rate in (0, 1000])");
  DG_CHECK(h.windows.window > 0 && h.windows.stride > 0, attr("window"), " and 'stride' must be positive (",
           h.windows.window, ", ", h.windows.stride, ")");
  DG_CHECK(h.motion_dim > 0 && h.motion_dim <= (1 << 20), attr("motion_dim"), " is ", h.motion_dim);
  DG_CHECK(h.audio_dim > 0 && h.audio_dim <= (1 << 20), attr("audio_dim"), " is ", h.audio_dim);
  DG_CHECK(h.text_dim >= 0 && h.text_dim <= (1 << 20), attr("text_dim"), " is ", h.text_dim);
  DG_CHECK(!h.styles.empty(), attr("styles"), " is empty");
  info.clip_names = f.read_strings("/clip_names");
  for (const char* split : {"/windows/train", "/windows/valid"}) {
    const Shape s = f.shape_of(split);
    DG_CHECK(s.ndim() == 2 && s[1] == 2, f.filename(), ":", split, " has shape ", s.str(), ", expected (n, 2)");
  }
  info.train_windows = f.shape_of("/windows/train")[0];
  info.valid_windows = f.shape_of("/windows/valid")[0];
  return info;
}

DG_NAMESPACE_END
