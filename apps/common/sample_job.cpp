#include "sample_job.hpp"

#include "diffusion/gaussian.hpp"
#include "wavlm_speech.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "data/csv_matrix.hpp"
#include "data/motion_inverse.hpp"
#include "data/precomputed_features.hpp"
#include "data/speech_feature.hpp"
#include "data/speech_input.hpp"
#include "data/word_timings.hpp"
#include "data/word_vectors.hpp"
#include "nn/wavlm_windows.hpp"
#include "tensor/error.hpp"
#include "tensor/npy.hpp"
#include "tensor/timing.hpp"

namespace dg {

namespace {

constexpr double kMotionFps = 20;   // the model's frame rate
constexpr int kUpsample = 3;        // 20 -> 60 fps BVH output
constexpr double kWordSlackS = 0.05;  // aligners round the last word's end to their frame grid

struct Speech {
  FeatureMatrix features;  // (n, A) at 20 fps; for a DSG-windows WavLM model filled by dsg_clip_speech
  double seconds = 0;
  // A model trained on DSG's WavLM windows: the 16 kHz speech, whose per-clip features are made
  // once the clip count is known (dsg_clip_speech).
  const WavLM* wavlm = nullptr;
  std::vector<real> wave;
  int64_t frames() const { return wavlm ? std::max<int64_t>(1, static_cast<int64_t>(std::floor(seconds * 20 + 1e-9))) : features.rows(); }
};

std::string extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// The frame rate of precomputed speech features: --audio-fps, else the rate the training set's
// features had (recorded in the checkpoint), else 20 for built-in-feature models, 50 otherwise.
double speech_feature_fps(const SamplingModel& m, const SampleSettings& s) {
  if (s.audio_fps > 0) return s.audio_fps;
  if (m.speech == SpeechSource::BuiltIn) return kMotionFps;
  return m.audio_fps > 0 ? m.audio_fps : 50.0;
}

// An output path whose folder exists and can be written, with one of `extensions`.
void check_output(const std::string& path, const std::string& option, const std::vector<std::string>& extensions) {
  std::string list;
  for (const std::string& e : extensions) list += (list.empty() ? "" : " or ") + e;
  DG_CHECK(std::find(extensions.begin(), extensions.end(), extension(path)) != extensions.end(), option, " ", path,
           ": the file name must end in ", list);
  const std::filesystem::path dir = std::filesystem::path(path).parent_path().empty()
                                        ? std::filesystem::path(".")
                                        : std::filesystem::path(path).parent_path();
  std::error_code ec;
  DG_CHECK(std::filesystem::is_directory(dir, ec), option, " ", path, ": the folder ", dir.string(),
           " does not exist (create it first)");
  DG_CHECK(::access(dir.c_str(), W_OK) == 0, option, " ", path, ": the folder ", dir.string(), " is not writable");
  DG_CHECK(!std::filesystem::is_directory(path, ec), option, " ", path, " is a folder; give a file name");
}

// What the checkpoint says about the WavLM file its features came from, for messages.
std::string trained_wavlm(const SamplingModel& m) {
  std::string w = m.wavlm_file.empty() ? std::string("a WavLM file") : m.wavlm_file;
  if (!m.wavlm_sha256.empty()) w += " (SHA-256 " + m.wavlm_sha256 + ")";
  return w;
}

// The WavLM file given with --wavlm, loaded once, checked against the checkpoint's record: a
// missing or different file is an error naming both.
const WavLM& checked_wavlm(const SamplingModel& m, const std::string& wavlm_path, Precision precision) {
  DG_CHECK(m.wavlm_features() || m.audio_feature == "precomputed", m.path, " was trained on '", m.audio_feature,
           "' speech features, not WavLM's; --wavlm does not apply");
  DG_CHECK(std::filesystem::is_regular_file(wavlm_path), "--wavlm ", wavlm_path, ": no such file; ", m.path,
           " was trained on the features of ", trained_wavlm(m));
  const WavLM& wavlm = cached_wavlm(wavlm_path, precision);
  DG_CHECK(m.wavlm_sha256.empty() || m.wavlm_sha256 == wavlm.sha256(), m.path, " was trained on the features of ",
           trained_wavlm(m), ", but --wavlm ", wavlm_path, " has SHA-256 ", wavlm.sha256(),
           ": give the WavLM file the training set was built with");
  DG_CHECK(wavlm.config().encoder_embed_dim == m.config().audio_dim, wavlm_path, " gives ",
           wavlm.config().encoder_embed_dim, "-d features, but ", m.path, " takes ", m.config().audio_dim, "-d input");
  if (!m.wavlm_features())
    std::fprintf(stderr, "dg-sample: note: %s records no WavLM file for its precomputed features; using %s unchecked\n",
                 m.path.c_str(), wavlm_path.c_str());
  return wavlm;
}

// A WavLM model's features from the sound file, computed here with the checked WavLM file:
// whole file at 50 fps (wavlm_mode whole, or not recorded), or DSG's windows (dsg-windows).
Speech wavlm_speech(const SamplingModel& m, const std::string& path, const std::string& wavlm_path,
                    Precision precision) {
  const WavLM& wavlm = checked_wavlm(m, wavlm_path, precision);
  SpeechInputOptions input;
  input.normalise_loudness = false;  // DSG's sample.py feeds WavLM the waveform as it is
  const Audio a = prepare_speech(path, input);
  Speech sp;
  sp.seconds = a.seconds();
  sp.wave.assign(a.samples.begin(), a.samples.end());  // (N) at 16 kHz
  if (m.wavlm_mode == "dsg-windows") {
    const DenoiserConfig& cfg = m.config();
    DG_CHECK(cfg.n_poses == kDsgWindowFrames && cfg.n_seed == kDsgWindowFrames - kDsgWindowChunk * 20 / 16000, m.path,
             ": DSG's WavLM windows are 88 frames with 8 of context, but the model's clips are n_poses ", cfg.n_poses,
             ", n_seed ", cfg.n_seed);
    sp.wavlm = &wavlm;
    return sp;
  }
  Tensor f;  // (T, D), 50 fps for Large
  try {
    f = wavlm.extract_features(sp.wave.data(), static_cast<int64_t>(sp.wave.size()));
  } catch (const Error& e) {
    DG_FAIL(path, ": ", e.what());
  }
  const FeatureMatrix src = to_feature_matrix(f);
  const int64_t n = std::max<int64_t>(1, static_cast<int64_t>(std::floor(sp.seconds * kMotionFps + 1e-9)));
  sp.features = precomputed_to_motion_rate(src, wavlm.config().frame_rate(), kMotionFps, n, path);
  std::vector<real>().swap(sp.wave);
  return sp;
}

// DSG's windows for `clips` sampling clips -> the per-clip condition (clips, 88, A), and the
// frame-aligned features from the same windows, both normalised as the model was trained.
Tensor dsg_clip_speech(const SamplingModel& m, Speech& sp, int64_t clips) {
  Tensor w = dsg_wavlm_windows_padded(*sp.wavlm, sp.wave, clips);  // (clips, 88, A)
  const Tensor f = frames_of_dsg_windows(w, sp.frames());          // (n, A)
  sp.features.resize(f.dim(0), f.dim(1));
  for (int64_t i = 0; i < f.numel(); ++i) sp.features.data()[i] = f[i];
  if (m.audio_stats.dim() > 0) {
    m.audio_stats.normalize(sp.features.data(), sp.features.rows());
    std::vector<double> v(w.data(), w.data() + w.numel());
    m.audio_stats.normalize(v.data(), w.dim(0) * w.dim(1));
    for (int64_t i = 0; i < w.numel(); ++i) w[i] = static_cast<real>(v[static_cast<size_t>(i)]);
  }
  return w;
}

Speech read_speech(const SamplingModel& m, const std::string& path, const SampleSettings& s) {
  const int64_t A = m.config().audio_dim;
  Speech sp;
  if (is_feature_file(path)) {
    // Built-in-feature models take (frames, 81) at 20 fps, as `dg-prepare audio` writes them;
    // precomputed features (WavLM) come at their own rate (50 fps by default).
    const double fps = speech_feature_fps(m, s);
    const FeatureMatrix src = read_precomputed_features(path);
    DG_CHECK(src.cols() == A, path, ": speech features are ", src.cols(), "-d, but ", m.path, " takes ", A, "-d input");
    DG_CHECK(src.rows() >= 1, path, ": no speech feature frames");
    sp.seconds = src.rows() / fps;
    DG_CHECK(sp.seconds * kMotionFps >= 1, path, ": ", src.rows(), " feature frames at ", fps, " fps (--audio-fps) are ",
             sp.seconds, " s of speech, less than one motion frame; is --audio-fps the features' rate?");
    const int64_t n = std::max<int64_t>(1, static_cast<int64_t>(std::floor(sp.seconds * kMotionFps + 1e-9)));
    sp.features = fps == kMotionFps ? src : precomputed_to_motion_rate(src, fps, kMotionFps, n, path);
    return sp;
  }
  if (m.speech == SpeechSource::Precomputed && !s.wavlm.empty()) return wavlm_speech(m, path, s.wavlm, s.precision);
  DG_CHECK(m.speech == SpeechSource::BuiltIn, m.path, " was trained on precomputed '", m.audio_feature,
           "' speech features (", A, "-d); pass them as .npy/.h5 with --audio instead of the sound file ", path,
           m.wavlm_features() ? ", or give --wavlm with " + trained_wavlm(m) + " to compute them" : std::string());
  const Audio a = prepare_speech(path);  // mono, 16 kHz, static -23 LUFS gain: as in training
  sp.seconds = a.seconds();
  const int64_t n = frames_covered(static_cast<int64_t>(a.samples.size()), a.rate, kMotionFps);
  DG_CHECK(n >= 1, path, ": the speech is ", sp.seconds, " s long, shorter than one motion frame (50 ms)");
  SpeechFeatureConfig feature;  // the training feature, ZeroEGGS' -20 LUFS step included
  // Loudness needs 400 ms to measure; shorter speech keeps its level, as prepare_speech does.
  if (a.samples.size() < static_cast<size_t>(0.4 * a.rate)) feature.loudness_normalise = false;
  sp.features = zeggs_speech_feature(a.samples, kMotionFps, n, feature);
  return sp;
}

// The model's speech input: the features as computed, z-scored when it was trained so (DSG
// windows: in dsg_clip_speech).
Speech read_model_speech(const SamplingModel& m, const std::string& path, const SampleSettings& s) {
  Speech sp = read_speech(m, path, s);
  if (m.audio_stats.dim() > 0 && !sp.wavlm) m.audio_stats.normalize(sp.features.data(), sp.features.rows());
  return sp;
}

// What --guide-against silence contrasts with: the speech feature of this recording's quietest
// frame (least energy, the built-in feature's last channel), i.e. its own pauses, as the model
// heard pauses in training. (A feature of digital silence would be far outside what it heard.)
Tensor quietest_frame(const SamplingModel& m, const Speech& speech, const std::string& path) {
  DG_CHECK(m.speech == SpeechSource::BuiltIn && !speech.wavlm, "--guide-against silence needs a model on the built-in "
           "speech feature (it finds the pauses by their energy); ", m.path, " takes '", m.audio_feature, "' features");
  const FeatureMatrix& f = speech.features;  // (frames, 81), the energy last
  DG_CHECK(f.rows() >= 1, path, ": no speech frames");
  Eigen::Index quietest = 0;
  f.col(f.cols() - 1).minCoeff(&quietest);
  Tensor row = Tensor::empty(Shape{f.cols()}, "silence");  // (A)
  for (Eigen::Index c = 0; c < f.cols(); ++c) row[c] = static_cast<real>(f(quietest, c));
  return row;
}

// Word vectors on the frame grid, or undefined for models without text.
Tensor read_text(const SamplingModel& m, const SampleJob& job, const SampleSettings& s, double seconds,
                 int64_t frames) {
  std::vector<TimedWord> words;
  if (!job.words.empty()) {
    words = normalize_words(read_word_timings(job.words));
    for (const TimedWord& w : words)
      DG_CHECK(w.end <= seconds + kWordSlackS, job.words, ": the word '", w.text, "' ends at ", w.end,
               " s, beyond the ", seconds, " s of speech in ", job.audio, " (a transcript of another recording?)");
  }
  const DenoiserConfig& cfg = m.config();
  if (!cfg.has_text()) {
    if (!job.words.empty())
      std::fprintf(stderr, "dg-sample: note: %s has no text input; the words of %s are not used\n", m.path.c_str(),
                   job.words.c_str());
    return {};
  }
  if (job.words.empty()) {
    std::fprintf(stderr, "dg-sample: note: no --words for a text model; the speech is treated as wordless\n");
    return Tensor::zeros(Shape{frames, cfg.text_dim}, "text");
  }
  DG_CHECK(!s.word_vectors.empty(), m.path, " takes word vectors: give --word-vectors (fastText .bin or .vec)");
  const auto vectors = open_word_vectors(s.word_vectors, vocabulary_of({words}));
  DG_CHECK(vectors->dim() == cfg.text_dim, s.word_vectors, ": ", vectors->dim(), "-d vectors, but the model takes ",
           cfg.text_dim);
  return to_tensor(align_word_vectors(words, *vectors, frames, kMotionFps), "text");
}

// Clip 0's seed: the emotion's mean seed, or for an interpolation γ·seed(e1) + (1 − γ)·seed(e2)
// as the outputs are mixed. Undefined (zeros, the reference) when the checkpoint has none or
// --first-seed zeros asks for them. -> (N, D)
Tensor first_seed(const SamplingModel& m, const SampleJob& job, const SampleSettings& s) {
  if (!s.emotion_seed || !m.emotion_seeds.defined()) return {};
  const int64_t N = m.config().n_seed, D = m.config().motion_dim;
  const auto seed_of = [&](const std::string& emotion) {
    return m.emotion_seeds.rows(m.emotion_index(emotion), 1).reshape(Shape{N, D});  // (N, D)
  };
  if (job.emotion2.empty()) return seed_of(job.emotion).clone("seed");
  return guide(seed_of(job.emotion), seed_of(job.emotion2), job.mix);  // the outputs' own mixing rule
}

Tensor style_vector(const SamplingModel& m, const std::string& emotion, double intensity) {
  Tensor e = Tensor::zeros(Shape{m.config().style_dim()}, "style");  // (S)
  e[m.emotion_index(emotion)] = static_cast<real>(intensity);
  return e;
}

}  // namespace

bool is_feature_file(const std::string& path) {
  const std::string e = extension(path);
  return e == ".npy" || e == ".h5" || e == ".hdf5";
}

std::optional<GuideAgainst> parse_guide_against(const std::string& name) {
  if (name == "style+seed") return GuideAgainst::StyleSeed;
  if (name == "style") return GuideAgainst::Style;
  if (name == "silence") return GuideAgainst::Silence;
  return std::nullopt;
}

SampleSettings resolve_settings(const SamplingModel& m, SampleSettings s) {
  // The checkpoint's recommendations for what the command line left unset.
  const RecommendedSampling& r = m.recommended;
  std::string applied;
  const auto note = [&applied](const std::string& what) { applied += (applied.empty() ? "" : ", ") + what; };
  char buf[96];
  if (s.sampler.steps == 0 && r.steps && s.sampler.kind == SamplerKind::Ddim) {
    DG_CHECK(*r.steps <= m.diffusion.steps, m.path, ": attribute sample_steps (", *r.steps, ") exceeds the ",
             m.diffusion.steps, " steps of its diffusion");
    s.sampler.steps = *r.steps;
    std::snprintf(buf, sizeof buf, "--steps %lld", static_cast<long long>(s.sampler.steps)), note(buf);
  }
  if (!s.given.eta && r.eta && s.sampler.kind == SamplerKind::Ddim && *r.eta != s.sampler.eta) {
    s.sampler.eta = *r.eta;
    std::snprintf(buf, sizeof buf, "--eta %g", s.sampler.eta), note(buf);
  }
  if (!s.given.guidance && r.guidance && *r.guidance != s.guidance) {
    s.guidance = *r.guidance;
    std::snprintf(buf, sizeof buf, "--guidance %g", s.guidance), note(buf);
  }
  if (!s.given.guide_against && r.guide_against) {
    const GuideAgainst g = parse_guide_against(*r.guide_against).value();  // checked when the checkpoint was read
    if (g != s.guide_against && s.guidance != 1.0) note("--guide-against " + *r.guide_against);
    s.guide_against = g;
  }
  if (!s.given.smoothing && r.smooth_window) {
    const bool smooth = *r.smooth_window > 0;
    const int window = smooth ? static_cast<int>(*r.smooth_window) : s.smooth_window;
    const int order = r.smooth_order && smooth ? static_cast<int>(*r.smooth_order) : s.smooth_order;
    if (smooth != s.smooth || window != s.smooth_window || order != s.smooth_order)
      note(smooth ? "--smooth-window " + std::to_string(window) + " --smooth-order " + std::to_string(order)
                  : std::string("--no-smooth"));
    s.smooth = smooth, s.smooth_window = window, s.smooth_order = order;
  }
  if (!applied.empty())
    std::fprintf(stderr, "note: sampling with %s, as %s recommends (its training configuration's sample section; "
                 "give the options to override)\n", applied.c_str(), m.path.c_str());
  if (s.sampler.steps == 0) s.sampler.steps = s.sampler.kind == SamplerKind::Ddim ? std::min<int64_t>(50, m.diffusion.steps)
                                                                                  : m.diffusion.steps;
  DG_CHECK(s.sampler.steps <= m.diffusion.steps, "--steps ", s.sampler.steps, ": ", m.path, " was trained for a ",
           m.diffusion.steps, "-step diffusion; use at most ", m.diffusion.steps, " steps");
  if (m.config().has_text() && s.word_vectors.empty()) s.word_vectors = m.word_vectors;
  if (m.config().has_text() && !s.word_vectors.empty())
    DG_CHECK(std::filesystem::is_regular_file(s.word_vectors), "--word-vectors ", s.word_vectors, ": no such file",
             s.word_vectors == m.word_vectors ? " (the file the training set was built with, recorded in the checkpoint)" : "");
  if (s.audio_fps > 0 && m.audio_fps > 0 && s.audio_fps != m.audio_fps && m.speech == SpeechSource::Precomputed)
    std::fprintf(stderr, "dg-sample: note: --audio-fps %g, but the training set's speech features were at %g fps\n",
                 s.audio_fps, m.audio_fps);
  return s;
}

void check_job(const SamplingModel& m, const SampleJob& job, const SampleSettings& s) {
  DG_CHECK(!job.audio.empty(), "no speech given (--audio)");
  DG_CHECK(!job.emotion.empty(), "no emotion given (--emotion): it is never taken from the file name");
  DG_CHECK(!job.out.empty(), "no output given (--out)");
  DG_CHECK(std::isfinite(job.intensity) && job.intensity > 0, "--intensity must be > 0, got ", job.intensity);
  DG_CHECK(std::isfinite(job.mix) && job.mix >= 0 && job.mix <= 1, "--mix must be in [0, 1] (1 = --emotion, 0 = --emotion2), got ",
           job.mix);
  DG_CHECK(std::filesystem::is_regular_file(job.audio), job.audio, ": no such speech file");
  if (!is_feature_file(job.audio) && m.speech != SpeechSource::BuiltIn) {
    DG_CHECK(!s.wavlm.empty(), m.path, " was trained on precomputed '", m.audio_feature, "' speech features (",
             m.config().audio_dim, "-d); pass them as .npy/.h5 with --audio instead of the sound file ", job.audio,
             m.wavlm_features() ? ", or give --wavlm with " + trained_wavlm(m) + " to compute them" : std::string());
    checked_wavlm(m, s.wavlm, s.precision);  // a missing or different WavLM file fails here, before any work
  }
  if (!job.words.empty()) DG_CHECK(std::filesystem::is_regular_file(job.words), job.words, ": no such word-timing file (--words)");
  if (m.config().has_text() && !job.words.empty())
    DG_CHECK(!s.word_vectors.empty(), m.path, " takes word vectors: give --word-vectors (fastText .bin or .vec)");
  m.emotion_index(job.emotion);
  if (!job.emotion2.empty()) {
    m.emotion_index(job.emotion2);
    DG_CHECK(s.guidance == 1.0, "--emotion2 (interpolation) and --guidance are two different second passes; use one");
  }
  check_output(job.out, "--out", {".bvh"});
  if (!job.features_out.empty()) check_output(job.features_out, "--features-out", {".npy", ".csv"});
  DG_CHECK(job.features_out.empty() || std::filesystem::absolute(job.features_out).lexically_normal() !=
                                           std::filesystem::absolute(job.out).lexically_normal(),
           "--features-out and --out are the same file ", job.out);
}

JobResult run_sample_job(const SamplingModel& m, const SampleJob& job, const SampleSettings& s) {
  check_job(m, job, s);
  const auto t0 = std::chrono::steady_clock::now();
  const DenoiserConfig& cfg = m.config();

  // Conditions first: unknown emotions fail before any work.
  SequenceCondition cond;
  cond.style = style_vector(m, job.emotion, job.intensity);
  cond.first_seed = first_seed(m, job, s);
  SequenceOptions opts;
  opts.sampler = s.sampler;
  opts.crossfade = s.crossfade;
  opts.precision = s.precision;
  if (!job.emotion2.empty()) {
    DG_CHECK(s.guidance == 1.0, "--emotion2 (interpolation) and --guidance are two different second passes; use one");
    opts.guidance.mode = TwoPass::Interpolation;
    opts.guidance.gamma = job.mix;
    opts.guidance.style2 = style_vector(m, job.emotion2, job.intensity);
  } else if (s.guidance != 1.0) {
    opts.guidance.mode = TwoPass::Guidance;
    opts.guidance.gamma = s.guidance;
    opts.guidance.keep_seed = s.guide_against == GuideAgainst::Style;
  }

  Speech speech = read_model_speech(m, job.audio, s);
  if (opts.guidance.mode == TwoPass::Guidance && s.guide_against == GuideAgainst::Silence)
    opts.guidance.silence = quietest_frame(m, speech, job.audio);
  JobResult r;
  r.speech_seconds = speech.seconds;
  // S seconds give round(60·S) output frames; sample enough 20 fps frames to cover them (the
  // last clip is padded with silence) and trim after upsampling.
  r.frames_60 = std::max<int64_t>(1, std::llround(60.0 * speech.seconds));
  r.frames_20 = std::max<int64_t>(speech.frames(), (r.frames_60 + kUpsample - 1) / kUpsample);
  const ClipLayout layout{cfg.n_poses, cfg.n_seed};
  r.clips = layout.clips_for(r.frames_20);
  if (speech.wavlm) cond.audio_clips = dsg_clip_speech(m, speech, r.clips);  // (clips, M, A)
  cond.audio = to_tensor(speech.features, "audio");  // (n, A)
  cond.text = read_text(m, job, s, speech.seconds, r.frames_20);

  const int64_t steps = s.sampler.steps;
  std::unique_ptr<Progress> bar;
  if (s.progress)
    bar = std::make_unique<Progress>(std::filesystem::path(job.out).filename().string(), r.clips * steps, 0,
                                     steps);
  Generator gen(job.seed);
  const Tensor normalised = sample_sequence(
      *m.model, m.schedule, cond, r.frames_20, opts, gen,
      [&](int64_t clip, int64_t step, int64_t, int64_t clips) {
        if (bar) bar->update(clip * steps + step, "clip " + std::to_string(clip + 1) + "/" + std::to_string(clips));
      });  // (frames_20, D)
  if (bar) bar->finish();

  if (!job.features_out.empty()) {
    if (extension(job.features_out) == ".csv")
      write_csv_matrix(job.features_out, normalised.shape()[0], normalised.shape()[1],
                       std::vector<double>(normalised.data(), normalised.data() + normalised.numel()));
    else
      write_npy(job.features_out, normalised);
  }

  MotionFeatures f;
  f.frames = r.frames_20;
  f.dim = static_cast<int>(cfg.motion_dim);
  f.fps = kMotionFps;
  f.dt = 1.0 / kMotionFps;
  f.values.assign(normalised.data(), normalised.data() + normalised.numel());
  m.stats.denormalize(f.values);
  InverseOptions inv;
  inv.smooth = s.smooth;
  inv.savgol_window = s.smooth_window;
  inv.savgol_order = s.smooth_order;
  inv.upsample = parse_upsample(s.upsample);
  inv.upsample_factor = kUpsample;
  if (inv.smooth && f.frames < inv.savgol_window) {
    std::fprintf(stderr, "dg-sample: note: %lld frames are too few for the %d-frame smoothing window; not smoothed\n",
                 static_cast<long long>(f.frames), inv.savgol_window);
    inv.smooth = false;
  }
  Bvh bvh = features_to_bvh(f, m.skeleton, inv);
  DG_CHECK(bvh.frames >= r.frames_60, "internal: decoded ", bvh.frames, " frames for ", r.frames_60);
  bvh.frames = r.frames_60;
  bvh.motion.resize(static_cast<size_t>(bvh.frames) * bvh.channels);
  write_bvh(job.out, bvh);
  r.compute_seconds = seconds_since(t0);
  return r;
}

std::string job_summary(const SampleJob& job, const JobResult& r, const SampleSettings& s) {
  const double motion_s = r.frames_60 / 60.0;
  const double per_s = r.compute_seconds / std::max(motion_s, 1e-9);
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "wrote %s: %lld frames (%.2f s at 60 fps), %lld clip%s x %lld %s steps in %.2f s = %.3f s per second of "
                "motion (%.1fx %s than real time)",
                job.out.c_str(), static_cast<long long>(r.frames_60), motion_s, static_cast<long long>(r.clips),
                r.clips == 1 ? "" : "s", static_cast<long long>(s.sampler.steps), sampler_kind_name(s.sampler.kind),
                r.compute_seconds, per_s, per_s <= 1 ? 1 / per_s : per_s, per_s <= 1 ? "faster" : "slower");
  return buf;
}

}  // namespace dg
