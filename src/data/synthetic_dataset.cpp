#include "data/synthetic_dataset.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "data/audio_io.hpp"
#include "data/bvh.hpp"
#include "tensor/atomic_file.hpp"
#include "tensor/error.hpp"
#include "tensor/rng.hpp"

DG_NAMESPACE_BEGIN

namespace {

Motion trim_first_frame(const Motion& m) {
  DG_CHECK(m.frames >= 1, "rest pose: no frames");
  Motion r;
  r.skeleton = m.skeleton;
  r.frame_time = m.frame_time;
  r.frames = 1;
  r.rotations.assign(m.rotations.begin(), m.rotations.begin() + m.joints());
  r.positions.assign(m.positions.begin(), m.positions.begin() + m.joints());
  return r;
}

const char* kVocabulary[] = {"hello", "world", "we", "are", "going", "to", "talk", "about", "motion", "and",
                             "speech", "today", "this", "is", "really", "good", "very", "small", "big", "idea",
                             "you", "know", "what", "i", "mean", "think", "about", "it", "yes", "no"};

// One envelope value per audio sample: sin² over each syllable of each word.
struct SpeechPlan {
  std::vector<SyntheticTake::Word> words;
  std::vector<double> syllable_starts, syllable_ends, syllable_gain;
};

SpeechPlan plan_speech(Generator& g, const SyntheticStyle& st, double seconds) {
  SpeechPlan p;
  double t = 0.3 + 0.5 * g.next_uniform();
  while (t < seconds - 0.5) {
    const int phrase_words = 3 + static_cast<int>(g.next_below(6));
    for (int w = 0; w < phrase_words && t < seconds - 0.4; ++w) {
      const int syllables = 1 + static_cast<int>(g.next_below(3));
      const double syllable = (0.8 + 0.4 * g.next_uniform()) / (st.speech_rate * 1.8);
      const double start = t, gain = 0.4 + 0.6 * g.next_uniform();
      for (int s = 0; s < syllables; ++s) {
        p.syllable_starts.push_back(t);
        p.syllable_ends.push_back(t + syllable);
        p.syllable_gain.push_back(gain * (0.8 + 0.2 * g.next_uniform()));
        t += syllable;
      }
      p.words.push_back({start, t, kVocabulary[g.next_below(std::size(kVocabulary))]});
      t += 0.04 + 0.06 * g.next_uniform();
    }
    t += 0.5 + 1.0 * g.next_uniform();  // a pause between phrases
  }
  return p;
}

double smoothstep01(double x) { return x <= 0 ? 0 : x >= 1 ? 1 : x * x * (3 - 2 * x); }

}  // namespace

const std::vector<SyntheticStyle>& synthetic_styles() {
  // name, spine bend, head pitch, arm raise, arm spread, amplitude, tempo, speech rate, pitch
  static const std::vector<SyntheticStyle> s = {
      {"Happy", -0.05, -0.10, 0.35, 0.25, 0.55, 2.2, 3.4, 220},
      {"Sad", 0.35, 0.40, -0.15, -0.05, 0.15, 0.7, 1.8, 140},
      {"Neutral", 0.05, 0.00, 0.05, 0.05, 0.30, 1.3, 2.6, 170},
      {"Old", 0.55, 0.15, -0.05, 0.10, 0.20, 0.9, 2.0, 130},
      {"Angry", 0.20, -0.20, 0.50, 0.40, 0.70, 2.8, 3.8, 200},
      {"Relaxed", -0.15, -0.05, -0.10, 0.15, 0.25, 1.0, 2.2, 160},
  };
  return s;
}

std::vector<Vec3> builtin_zeggs_offsets() {
  const Skeleton s = zeggs_skeleton();
  std::vector<Vec3> off(s.joints(), Vec3::Zero());
  const double finger_z[] = {3.0, 2.0, 0.5, -1.0, -2.5};  // thumb … pinky across the palm
  for (int j = 0; j < s.joints(); ++j) {
    const std::string& n = s.names[j];
    const double side = n.rfind("Left", 0) == 0 ? 1.0 : -1.0;  // the character's left is +X
    auto has = [&](const char* part) { return n.find(part) != std::string::npos; };
    if (n == "Hips") off[j] = {0, 95, 0};
    else if (n.rfind("Spine", 0) == 0) off[j] = {0, 10, 0};
    else if (n == "Neck") off[j] = {0, 12, 0};
    else if (n == "Neck1") off[j] = {0, 5, 0};
    else if (n == "Head") off[j] = {0, 8, 0};
    else if (n == "HeadEnd") off[j] = {0, 18, 0};
    else if (has("Shoulder")) off[j] = {side * 4, 8, 0};
    else if (has("HandThumb") || has("HandIndex") || has("HandMiddle") || has("HandRing") || has("HandPinky")) {
      int finger = has("Thumb") ? 0 : has("Index") ? 1 : has("Middle") ? 2 : has("Ring") ? 3 : 4;
      const bool first = n.back() == '1';
      off[j] = first ? Vec3(side * (finger == 0 ? 3 : 9), finger == 0 ? -1 : 0, finger_z[finger]) : Vec3(side * 3, 0, 0);
    } else if (has("ForeArmEnd") || has("ArmEnd")) off[j] = {side * 5, 0, 0};
    else if (has("ForeArm")) off[j] = {side * 28, 0, 0};
    else if (has("Arm")) off[j] = {side * 14, 0, 0};
    else if (has("Hand")) off[j] = {side * 26, 0, 0};
    else if (has("UpLegEnd")) off[j] = {0, -5, 0};
    else if (has("UpLeg")) off[j] = {side * 9, -5, 0};
    else if (has("LegEnd")) off[j] = {0, -3, 0};
    else if (has("ToeBaseEnd")) off[j] = {0, 0, 6};
    else if (has("ToeBase")) off[j] = {0, -6, 12};
    else if (has("Foot")) off[j] = {0, -42, 0};
    else if (has("Leg")) off[j] = {0, -42, 0};
  }
  return off;
}

Motion synthetic_rest_pose(const SyntheticOptions& o) {
  Motion rest;
  if (!o.skeleton_bvh.empty()) {
    const Motion m = motion_from_bvh(read_bvh(o.skeleton_bvh));
    DG_CHECK(m.skeleton.names == zeggs_skeleton().names, o.skeleton_bvh, ": not the 75-joint ZeroEGGS hierarchy");
    rest = trim_first_frame(m);
  } else {
    rest.skeleton = zeggs_skeleton(builtin_zeggs_offsets());
    rest.frame_time = 1.0 / 60;
    rest.resize(1);
    for (int j = 0; j < rest.joints(); ++j) rest.pos(0, j) = rest.skeleton.offsets[j];
    // The built-in body is a T-pose: let the arms hang about 75° down.
    rest.rot(0, rest.skeleton.require("RightArm")) = quat_from_axis_angle(Vec3(0, 0, 1), 1.3);
    rest.rot(0, rest.skeleton.require("LeftArm")) = quat_from_axis_angle(Vec3(0, 0, 1), -1.3);
  }
  return rest;
}

SyntheticTake make_synthetic_take(const SyntheticOptions& o, int style_index, int take, const Motion& rest) {
  const Skeleton& skeleton = rest.skeleton;
  const SyntheticStyle& st = synthetic_styles().at(style_index);
  Generator g(o.seed * 1000003ull + static_cast<uint64_t>(style_index) * 1009ull + static_cast<uint64_t>(take));
  SyntheticTake out;
  char name[64];
  std::snprintf(name, sizeof name, "%03d_%s_%d", style_index * 20 + take + 1, st.name.c_str(), take);
  out.name = name;
  const SpeechPlan plan = plan_speech(g, st, o.seconds);
  out.words = plan.words;

  // ---- speech: harmonics of a slowly gliding f0 under the syllable envelopes -----------------
  const int64_t N = static_cast<int64_t>(o.seconds * o.audio_rate);
  out.audio.assign(N, 0.0f);  // (N,)
  std::vector<double> env(N, 0.0);  // (N,) amplitude envelope
  for (size_t s = 0; s < plan.syllable_starts.size(); ++s) {
    const int64_t a = static_cast<int64_t>(plan.syllable_starts[s] * o.audio_rate);
    const int64_t b = std::min<int64_t>(N, static_cast<int64_t>(plan.syllable_ends[s] * o.audio_rate));
    for (int64_t i = a; i < b; ++i) {
      const double u = double(i - a) / double(b - a), w = std::sin(M_PI * u);
      env[i] = std::max(env[i], plan.syllable_gain[s] * w * w);
    }
  }
  double phase = 0;
  uint32_t noise = static_cast<uint32_t>(g.next_below(1u << 31));
  for (int64_t i = 0; i < N; ++i) {
    const double t = double(i) / o.audio_rate;
    const double f0 = st.pitch * (1.0 + 0.08 * std::sin(2 * M_PI * 0.7 * t));
    phase += 2 * M_PI * f0 / o.audio_rate;
    double v = 0;
    for (int h = 1; h <= 6; ++h) v += std::sin(h * phase) / h;
    noise = noise * 1664525u + 1013904223u;
    const double hiss = (double(noise >> 8) / double(1 << 24) - 0.5) * 0.02;
    out.audio[i] = static_cast<float>(0.25 * env[i] * v + hiss * env[i] + 1e-4 * hiss);
  }

  // ---- motion: posture + loudness-driven gestures at 60 fps --------------------------------
  const double fps = 60.0;
  const int64_t F = static_cast<int64_t>(o.seconds * fps);
  out.motion.skeleton = skeleton;
  out.motion.frame_time = 1.0 / fps;
  out.motion.resize(F);
  // Loudness at the motion rate: the mean envelope over each frame, then smoothed (~0.15 s) so
  // gestures ease in and out of speech.
  out.loudness.assign(F, 0.0);
  const int64_t per_frame = o.audio_rate / static_cast<int64_t>(fps);
  for (int64_t t = 0; t < F; ++t) {
    double sum = 0;
    for (int64_t i = t * per_frame; i < std::min(N, (t + 1) * per_frame); ++i) sum += env[i];
    out.loudness[t] = sum / per_frame;
  }
  const double alpha = 1.0 - std::exp(-1.0 / (0.15 * fps));
  double smooth = 0;
  for (int64_t t = 0; t < F; ++t) out.loudness[t] = smooth += alpha * (out.loudness[t] - smooth);
  for (double& l : out.loudness) l = smoothstep01(l / 0.6);

  const Vec3 X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
  auto j = [&](const char* n) { return skeleton.require(n); };
  const int hips = 0, spine1 = j("Spine1"), spine3 = j("Spine3"), neck = j("Neck"), head = j("Head");
  const int r_arm = j("RightArm"), l_arm = j("LeftArm"), r_fore = j("RightForeArm"), l_fore = j("LeftForeArm");
  const int r_hand = j("RightHand"), l_hand = j("LeftHand");
  const double phase_r = 2 * M_PI * g.next_uniform(), phase_l = 2 * M_PI * g.next_uniform();
  const double yaw0 = 0.3 * (g.next_uniform() - 0.5);
  // The gesture phase advances with loudness: speed ∝ loudness, stillness in silence.
  double gesture_phase = 0;
  for (int64_t t = 0; t < F; ++t) {
    const double time = t / fps, l = out.loudness[t];
    gesture_phase += 2 * M_PI * st.tempo * (0.3 + 0.7 * l) / fps;
    const double a = st.amplitude * l;
    std::vector<Quat> gesture(skeleton.joints(), Quat::identity());  // (joints) in each joint's frame
    Vec3 sway(1.5 * std::sin(2 * M_PI * 0.1 * time), 0, 1.0 * std::sin(2 * M_PI * 0.07 * time));
    gesture[hips] = quat_from_axis_angle(Y, yaw0 + 0.05 * std::sin(2 * M_PI * 0.05 * time));
    gesture[spine1] = quat_from_axis_angle(X, st.spine_bend * 0.5);
    gesture[spine3] = quat_from_axis_angle(X, st.spine_bend * 0.5 + 0.05 * a * std::sin(gesture_phase));
    gesture[neck] = quat_from_axis_angle(X, st.head_pitch * 0.4);
    gesture[head] = quat_from_axis_angle(X, st.head_pitch * 0.6 + 0.35 * a * std::sin(2 * gesture_phase)) *
                    quat_from_axis_angle(Y, 0.2 * a * std::sin(gesture_phase + 1.0));
    // Arms raised and spread by the style, swinging with the speech.
    for (int side = 0; side < 2; ++side) {
      const double s = side == 0 ? -1.0 : 1.0;
      const double ph = side == 0 ? phase_r : phase_l;
      const double swing = a * std::sin(gesture_phase + ph), lift = a * 0.6 * std::sin(2 * gesture_phase + ph);
      const int arm = side == 0 ? r_arm : l_arm, fore = side == 0 ? r_fore : l_fore, hand = side == 0 ? r_hand : l_hand;
      gesture[arm] = quat_from_axis_angle(Z, s * (st.arm_raise + lift)) *
                     quat_from_axis_angle(Y, -s * (st.arm_spread * 0.5 + 0.5 * swing));
      gesture[fore] = quat_from_axis_angle(Y, -s * (0.3 + st.arm_raise * 0.8 + 0.8 * a + 0.6 * swing));
      gesture[hand] = quat_from_axis_angle(X, 0.4 * a * std::sin(3 * gesture_phase + ph));
    }
    for (int k = 0; k < skeleton.joints(); ++k) {
      out.motion.pos(t, k) = rest.pos(0, k);
      out.motion.rot(t, k) = rest.rot(0, k) * gesture[k];
    }
    out.motion.pos(t, hips) += sway;
  }
  return out;
}

int write_synthetic_dataset(const std::string& dir, const SyntheticOptions& o) {
  namespace fs = std::filesystem;
  DG_CHECK(o.seconds >= 5.0, "synthetic takes must be at least 5 s long (88 frames at 20 fps), got ", o.seconds);
  const Motion rest = synthetic_rest_pose(o);
  int written = 0;
  for (const char* split : {"train", "valid"}) fs::create_directories(fs::path(dir) / split);
  for (int s = 0; s < static_cast<int>(synthetic_styles().size()); ++s) {
    const int takes = o.train_takes_per_style + o.valid_takes_per_style;
    for (int k = 0; k < takes; ++k) {
      const SyntheticTake take = make_synthetic_take(o, s, k, rest);
      const fs::path folder = fs::path(dir) / (k < o.train_takes_per_style ? "train" : "valid");
      write_bvh((folder / (take.name + ".bvh")).string(), motion_to_bvh(take.motion));
      write_wav((folder / (take.name + ".wav")).string(), take.audio, o.audio_rate);
      const std::string words = (folder / (take.name + ".words.tsv")).string();
      write_atomically(words, [&](const std::string& tmp) {
        std::ofstream out(tmp);
        for (const auto& w : take.words) out << w.start << ' ' << w.end << ' ' << w.text << '\n';
        DG_CHECK(out.good(), "writing '", words, "' failed");
      });
      ++written;
    }
  }
  return written;
}

DG_NAMESPACE_END
