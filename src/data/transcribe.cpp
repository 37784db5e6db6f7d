#include "data/transcribe.hpp"

#include <pocketsphinx.h>
#include <sphinxbase/err.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>

#include "data/speech_input.hpp"
#include "tensor/error.hpp"

#ifndef DG_POCKETSPHINX_MODELDIR
#define DG_POCKETSPHINX_MODELDIR "/usr/share/pocketsphinx/model"
#endif

DG_NAMESPACE_BEGIN

namespace fs = std::filesystem;

namespace {

// PocketSphinx logs every step to stderr through one process-wide callback. We keep quiet and
// remember this thread's last error, so a failure can say what went wrong.
thread_local std::string last_sphinx_error;

void sphinx_log(void*, err_lvl_t level, const char* fmt, ...) {
  if (level < ERR_ERROR) return;
  char msg[1024];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  std::string m = msg;
  while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
  // A failure logs its cause first and then its consequence: keep both.
  last_sphinx_error += (last_sphinx_error.empty() ? "" : "; ") + m;
}

void quiet_pocketsphinx() {
  static std::once_flag once;
  std::call_once(once, [] {
    err_set_logfp(nullptr);  // also silences the configuration dump, which goes to the log file
    err_set_callback(sphinx_log, nullptr);
  });
}

std::string sphinx_error() {
  return last_sphinx_error.empty() ? std::string("no message from PocketSphinx") : last_sphinx_error;
}

std::vector<std::string> model_search_dirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("DG_POCKETSPHINX_MODEL_DIR"); env && *env) dirs.push_back(env);
  for (const char* d : {DG_POCKETSPHINX_MODELDIR, "/usr/share/pocketsphinx/model", "/usr/local/share/pocketsphinx/model"})
    if (std::find(dirs.begin(), dirs.end(), d) == dirs.end()) dirs.push_back(d);
  return dirs;
}

bool is_acoustic_model(const fs::path& p) { return fs::is_regular_file(p / "mdef") && fs::is_regular_file(p / "means"); }

// "<s>", "</s>", "<sil>", "[NOISE]", "++BREATH++" -> ""; "read(2)" -> "read".
std::string spoken_word(const char* raw) {
  std::string w = raw ? raw : "";
  if (w.empty() || w[0] == '<' || w[0] == '[' || w[0] == '+') return "";
  if (const size_t p = w.find('('); p != std::string::npos && p > 0 && w.back() == ')') w.resize(p);
  return w;
}

}  // namespace

PocketSphinxModel find_pocketsphinx_model(const PocketSphinxModel& given) {
  PocketSphinxModel m = given;
  if (!m.acoustic_model.empty())
    DG_CHECK(is_acoustic_model(m.acoustic_model), "'", m.acoustic_model,
             "' is not a PocketSphinx acoustic model folder (no mdef and means in it)");
  if (!m.dictionary.empty()) DG_CHECK(fs::is_regular_file(m.dictionary), "'", m.dictionary, "': no such dictionary file");
  if (!m.language_model.empty())
    DG_CHECK(fs::is_regular_file(m.language_model), "'", m.language_model, "': no such language model file");
  const std::vector<std::string> dirs = model_search_dirs();
  for (const std::string& d : dirs) {
    const fs::path en = fs::path(d) / "en-us";
    if (m.acoustic_model.empty() && is_acoustic_model(en / "en-us")) m.acoustic_model = (en / "en-us").string();
    if (m.dictionary.empty() && fs::is_regular_file(en / "cmudict-en-us.dict"))
      m.dictionary = (en / "cmudict-en-us.dict").string();
    if (m.language_model.empty() && fs::is_regular_file(en / "en-us.lm.bin"))
      m.language_model = (en / "en-us.lm.bin").string();
  }
  if (m.acoustic_model.empty() || m.dictionary.empty() || m.language_model.empty()) {
    std::string looked;
    for (const std::string& d : dirs) looked += (looked.empty() ? "" : ", ") + d + "/en-us";
    DG_FAIL("PocketSphinx's US-English model was not found (no ",
            m.acoustic_model.empty() ? "acoustic model" : m.dictionary.empty() ? "dictionary" : "language model",
            " in ", looked, "): install Debian's pocketsphinx-en-us, set DG_POCKETSPHINX_MODEL_DIR, "
            "or give the acoustic model folder, dictionary and language model explicitly");
  }
  return m;
}

bool pocketsphinx_model_available() {
  try {
    find_pocketsphinx_model();
    return true;
  } catch (const Error&) {
    return false;
  }
}

struct Transcriber::Decoder {
  cmd_ln_t* config = nullptr;
  ps_decoder_t* ps = nullptr;
  int frame_rate = 100;  // frames per second of the word times
  double sample_rate = 16000;
  ~Decoder() {
    if (ps) ps_free(ps);
    if (config) cmd_ln_free_r(config);
  }
};

Transcriber::Transcriber(const TranscriberOptions& o) : model_(find_pocketsphinx_model(o.model)), pieces_(o.pieces) {
  quiet_pocketsphinx();
  // Our own pause splitter decides what is speech, so PocketSphinx's VAD (which drops frames and
  // with them the word times' reference) stays off.
  std::map<std::string, std::string> args = {
      {"-hmm", model_.acoustic_model}, {"-dict", model_.dictionary}, {"-lm", model_.language_model},
      {"-remove_silence", "no"}};
  for (const auto& [name, value] : o.decoder_args) {
    DG_CHECK(name.size() > 1 && name[0] == '-', "decoder setting '", name, "' must start with '-' (as in -beam)");
    args[name] = value;
  }
  std::vector<std::string> words;
  for (const auto& [name, value] : args) words.push_back(name), words.push_back(value);
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());

  decoder_ = std::make_unique<Decoder>();
  last_sphinx_error.clear();
  decoder_->config = cmd_ln_parse_r(nullptr, ps_args(), static_cast<int32>(argv.size()), argv.data(), TRUE);
  DG_CHECK(decoder_->config, "PocketSphinx rejected the decoder settings: ", sphinx_error());
  decoder_->ps = ps_init(decoder_->config);
  DG_CHECK(decoder_->ps, "PocketSphinx could not load the model (", model_.acoustic_model, ", ", model_.dictionary,
           ", ", model_.language_model, "): ", sphinx_error());
  decoder_->frame_rate = cmd_ln_int32_r(decoder_->config, "-frate");
  decoder_->sample_rate = cmd_ln_float32_r(decoder_->config, "-samprate");
  DG_CHECK(decoder_->frame_rate > 0, "PocketSphinx: bad -frate ", decoder_->frame_rate);
}

Transcriber::~Transcriber() = default;

void Transcriber::decode_piece(const float* x, int64_t n, double offset_s, std::vector<TimedWord>& out) {
  std::vector<int16> pcm(static_cast<size_t>(n));  // (n,) the decoder's 16-bit input
  for (int64_t i = 0; i < n; ++i) pcm[i] = static_cast<int16>(std::lround(std::clamp(x[i], -1.0f, 1.0f) * 32767.0f));
  ps_decoder_t* ps = decoder_->ps;
  last_sphinx_error.clear();
  DG_CHECK(ps_start_utt(ps) >= 0, "PocketSphinx could not start an utterance: ", sphinx_error());
  // full_utt: the whole piece at once, so the cepstral mean is the piece's own (batch CMN).
  const int rc = ps_process_raw(ps, pcm.data(), pcm.size(), FALSE, TRUE);
  DG_CHECK(ps_end_utt(ps) >= 0 && rc >= 0, "PocketSphinx failed to decode ", n / decoder_->sample_rate,
           " s of speech at ", offset_s, " s: ", sphinx_error());
  const double frame_s = 1.0 / decoder_->frame_rate;
  for (ps_seg_t* seg = ps_seg_iter(ps); seg; seg = ps_seg_next(seg)) {
    std::string w = spoken_word(ps_seg_word(seg));
    if (w.empty()) continue;
    int first = 0, last = 0;  // frames, inclusive
    ps_seg_frames(seg, &first, &last);
    out.push_back({offset_s + first * frame_s, offset_s + (last + 1) * frame_s, std::move(w)});
  }
}

std::vector<TimedWord> Transcriber::transcribe(const Audio& speech, const TranscribeProgress& progress) {
  DG_CHECK(speech.rate == static_cast<int>(decoder_->sample_rate), "the transcriber takes ", decoder_->sample_rate,
           " Hz speech, got ", speech.rate, " Hz (resample it first: prepare_speech does)");
  for (size_t i = 0; i < speech.samples.size(); ++i)
    DG_CHECK(std::isfinite(speech.samples[i]), "speech sample ", i, " (at ", double(i) / speech.rate,
             " s) is not a number");
  std::vector<TimedWord> words;
  const double total_s = speech.seconds();
  for (const SpeechPiece& p : split_at_pauses(speech.samples, speech.rate, pieces_)) {
    decode_piece(speech.samples.data() + p.begin, p.end - p.begin, double(p.begin) / speech.rate, words);
    if (progress) progress(double(p.end) / speech.rate, total_s);
  }
  if (progress) progress(total_s, total_s);
  return words;
}

std::vector<TimedWord> transcribe_file(Transcriber& transcriber, const std::string& path,
                                       const TranscribeProgress& progress) {
  const Audio speech = prepare_speech(path);
  try {
    return transcriber.transcribe(speech, progress);
  } catch (const Error& e) {
    DG_FAIL(path, ": ", e.what());
  }
}

DG_NAMESPACE_END
