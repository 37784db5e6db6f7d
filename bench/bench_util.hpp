// Shared helpers for the benchmarks: robust timing, peak RSS, and running the PyTorch reference.
#pragma once
#include <cxxopts.hpp>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace dg::bench {

// Median seconds per call of fn over `reps` timed batches, after a warm-up; each batch runs fn
// enough times to last about min_seconds / reps.
double time_per_call(const std::function<void()>& fn, double min_seconds = 0.5, int reps = 5);

// Peak resident set size of this process in MiB (VmHWM).
double peak_rss_mib();

// Runs this benchmark program again with `args` (e.g. a probe that measures one thing in a
// fresh process) and returns its stdout ("" if it failed).
std::string run_self(const std::string& args);

// Whether /usr/bin/python3 can import torch (the reference is optional: Debian's python3-torch).
bool torch_available();

// Declares --no-torch (skip the PyTorch reference) for the benchmarks that run one.
void add_no_torch_option(cxxopts::Options& opts);

// Runs a reference script in bench/reference/ with /usr/bin/python3 and returns its stdout
// ("" if it failed). Lines of the form key=value are easy to parse with parse_value().
std::string run_reference(const std::string& script, const std::string& args);
// The value of `key=` in the text, or NaN.
double parse_value(const std::string& text, const std::string& key);

}  // namespace dg::bench
