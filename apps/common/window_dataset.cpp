#include "window_dataset.hpp"

#include <algorithm>
#include <cstring>
#include <map>

#include "tensor/h5.hpp"

namespace dg {

namespace {
std::vector<real> to_vector(const Tensor& t) { return t.to_vector(); }
}  // namespace

DatasetHeader WindowDataset::read_header(const std::string& path) {
  H5File f(path, H5File::Mode::Read);
  return read_dataset_info(f).header;
}

WindowDataset::WindowDataset(const std::string& path, const std::string& split, const std::vector<std::string>& styles,
                             int64_t window, bool text)
    : window_(window), n_styles_(static_cast<int64_t>(styles.size())), text_(text) {
  H5File f(path, H5File::Mode::Read);
  const DatasetInfo info = read_dataset_info(f);
  header_ = info.header;
  DG_CHECK(!text || header_.text_dim > 0, path, ": the model has a text path but the dataset has no text features");
  const std::string windows_path = "/windows/" + split;
  DG_CHECK(f.is_dataset(windows_path), path, ": no ", windows_path, " (the dataset has no '", split, "' split)");
  Shape wshape;
  const std::vector<int64_t> w = f.read_i64(windows_path, &wshape);
  DG_CHECK(wshape.ndim() == 2 && wshape[1] == 2, path, ":", windows_path, " must be (W, 2), got ", wshape.str());

  // Normalisation, applied once at load: (x − mean) / max(std, floor), in double.
  const NormStats stats = read_norm_stats(f, "/stats/motion");
  const int64_t D = header_.motion_dim;
  DG_CHECK(static_cast<int64_t>(stats.mean.size()) == D && static_cast<int64_t>(stats.std.size()) == D, path,
           ": /stats/motion must have ", D, " values (the motion width)");
  const std::vector<double>& mean = stats.mean;
  std::vector<double> scale(static_cast<size_t>(D));
  for (int64_t d = 0; d < D; ++d) scale[static_cast<size_t>(d)] = std::max(stats.std[static_cast<size_t>(d)], stats.std_floor);

  const std::vector<std::string>& names = info.clip_names;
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
          v = static_cast<real>((static_cast<double>(v) - mean[static_cast<size_t>(d)]) / scale[static_cast<size_t>(d)]);
        }
      const Tensor audio = f.read(g + "/audio");  // (F, A)
      DG_CHECK(audio.ndim() == 2 && audio.dim(0) == clip.frames && audio.dim(1) == header_.audio_dim, path, ":", g,
               "/audio must be (", clip.frames, ", ", header_.audio_dim, "), got ", audio.shape().str());
      clip.audio = to_vector(audio);
      if (text_) {
        const Tensor tx = f.read(g + "/text");  // (F, V)
        DG_CHECK(tx.ndim() == 2 && tx.dim(0) == clip.frames && tx.dim(1) == header_.text_dim, path, ":", g,
                 "/text must be (", clip.frames, ", ", header_.text_dim, "), got ", tx.shape().str());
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
  const int64_t B = static_cast<int64_t>(ids.size()), M = window_, D = header_.motion_dim, A = header_.audio_dim,
                V = header_.text_dim;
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
