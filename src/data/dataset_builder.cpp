#include "data/dataset_builder.hpp"

#include <chrono>
#include <exception>
#include <memory>
#include <optional>

#include "tensor/error.hpp"
#include "tensor/h5.hpp"
#include "tensor/threads.hpp"
#include "tensor/timing.hpp"

DG_NAMESPACE_BEGIN

namespace {

struct Outcome {
  std::optional<PreparedClip> clip;
  std::string error;
};

std::unique_ptr<WordVectors> load_word_vectors(const std::vector<ClipSource>& sources, const DatasetBuildOptions& o) {
  if (o.word_vectors.empty()) return nullptr;
  std::vector<std::vector<TimedWord>> transcripts;
  if (o.word_vectors.size() < 4 || o.word_vectors.compare(o.word_vectors.size() - 4, 4, ".bin") != 0) {
    // A .vec file is streamed once for exactly the words the transcripts use. A transcript that
    // cannot be read here fails again, with its clip's name, when the clip is prepared.
    for (const ClipSource& s : sources) {
      try {
        transcripts.push_back(words_of(s, o.clip.textgrid_tier));
      } catch (const std::exception&) {
      }
    }
  }
  return open_word_vectors(o.word_vectors, vocabulary_of(transcripts), o.subword_vectors);
}

}  // namespace

DatasetBuildReport build_dataset(std::vector<ClipSource> sources, DatasetBuildOptions o, const std::string& output_path,
                                 const BuildProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  DatasetBuildReport report;
  report.filtered_by_style = filter_by_style(sources, o.styles);
  DG_CHECK(!sources.empty(), "no clips left after filtering by style (styles: ", o.styles.styles.size(), ")");
  for (const std::string& s : o.styles.styles) report.styles.push_back({s});

  const std::unique_ptr<WordVectors> vectors = load_word_vectors(sources, o);
  o.clip.words = vectors.get();
  const bool encoded = static_cast<bool>(o.encoder.encode);
  o.clip.external_encoder = encoded;

  write_h5_atomically(output_path, [&](H5File& file) {
    std::unique_ptr<DatasetWriter> writer;  // created with the first clip (its audio width)
    const size_t batch = static_cast<size_t>(std::max(1, num_threads()));
    size_t done = 0;
    for (size_t first = 0; first < sources.size(); first += batch) {
      const size_t n = std::min(batch, sources.size() - first);
      std::vector<Outcome> out(n);
      // One clip per thread; the feature code inside runs single-threaded in the team.
      parallel_for(static_cast<int64_t>(n), 1 << 20, [&](int64_t b, int64_t e) {
        for (int64_t i = b; i < e; ++i) {
          try {
            out[i].clip = prepare_clip(sources[first + i], o.clip, o.styles);
          } catch (const std::exception& ex) {
            out[i].error = ex.what();
          }
        }
      });
      // The speech encoder, one clip at a time with the whole team.
      for (size_t i = 0; i < n && encoded; ++i) {
        if (!out[i].clip) continue;
        try {
          o.encoder.encode(*out[i].clip);
          std::vector<float>().swap(out[i].clip->speech_16k);
        } catch (const std::exception& ex) {
          out[i].clip.reset();
          out[i].error = ex.what();
        }
      }
      for (size_t i = 0; i < n; ++i) {
        const ClipSource& s = sources[first + i];
        if (!out[i].clip) {
          DG_CHECK(!o.strict, "clip ", s.name, " failed (--strict): ", out[i].error);
          report.failures.emplace_back(s.name, out[i].error);
        } else {
          const PreparedClip& c = *out[i].clip;
          if (!writer) {
            DatasetHeader h;
            h.fps = o.clip.fps;
            h.windows = o.windows;
            h.motion_dim = c.motion.cols();
            h.audio_dim = c.audio.cols();
            h.text_dim = vectors ? vectors->dim() : 0;
            h.audio_feature = o.clip.precomputed_dir.empty() && !encoded ? "zeggs-logmel81" : "precomputed";
            h.audio_windows = encoded && o.encoder.audio_windows;
            if (encoded) h.wavlm = o.encoder.wavlm;
            h.styles = o.styles.styles;
            h.config_yaml = o.config_yaml;
            writer = std::make_unique<DatasetWriter>(file, h);
          }
          try {
            writer->check(c);
          } catch (const Error& e) {
            DG_CHECK(!o.strict, "clip ", s.name, " failed (--strict): ", e.what());
            report.failures.emplace_back(s.name, e.what());
            continue;
          }
          writer->add(c);  // a failure here is the output's (a full disk): stop
          StyleSummary& st = report.styles[c.style_index];
          const int64_t w = o.windows.count(c.frames());
          (c.split == "train" ? st.train_clips : st.valid_clips) += 1;
          (c.split == "train" ? st.train_windows : st.valid_windows) += w;
          st.minutes += c.frames() / o.clip.fps / 60.0;
          report.clips += 1;
          report.source_seconds += c.source_seconds;
        }
        if (progress) progress(++done, sources.size(), s.name);
      }
    }
    DG_CHECK(writer, "every clip failed; the first: ", report.failures.empty() ? "" : report.failures[0].first, ": ",
             report.failures.empty() ? "" : report.failures[0].second);
    writer->finish();
  });
  report.wall_seconds = seconds_since(t0);
  return report;
}

DG_NAMESPACE_END
