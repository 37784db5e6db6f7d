// The checkpoint's root attributes and configuration, apart from the model code: the HDF5
// fuzz target (fuzz/fuzz_h5.cpp) links this without the layers.
#include "nn/checkpoint.hpp"
#include "nn/config_json.hpp"

DG_NAMESPACE_BEGIN

DenoiserConfig read_checkpoint_config(const H5File& f) {
  DG_CHECK(f.has_attr("/", "format") && f.attr_string("/", "format") == kCheckpointFormat, f.filename(),
           ": not a DeepGesture checkpoint (root attribute format != \"", kCheckpointFormat, "\")");
  DG_CHECK(f.has_attr("/", "version") && f.attr_int("/", "version") == kCheckpointVersion, f.filename(),
           ": unsupported checkpoint version (expected ", kCheckpointVersion, ")");
  DG_CHECK(f.has_attr("/", "config"), f.filename(), ": checkpoint has no config attribute");
  return config_from_json(f.attr_string("/", "config"), f.filename() + ":config");
}

DG_NAMESPACE_END
