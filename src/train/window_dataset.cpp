#include "train/window_dataset.hpp"

#include <algorithm>
#include <cstring>
#include <map>

DG_NAMESPACE_BEGIN

DataLoading parse_data_loading(const std::string& name) {
  if (name == "auto") return DataLoading::Auto;
  if (name == "memory") return DataLoading::Memory;
  if (name == "stream") return DataLoading::Stream;
  DG_FAIL("unknown data loading '", name, "' (expected auto, memory or stream)");
}

AudioNormalization parse_audio_normalization(const std::string& name) {
  if (name == "none") return AudioNormalization::None;
  if (name == "zscore") return AudioNormalization::ZScore;
  DG_FAIL("unknown audio normalisation '", name, "' (expected none or zscore)");
}

DatasetHeader WindowDataset::read_header(const std::string& path) {
  H5File f(path, H5File::Mode::Read);
  return read_dataset_info(f).header;
}

WindowDataset::~WindowDataset() = default;

WindowDataset::WindowDataset(const std::string& path, const std::string& split, const std::vector<std::string>& styles,
                             int64_t window, bool text, DataLoading loading, AudioNormalization audio_norm)
    : window_(window), n_styles_(static_cast<int64_t>(styles.size())), text_(text) {
  auto file = std::make_unique<H5File>(path, H5File::Mode::Read);
  const H5File& f = *file;
  const DatasetInfo info = read_dataset_info(f);
  header_ = info.header;
  DG_CHECK(!text || header_.text_dim > 0, path, ": the model has a text path but the dataset has no text features");
  const std::string windows_path = "/windows/" + split;
  DG_CHECK(f.is_dataset(windows_path), path, ": no ", windows_path, " (the dataset has no '", split, "' split)");
  Shape wshape;
  const std::vector<int64_t> w = f.read_i64(windows_path, &wshape);
  DG_CHECK(wshape.ndim() == 2 && wshape[1] == 2, path, ":", windows_path, " must be (W, 2), got ", wshape.str());

  // Normalisation: (x − mean) / max(std, floor), in double.
  const int64_t D = header_.motion_dim, A = header_.audio_dim, V = header_.text_dim;
  // Per-window speech features were computed for the dataset's whole window.
  DG_CHECK(!header_.audio_windows || window == header_.windows.window, path, ": the speech features are per ",
           header_.windows.window, "-frame window (audio_windows), so the model's window (n_poses) must be ",
           header_.windows.window, ", not ", window);
  auto scaling = [&](const char* group, int64_t dim, const char* what) {
    DG_CHECK(f.exists(group), path, ": no ", group, " (the ", what, " statistics)");
    const NormStats stats = read_norm_stats(f, group);
    DG_CHECK(stats.dim() == dim && static_cast<int64_t>(stats.std.size()) == dim, path, ":", group, " must have ", dim,
             " values (the ", what, " width)");
    Scaling s;
    s.mean = stats.mean;
    for (double sd : stats.std) s.scale.push_back(std::max(sd, stats.std_floor));
    return s;
  };
  motion_scaling_ = scaling("/stats/motion", D, "motion");
  if (audio_norm == AudioNormalization::ZScore) audio_scaling_ = scaling("/stats/audio", A, "speech feature");

  // The clips the windows use: shapes and style checked here, whatever the loading.
  const std::vector<std::string>& names = info.clip_names;
  std::map<int64_t, int64_t> used;  // clip number in the file -> index in clips_
  std::vector<Window> windows;
  for (int64_t i = 0; i < wshape[0]; ++i) {
    const int64_t c = w[static_cast<size_t>(2 * i)], start = w[static_cast<size_t>(2 * i + 1)];
    DG_CHECK(c >= 0 && c < static_cast<int64_t>(names.size()), path, ":", windows_path, " row ", i, " names clip ", c,
             " of ", names.size());
    auto it = used.find(c);
    if (it == used.end()) {
      const std::string g = "/clips/" + names[static_cast<size_t>(c)];
      Clip clip;
      clip.name = names[static_cast<size_t>(c)];
      const Shape motion = f.shape_of(g + "/motion");  // (F, D)
      DG_CHECK(motion.ndim() == 2 && motion[1] == D, path, ":", g, "/motion must be (F, ", D, "), got ", motion.str());
      clip.frames = motion[0];
      const Shape audio = f.shape_of(g + "/audio");  // (F, A)
      DG_CHECK(audio.ndim() == 2 && audio[0] == clip.frames && audio[1] == A, path, ":", g, "/audio must be (",
               clip.frames, ", ", A, "), got ", audio.str());
      if (header_.audio_windows) {
        const Shape aw = f.shape_of(g + "/audio_windows");  // (n, window, A)
        const int64_t n = header_.windows.count(clip.frames);
        DG_CHECK(aw == Shape({n, window, A}), path, ":", g, "/audio_windows must be (", n, ", ", window, ", ", A,
                 "), got ", aw.str());
      }
      if (text_) {
        const Shape tx = f.shape_of(g + "/text");  // (F, V)
        DG_CHECK(tx.ndim() == 2 && tx[0] == clip.frames && tx[1] == V, path, ":", g, "/text must be (", clip.frames,
                 ", ", V, "), got ", tx.str());
      }
      const std::string style = f.attr_string(g, "style");
      const auto s = std::find(styles.begin(), styles.end(), style);
      DG_CHECK(s != styles.end(), path, ":", g, " has style '", style, "', which is not one of the model's styles");
      clip.style = s - styles.begin();
      const int64_t audio_rows = header_.audio_windows ? header_.windows.count(clip.frames) * window : clip.frames;
      clip_bytes_ += (clip.frames * (D + (text_ ? V : 0)) + audio_rows * A) * static_cast<int64_t>(sizeof(real));
      it = used.emplace(c, static_cast<int64_t>(clips_.size())).first;
      clips_.push_back(std::move(clip));
    }
    const Clip& clip = clips_[static_cast<size_t>(it->second)];
    DG_CHECK(start >= 0 && start + window <= clip.frames, path, ":", windows_path, " row ", i, ": window [", start, ", ",
             start + window, ") exceeds clip ", clip.name, " (", clip.frames, " frames)");
    if (header_.audio_windows)
      DG_CHECK(start % header_.windows.stride == 0 && start / header_.windows.stride < header_.windows.count(clip.frames),
               path, ":", windows_path, " row ", i, ": window start ", start, " of clip ", clip.name,
               " has no per-window speech features (starts are multiples of the stride ", header_.windows.stride, ")");
    windows.push_back({it->second, start});
  }
  windows_ = std::move(windows);

  const bool stream = loading == DataLoading::Stream || (loading == DataLoading::Auto && clip_bytes_ > kAutoMemoryBytes);
  if (stream) {
    file_ = std::move(file);
    return;
  }
  for (Clip& clip : clips_) {
    const std::string g = "/clips/" + clip.name;
    clip.motion = f.read(g + "/motion").to_vector();  // (F, D)
    motion_scaling_.apply(clip.motion.data(), clip.frames);
    if (header_.audio_windows) {
      clip.audio = f.read(g + "/audio_windows").to_vector();  // (n, M, A)
      audio_scaling_.apply(clip.audio.data(), static_cast<int64_t>(clip.audio.size()) / A);
    } else {
      clip.audio = f.read(g + "/audio").to_vector();  // (F, A)
      audio_scaling_.apply(clip.audio.data(), clip.frames);
    }
    if (text_) clip.text = f.read(g + "/text").to_vector();  // (F, V)
  }
}

void WindowDataset::Scaling::apply(real* rows, int64_t frames) const {
  const int64_t dim = static_cast<int64_t>(mean.size());
  for (int64_t t = 0; t < frames; ++t)
    for (int64_t d = 0; d < dim; ++d) {
      real& v = rows[t * dim + d];
      v = static_cast<real>((static_cast<double>(v) - mean[static_cast<size_t>(d)]) / scale[static_cast<size_t>(d)]);
    }
}

void WindowDataset::read_window(const Clip& c, int64_t start, real* motion, real* audio, real* text) const {
  const int64_t M = window_, D = header_.motion_dim, A = header_.audio_dim, V = header_.text_dim;
  // Per-window speech: window start/stride of the clip's /audio_windows; else rows of /audio.
  const int64_t audio_row = header_.audio_windows ? start / header_.windows.stride * M : start;
  if (!file_) {
    std::memcpy(motion, c.motion.data() + start * D, sizeof(real) * M * D);
    std::memcpy(audio, c.audio.data() + audio_row * A, sizeof(real) * M * A);
    if (text) std::memcpy(text, c.text.data() + start * V, sizeof(real) * M * V);
    return;
  }
  const std::string g = "/clips/" + c.name;
  const Tensor m = file_->read_rows(g + "/motion", start, M);  // (M, D)
  std::memcpy(motion, m.data(), sizeof(real) * M * D);
  motion_scaling_.apply(motion, M);
  const Tensor a = header_.audio_windows ? file_->read_rows(g + "/audio_windows", start / header_.windows.stride, 1)
                                         : file_->read_rows(g + "/audio", start, M);  // (1, M, A) or (M, A)
  std::memcpy(audio, a.data(), sizeof(real) * M * A);
  audio_scaling_.apply(audio, M);
  if (text) {
    const Tensor t = file_->read_rows(g + "/text", start, M);  // (M, V)
    std::memcpy(text, t.data(), sizeof(real) * M * V);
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
    read_window(c, w.start, b.motion.data() + i * M * D, b.audio.data() + i * M * A,
                text_ ? b.text.data() + i * M * V : nullptr);
    b.style[i * n_styles_ + c.style] = 1;
  }
  return b;
}

DG_NAMESPACE_END
