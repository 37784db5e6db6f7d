#include "window_dataset.hpp"

#include <algorithm>
#include <cstring>
#include <map>

#include "tensor/h5.hpp"

namespace dg {

namespace {
std::vector<real> to_vector(const Tensor& t) { return t.to_vector(); }
}  // namespace

DatasetInfo WindowDataset::read_info(const std::string& path) {
  H5File f(path, H5File::Mode::Read);
  DG_CHECK(f.exists("/clips") && f.exists("/windows") && f.is_dataset("/stats/mean"), path,
           ": not a dg-prepare dataset (needs /clips, /windows and /stats)");
  const auto clips = f.children("/clips");
  DG_CHECK(!clips.empty(), path, ": the dataset has no clips");
  DatasetInfo info;
  const std::string first = "/clips/" + clips.front();
  info.motion_dim = f.shape_of(first + "/motion")[1];
  info.audio_dim = f.shape_of(first + "/audio")[1];
  info.text_dim = f.is_dataset(first + "/text") ? f.shape_of(first + "/text")[1] : 0;
  info.window = f.has_attr("/", "window") ? f.attr_int("/", "window") : 0;
  info.audio_feature = f.has_attr("/", "audio_feature") ? f.attr_string("/", "audio_feature") : "";
  return info;
}

WindowDataset::WindowDataset(const std::string& path, const std::string& split, const std::vector<std::string>& styles,
                             int64_t window, bool text)
    : window_(window), n_styles_(static_cast<int64_t>(styles.size())), text_(text) {
  info_ = read_info(path);
  H5File f(path, H5File::Mode::Read);
  DG_CHECK(!text || info_.text_dim > 0, path, ": the model has a text path but the dataset has no text features");
  const std::string windows_path = "/windows/" + split;
  DG_CHECK(f.is_dataset(windows_path), path, ": no ", windows_path, " (the dataset has no '", split, "' split)");
  Shape wshape;
  const std::vector<int64_t> w = f.read_i64(windows_path, &wshape);
  DG_CHECK(wshape.ndim() == 2 && wshape[1] == 2, path, ":", windows_path, " must be (W, 2), got ", wshape.str());

  // Normalisation, applied once at load: (x − mean) / max(std, 0.01), in double.
  Shape sshape;
  const std::vector<double> mean = f.read_f64("/stats/mean", &sshape), stdev = f.read_f64("/stats/std");
  const int64_t D = info_.motion_dim;
  DG_CHECK(static_cast<int64_t>(mean.size()) == D && static_cast<int64_t>(stdev.size()) == D, path,
           ": /stats/mean and /stats/std must have ", D, " values (the motion width)");

  const auto names = f.children("/clips");
  std::map<int64_t, int64_t> loaded;  // clip number in the file -> index in clips_
  for (int64_t i = 0; i < wshape[0]; ++i) {
    const int64_t c = w[static_cast<size_t>(2 * i)], start = w[static_cast<size_t>(2 * i + 1)];
    DG_CHECK(c >= 0 && c < static_cast<int64_t>(names.size()), path, ":", windows_path, " row ", i, " names clip ", c,
             " of ", names.size());
    auto it = loaded.find(c);
    if (it == loaded.end()) {
      const std::string g = "/clips/" + names[static_cast<size_t>(c)];
      Clip clip;
      clip.name = names[static_cast<size_t>(c)];
      const Tensor motion = f.read(g + "/motion");  // (F, D)
      DG_CHECK(motion.ndim() == 2 && motion.dim(1) == D, path, ":", g, "/motion must be (F, ", D, "), got ",
               motion.shape().str());
      clip.frames = motion.dim(0);
      clip.motion = to_vector(motion);
      for (int64_t t = 0; t < clip.frames; ++t)
        for (int64_t d = 0; d < D; ++d) {
          real& v = clip.motion[static_cast<size_t>(t * D + d)];
          v = static_cast<real>((static_cast<double>(v) - mean[static_cast<size_t>(d)]) /
                                std::max(stdev[static_cast<size_t>(d)], 0.01));
        }
      const Tensor audio = f.read(g + "/audio");  // (F, A)
      DG_CHECK(audio.ndim() == 2 && audio.dim(0) == clip.frames && audio.dim(1) == info_.audio_dim, path, ":", g,
               "/audio must be (", clip.frames, ", ", info_.audio_dim, "), got ", audio.shape().str());
      clip.audio = to_vector(audio);
      if (text_) {
        const Tensor tx = f.read(g + "/text");  // (F, V)
        DG_CHECK(tx.ndim() == 2 && tx.dim(0) == clip.frames && tx.dim(1) == info_.text_dim, path, ":", g,
                 "/text must be (", clip.frames, ", ", info_.text_dim, "), got ", tx.shape().str());
        clip.text = to_vector(tx);
      }
      const std::string style = f.attr_string(g, "style");
      const auto s = std::find(styles.begin(), styles.end(), style);
      DG_CHECK(s != styles.end(), path, ":", g, " has style '", style, "', which is not one of the model's styles");
      clip.style = s - styles.begin();
      it = loaded.emplace(c, static_cast<int64_t>(clips_.size())).first;
      clips_.push_back(std::move(clip));
    }
    const Clip& clip = clips_[static_cast<size_t>(it->second)];
    DG_CHECK(start >= 0 && start + window <= clip.frames, path, ":", windows_path, " row ", i, ": window [", start, ", ",
             start + window, ") exceeds clip ", clip.name, " (", clip.frames, " frames)");
    windows_.push_back({it->second, start});
  }
}

TrainBatch WindowDataset::batch(const std::vector<int64_t>& ids) const {
  const int64_t B = static_cast<int64_t>(ids.size()), M = window_, D = info_.motion_dim, A = info_.audio_dim,
                V = info_.text_dim;
  TrainBatch b;
  b.motion = Tensor::empty({B, M, D}, "motion");  // (B, M, D)
  b.audio = Tensor::empty({B, M, A}, "audio");    // (B, M, A)
  b.style = Tensor::zeros({B, n_styles_}, "style");  // (B, S) one-hot
  if (text_) b.text = Tensor::empty({B, M, V}, "text");  // (B, M, V)
  for (int64_t i = 0; i < B; ++i) {
    const int64_t id = ids[static_cast<size_t>(i)];
    DG_CHECK(id >= 0 && id < size(), "window ", id, " outside the split's ", size());
    const Window& w = windows_[static_cast<size_t>(id)];
    const Clip& c = clips_[static_cast<size_t>(w.clip)];
    std::memcpy(b.motion.data() + i * M * D, c.motion.data() + w.start * D, sizeof(real) * M * D);
    std::memcpy(b.audio.data() + i * M * A, c.audio.data() + w.start * A, sizeof(real) * M * A);
    if (text_) std::memcpy(b.text.data() + i * M * V, c.text.data() + w.start * V, sizeof(real) * M * V);
    b.style[i * n_styles_ + c.style] = 1;
  }
  return b;
}

}  // namespace dg
