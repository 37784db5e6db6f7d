// The job list of `dg-sample batch`: a CSV with a header row naming its columns.
//   required: audio, emotion, out
//   optional: words, emotion2, mix, intensity, seed, features_out
// Fields may be double-quoted ("a, b.wav"; "" inside quotes is a quote); blank lines and lines
// starting with '#' are skipped; relative paths are relative to the CSV's folder. Errors name
// the file and line.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "sample_job.hpp"

namespace dg {

// `default_seed` for rows without a seed column or value.
std::vector<SampleJob> read_jobs_csv(const std::string& path, uint64_t default_seed);

}  // namespace dg
