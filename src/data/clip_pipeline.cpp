#include "data/clip_pipeline.hpp"

#include <cmath>
#include <filesystem>

#include "data/loudness.hpp"
#include "data/motion_features.hpp"
#include "data/precomputed_features.hpp"
#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

// The release steps of SPEC §9 for one take and ratio: the motion at 60 fps and the speech.
void load_release_take(const ClipSource& s, const ClipPipelineOptions& o, Motion& motion, Audio& speech) {
  const Bvh bvh = read_bvh(s.bvh);
  DG_CHECK(std::abs(bvh.fps() - 60.0) < 0.06, s.bvh, ": the release is 60 fps, this file is ", bvh.fps(), " fps");
  const Motion full = motion_from_bvh(bvh);
  Audio a = load_speech(s.wav, o.speech.rate);
  DG_CHECK(std::filesystem::is_regular_file(s.speaker_csv), s.wav, ": no speaker timing file '", s.speaker_csv, "'");
  const std::vector<uint8_t> mask = speaker_mask(s.speaker_csv, a.samples.size(), a.rate);
  for (size_t i = 0; i < mask.size(); ++i)
    if (!mask[i]) a.samples[i] = 0.0f;
  const ZeggsTake& t = s.take;
  DG_CHECK(t.audio_end_sample <= static_cast<int64_t>(a.samples.size()), s.wav, ": the acting ends at sample ",
           t.audio_end_sample, " but the file has ", a.samples.size());
  std::vector<float> audio(a.samples.begin() + t.audio_start_sample, a.samples.begin() + t.audio_end_sample);
  motion = trim_motion(full, t.anim_start_frame, t.anim_end_frame, s.bvh);
  if (s.ratio != 1.0) {
    motion = stretch_motion(motion, stretched_length(motion.frames, s.ratio));
    audio = cubic_resample_not_a_knot(audio, stretched_length(static_cast<int64_t>(audio.size()), s.ratio));
  }
  centre_motion(motion);
  if (o.speech.normalise_loudness && audio.size() >= static_cast<size_t>(0.4 * a.rate))
    normalize_loudness_ebur128(audio, a.rate, o.speech.target_lufs);
  speech.samples = std::move(audio);
  speech.rate = a.rate;
}

}  // namespace

int64_t audio_dim_of(const ClipPipelineOptions& o) {
  return o.precomputed_dir.empty() && !o.external_encoder ? kSpeechFeatureDim : -1;
}

std::vector<TimedWord> words_of(const ClipSource& s, const std::string& tier) {
  if (s.words.empty()) return {};
  std::vector<TimedWord> w = normalize_words(read_word_timings(s.words, tier));
  if (s.from_release && s.ratio != 1.0)
    for (TimedWord& x : w) x.start *= s.ratio, x.end *= s.ratio;
  return w;
}

PreparedClip prepare_clip(const ClipSource& s, const ClipPipelineOptions& o, const StyleMapping& styles) {
  MotionFeatureOptions mo;
  mo.fps = o.fps;
  MotionFeatures mf;
  Skeleton skeleton;
  double motion_seconds = 0;
  Audio speech;
  if (s.from_release) {
    Motion motion;
    load_release_take(s, o, motion, speech);
    mf = extract_motion_features(motion, mo, s.bvh);
    skeleton = motion.skeleton;
    motion_seconds = motion.frames * motion.frame_time;
  } else {
    // From the BVH directly: 60 → 20 fps keeps every third frame before any conversion.
    DG_CHECK(std::filesystem::is_regular_file(s.wav), s.bvh, " has no speech file beside it (",
             std::filesystem::path(s.wav).stem().string(), ".wav, .flac or .ogg)");
    const Bvh bvh = read_bvh(s.bvh);
    mf = extract_motion_features(bvh, mo);
    skeleton = bvh.skeleton();
    motion_seconds = bvh.frames * bvh.frame_time;
    speech = prepare_speech(s.wav, o.speech);
  }

  PreparedClip c;
  c.name = s.name;
  c.split = s.split;
  c.style = s.style;
  c.style_index = styles.index_of(s.style);
  c.source = s.from_release ? s.bvh + " (x" + std::to_string(s.ratio).substr(0, 3) + ")" : s.bvh;
  c.skeleton = std::move(skeleton);
  c.source_seconds = motion_seconds;
  const int64_t F = mf.frames;
  c.motion = Eigen::Map<const FeatureMatrix>(mf.values.data(), F, mf.dim);

  const int64_t speech_frames = frames_covered(speech.samples.size(), speech.rate, o.fps);
  DG_CHECK(std::abs(speech_frames - F) <= o.max_length_mismatch_s * o.fps, s.name, ": the speech (", s.wav, ", ",
           speech.seconds(), " s) and the motion (", s.bvh, ", ", F / o.fps, " s) differ in length");
  if (o.external_encoder) {
    DG_CHECK(speech.rate == 16000, s.wav, ": the speech encoder takes 16 kHz speech, got ", speech.rate, " Hz");
    c.speech_16k = std::move(speech.samples);
  } else if (o.precomputed_dir.empty()) {
    try {
      c.audio = zeggs_speech_feature(speech.samples, o.fps, F, o.builtin);
    } catch (const Error& e) {
      DG_FAIL(s.wav, ": ", e.what());
    }
  } else {
    const std::string path = (std::filesystem::path(o.precomputed_dir) / (s.name + o.precomputed_ext)).string();
    c.audio = precomputed_to_motion_rate(read_precomputed_features(path, o.precomputed_h5_dataset), o.precomputed_fps,
                                         o.fps, F, path, o.max_length_mismatch_s);
  }
  if (o.words) {
    DG_CHECK(!s.words.empty() || !o.require_words, s.name, ": no transcript (", s.name,
             ".TextGrid or .words.tsv) and text features are on");
    c.text = align_word_vectors(words_of(s, o.textgrid_tier), *o.words, F, o.fps);
  }
  return c;
}

DG_NAMESPACE_END
