// The training run's options (train/training_run.hpp) from a run configuration: the one
// translation of train.* and diffusion.* keys, shared by dg-train and dg-bench train so that
// the benchmark times the run dg-train makes.
#pragma once
#include "config.hpp"
#include "train/training_run.hpp"

DG_NAMESPACE_BEGIN

TrainingRunOptions training_run_options(const Config& config);

DG_NAMESPACE_END
