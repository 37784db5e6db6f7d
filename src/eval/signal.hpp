// One-dimensional signal statistics the metrics are built from: Pearson correlation, a centred
// moving average, and the speech loudness envelope on the motion frame grid.
#pragma once
#include <cstdint>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

double mean_of(const std::vector<double>& x);  // a dg::Error when empty

// Pearson's r of two equally long series; NaN when either is constant (r is undefined there),
// a dg::Error for different lengths or fewer than 2 values.
double pearson_r(const std::vector<double>& a, const std::vector<double>& b);

// Centred moving average over `window` frames (odd; the window shrinks at the ends, so the
// output has the input's length and no edge bias toward zero).
std::vector<double> centred_moving_average(const std::vector<double>& x, int window);

// The odd window a duration covers at a frame rate: 2·round(seconds·fps/2) + 1 frames
// (0.5 s at 20 fps: 11 frames).
int centred_window(double seconds, double fps);

// The RMS amplitude of `samples` (at `rate`) in each of `frames` frames of 1/fps seconds
// (frame k covers [k/fps, (k+1)/fps)); frames beyond the end of the audio are 0.
std::vector<double> rms_envelope(const std::vector<float>& samples, int rate, double fps, int64_t frames);

DG_NAMESPACE_END
