// DenoiserConfig <-> the JSON string stored in a checkpoint's `config` attribute (SPEC §8).
#pragma once
#include <string>

#include "nn/denoiser_config.hpp"

DG_NAMESPACE_BEGIN

std::string config_to_json(const DenoiserConfig& c);
// Missing keys keep their defaults; unknown keys and ill-typed values are errors naming the key.
// `where` names the source in messages (a file, "checkpoint X:config").
DenoiserConfig config_from_json(const std::string& json, const std::string& where);

DG_NAMESPACE_END
