// The checkpoints of one training run: files "ckpt-<step, 8 digits>.h5" in the run directory,
// of which the newest K are kept. Each file is written atomically elsewhere, so a directory
// only ever holds complete checkpoints (and, after a crash, perhaps a stray temporary file,
// which these functions ignore).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

struct CheckpointFile {
  int64_t step;
  std::string path;
};

// "ckpt-00012000.h5"
std::string checkpoint_file_name(int64_t step);
// The run's checkpoints, oldest first; an absent directory has none.
std::vector<CheckpointFile> list_checkpoints(const std::string& dir);
// The newest checkpoint's path, or "" when there is none.
std::string latest_checkpoint(const std::string& dir);
// Deletes all but the newest `keep_last` checkpoints of the steps up to `up_to_step` (the
// current step of the run that writes them) and returns the paths removed. Checkpoints of
// later steps are never this run's, so they are never deleted.
std::vector<std::string> prune_checkpoints(const std::string& dir, int64_t keep_last, int64_t up_to_step);

DG_NAMESPACE_END
