// The speech every part of the project sees: mono, 16 kHz, and (SPEC §7 [ours]) one static
// EBU R128 gain to −23 LUFS, applied identically when building datasets and when sampling.
#pragma once
#include <string>

#include "data/audio_io.hpp"

DG_NAMESPACE_BEGIN

struct SpeechInputOptions {
  int rate = 16000;
  bool normalise_loudness = true;
  double target_lufs = -23.0;
};

// Reads, downmixes, resamples and normalises. Files shorter than 400 ms (too short to
// measure) keep their level.
Audio prepare_speech(const std::string& path, const SpeechInputOptions& options = {});

DG_NAMESPACE_END
