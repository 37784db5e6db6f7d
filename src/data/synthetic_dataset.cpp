#include "data/synthetic_dataset.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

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

// The speech of a take: phrases of words of syllables, each syllable a sin² burst.
struct SpeechPlan {
  struct Phrase {
    double start, end;
  };
  std::vector<SyntheticTake::Word> words;
  std::vector<double> word_gain;  // (words) the loudness of each word, [0.4, 1]
  std::vector<Phrase> phrases;
  std::vector<double> syllable_starts, syllable_ends, syllable_gain;
};

SpeechPlan plan_speech(Generator& g, const SyntheticStyle& st, double seconds) {
  SpeechPlan p;
  double t = 0.3 + 0.5 * g.next_uniform();
  while (t < seconds - 0.5) {
    const int phrase_words = 3 + static_cast<int>(g.next_below(6));
    const double phrase_start = t;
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
      p.word_gain.push_back(gain);
      t += 0.04 + 0.06 * g.next_uniform();
    }
    p.phrases.push_back({phrase_start, t});
    t += 0.5 + 1.0 * g.next_uniform();  // a pause between phrases
  }
  return p;
}

double smoothstep01(double x) { return x <= 0 ? 0 : x >= 1 ? 1 : x * x * (3 - 2 * x); }

// How far the hands are in the gesture space at time `time`, [0, 1]: they rise over the
// 0.8 s around a phrase's start (beginning 0.2 s before it: gestures lead speech), stay up while
// it lasts and sink slowly over the 2.5 s after it, so a pause between phrases lowers them only partly.
double gesture_space(const SpeechPlan& plan, double time) {
  constexpr double kLead = 0.2, kRise = 0.8, kFall = 2.5;
  double a = 0;
  for (const SpeechPlan::Phrase& ph : plan.phrases) {
    const double up = smoothstep01((time - (ph.start - kLead)) / kRise);
    const double down = 1.0 - smoothstep01((time - ph.end) / kFall);
    a = std::max(a, std::min(up, down));
  }
  return a;
}

// A beat stroke: the hands dip on a word onset and return, over `duration` seconds.
struct Stroke {
  double centre, duration, magnitude;  // onset (s), length (s), radians
  double right, left;                  // how much each hand takes part, [0, 1]
  double spread;                       // sideways component, [-1, 1]
};

// Beats fall on word onsets, at most tempo/0.35 per second: a word starts a stroke when the
// last one began at least 0.35/tempo s earlier. Louder words give larger strokes; slower styles
// longer ones (0.3 + 0.4/tempo s).
std::vector<Stroke> plan_strokes(Generator& g, const SpeechPlan& plan, const SyntheticStyle& st) {
  std::vector<Stroke> strokes;
  double last = -1e9;
  for (size_t w = 0; w < plan.words.size(); ++w) {
    const double onset = plan.words[w].start;
    if (onset - last < 0.35 / st.tempo) continue;
    last = onset;
    Stroke s;
    s.centre = onset;
    s.duration = 0.3 + 0.4 / st.tempo;
    s.magnitude = st.amplitude * plan.word_gain[w] * (0.75 + 0.5 * g.next_uniform());
    switch (g.next_below(4)) {  // both hands half of the time, else one leads
      case 2: s.right = 1.0, s.left = 0.3; break;
      case 3: s.right = 0.3, s.left = 1.0; break;
      default: s.right = s.left = 1.0;
    }
    s.spread = 2 * g.next_uniform() - 1;
    strokes.push_back(s);
  }
  return strokes;
}

// The displacement of a stroke at `time`, [0, 1]: the stroke proper, a quick move over the
// first 40 % of its duration that peaks in speed on the word onset, then a slow retraction.
double stroke_shape(const Stroke& s, double time) {
  constexpr double kStroke = 0.4;
  const double u = (time - s.centre) / s.duration + kStroke / 2;
  if (u <= 0 || u >= 1) return 0;
  return u < kStroke ? smoothstep01(u / kStroke) : 1.0 - smoothstep01((u - kStroke) / (1 - kStroke));
}

// Slow idle drift: two sinusoids of random phase at 0.1-0.35 Hz, unit amplitude.
struct Drift {
  double f1, f2, p1, p2;
  explicit Drift(Generator& g)
      : f1(0.1 + 0.1 * g.next_uniform()), f2(0.2 + 0.15 * g.next_uniform()),
        p1(2 * M_PI * g.next_uniform()), p2(2 * M_PI * g.next_uniform()) {}
  double operator()(double t) const { return 0.6 * std::sin(2 * M_PI * f1 * t + p1) + 0.4 * std::sin(2 * M_PI * f2 * t + p2); }
};

// Rotations about world axes (as seen in a reference pose) turned into each joint's own frame,
// so a gesture "raise the right arm sideways" means the same on any rig whatever its joints'
// rest orientations: for a joint with rest global rotation G, the world rotation W becomes the
// local factor G⁻¹·W·G, applied after the joint's rest rotation (G·G⁻¹·W·G = W·G).
class WorldRotations {
 public:
  explicit WorldRotations(const Motion& reference) : skeleton_(reference.skeleton), global_(reference.joints()) {
    std::vector<Vec3> pos(reference.joints());
    forward_kinematics(reference, 0, global_.data(), pos.data());
  }
  int joint(const char* name) const { return skeleton_.require(name); }
  Quat local(int j, const Quat& world) const { return conjugate(global_[j]) * world * global_[j]; }
  // Rotates joint `name` of frame 0 of `m` (and with it everything below) by `world`.
  void apply(Motion& m, const char* name, const Quat& world) {
    const int j = joint(name);
    m.rot(0, j) = m.rot(0, j) * local(j, world);
    std::vector<Vec3> pos(m.joints());
    forward_kinematics(m, 0, global_.data(), pos.data());
  }

 private:
  Skeleton skeleton_;
  std::vector<Quat> global_;  // (joints) rest global rotations
};

}  // namespace

const std::vector<SyntheticStyle>& synthetic_styles() {
  // name, spine bend, head pitch, arm raise, arm spread, amplitude, tempo, speech rate, pitch.
  // Tempos are beat rates of 0.55-1.5 Hz: a recorded ZeroEGGS take has most of its hand motion
  // below 1.5 Hz (its wrist speed's median frequency is 0.6 Hz).
  // One speaker's voice in every style, as in ZeroEGGS: the pitches differ by at most 15 % and
  // each take varies its pitch and rate (make_synthetic_take), so the speech alone does not name
  // the emotion. (With a pitch of its own per style, 130-220 Hz, a model learned the emotion
  // from the voice and ignored the label: asked for another emotion than the speech's, it kept
  // the speech's posture.)
  static const std::vector<SyntheticStyle> s = {
      {"Happy", -0.05, -0.10, 0.35, 0.25, 0.55, 1.3, 3.0, 182},
      {"Sad", 0.35, 0.40, -0.15, -0.05, 0.25, 0.55, 2.2, 160},
      {"Neutral", 0.05, 0.00, 0.05, 0.05, 0.38, 1.0, 2.6, 170},
      {"Old", 0.55, 0.15, -0.05, 0.10, 0.28, 0.7, 2.3, 164},
      {"Angry", 0.20, -0.20, 0.50, 0.40, 0.70, 1.5, 3.1, 178},
      {"Relaxed", -0.15, -0.05, -0.10, 0.15, 0.32, 0.8, 2.4, 167},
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
  }
  // Both bodies stand in a T-pose: let the arms hang about 75° down, the elbows a little bent,
  // as a speaker stands between gestures.
  WorldRotations world(rest);
  world.apply(rest, "RightArm", quat_from_axis_angle(Vec3(0, 0, 1), 1.3));
  world.apply(rest, "LeftArm", quat_from_axis_angle(Vec3(0, 0, 1), -1.3));
  world.apply(rest, "RightForeArm", quat_from_axis_angle(Vec3(1, 0, 0), -0.25));
  world.apply(rest, "LeftForeArm", quat_from_axis_angle(Vec3(1, 0, 0), -0.25));
  return rest;
}

SyntheticTake make_synthetic_take(const SyntheticOptions& o, int style_index, int take, const Motion& rest) {
  const Skeleton& skeleton = rest.skeleton;
  Generator g(o.seed * 1000003ull + static_cast<uint64_t>(style_index) * 1009ull + static_cast<uint64_t>(take));
  // The take's voice: the style's pitch and speaking rate, each varied by up to ±12 % per take,
  // so neither separates the emotions on its own.
  SyntheticStyle st = synthetic_styles().at(style_index);
  st.pitch *= 0.88 + 0.24 * g.next_uniform();
  st.speech_rate *= 0.88 + 0.24 * g.next_uniform();
  SyntheticTake out;
  char name[64];
  std::snprintf(name, sizeof name, "%03d_%s_%d", style_index * 20 + take + 1, st.name.c_str(), take);
  out.name = name;
  const SpeechPlan plan = plan_speech(g, st, o.seconds);
  out.words = plan.words;
  out.pitch = st.pitch;
  out.speech_rate = st.speech_rate;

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

  // The gestures, as rotations about world axes in the rest pose (X: the character's left,
  // Y: up, Z: forward), turned into each joint's frame by WorldRotations.
  const WorldRotations world(rest);
  const Vec3 X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
  auto axis = [](const Vec3& v, double radians) { return quat_from_axis_angle(v, radians); };
  const int hips = world.joint("Hips"), spine1 = world.joint("Spine1"), spine3 = world.joint("Spine3");
  const int neck = world.joint("Neck"), head = world.joint("Head");
  const char* kFingers[] = {"Thumb", "Index", "Middle", "Ring", "Pinky"};
  struct Side {
    int arm, fore, hand;
    std::vector<int> fingers;
    double sign;  // +1 left, −1 right: the world rotation that raises the arm sideways is about sign·(−Z)
  };
  Side sides[2];
  for (int k = 0; k < 2; ++k) {
    const std::string p = k == 0 ? "Right" : "Left";
    sides[k] = {world.joint((p + "Arm").c_str()), world.joint((p + "ForeArm").c_str()),
                world.joint((p + "Hand").c_str()), {}, k == 0 ? -1.0 : 1.0};
    for (const char* f : kFingers)
      for (int i = 1; i <= 3; ++i) sides[k].fingers.push_back(world.joint((p + "Hand" + f + std::to_string(i)).c_str()));
  }
  const std::vector<Stroke> strokes = plan_strokes(g, plan, st);
  const Drift drift_yaw(g), drift_x(g), drift_z(g), drift_spine(g), drift_head(g), drift_arm[2] = {Drift(g), Drift(g)};
  const double yaw0 = 0.3 * (g.next_uniform() - 0.5);
  for (int64_t t = 0; t < F; ++t) {
    const double time = t / fps;
    const double space = gesture_space(plan, time);  // [0, 1] hands up in the gesture space
    // The beats of each hand at this frame, and their sideways part.
    double beat[2] = {0, 0}, spread[2] = {0, 0}, nod = 0;
    for (const Stroke& s : strokes) {
      const double b = s.magnitude * stroke_shape(s, time);
      beat[0] += s.right * b, beat[1] += s.left * b;
      spread[0] += s.right * b * s.spread, spread[1] += s.left * b * s.spread;
      Stroke late = s;  // the head nods a little after the hands
      late.centre += 0.08;
      nod += s.magnitude * stroke_shape(late, time);
    }
    std::vector<Quat> gesture(skeleton.joints(), Quat::identity());  // (joints) world rotations
    gesture[hips] = axis(Y, yaw0 + 0.06 * drift_yaw(time));
    gesture[spine1] = axis(X, st.spine_bend * 0.5);
    gesture[spine3] = axis(X, st.spine_bend * 0.5 + 0.12 * nod) * axis(Y, 0.02 * drift_spine(time));
    gesture[neck] = axis(X, st.head_pitch * 0.4);
    gesture[head] = axis(X, st.head_pitch * 0.6 + 0.35 * nod) * axis(Y, 0.12 * drift_head(time));
    for (int k = 0; k < 2; ++k) {
      const Side& sd = sides[k];
      // Posture, plus the hands brought up and forward in the gesture space while speaking.
      const double raise = st.arm_raise + 0.3 * space * st.amplitude + 0.02 * drift_arm[k](time);
      const double forward = 0.2 + 0.3 * space * st.amplitude + 0.6 * beat[k];
      const double elbow = std::max(0.05, 0.3 + 0.8 * st.arm_raise + 0.7 * space * st.amplitude - 2.2 * beat[k]);
      gesture[sd.arm] = axis(Z, -sd.sign * raise) * axis(X, -forward) * axis(Y, sd.sign * (st.arm_spread * 0.5));
      gesture[sd.fore] = axis(X, -elbow) * axis(Y, sd.sign * 0.6 * spread[k]);
      gesture[sd.hand] = axis(X, 0.5 * beat[k] - 0.2 * space);
      // Fingers open while gesturing and curl at rest.
      const double curl = 0.15 + 0.3 * (1 - space) + 0.2 * beat[k];
      for (const int f : sd.fingers) gesture[f] = axis(Z, -sd.sign * curl);
    }
    for (int k = 0; k < skeleton.joints(); ++k) {
      out.motion.pos(t, k) = rest.pos(0, k);
      out.motion.rot(t, k) = rest.rot(0, k) * world.local(k, gesture[k]);
    }
    out.motion.pos(t, hips) += Vec3(1.5 * drift_x(time), 0, 1.0 * drift_z(time));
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
      std::ostringstream lines;
      for (const auto& w : take.words) lines << w.start << ' ' << w.end << ' ' << w.text << '\n';
      write_file_atomically(words, lines.str());
      ++written;
    }
  }
  return written;
}

DG_NAMESPACE_END
