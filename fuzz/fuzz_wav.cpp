// The speech input path: a sound file (libsndfile) read, downmixed and resampled to 16 kHz.
#include "data/audio_io.hpp"
#include "fuzz_util.hpp"
#include "tensor/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const dgfuzz::InputFile in(data, size, ".wav");
  try {
    const dg::Audio a = dg::load_speech(in.path(), 16000);
    if (a.rate != 16000) __builtin_trap();
  } catch (const dg::Error&) {
  }
  return 0;
}
