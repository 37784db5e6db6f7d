// The published model sizes and DSG's parameter names.
#include <catch2/catch.hpp>
#include <map>
#include <set>

#include "nn/denoiser.hpp"

using namespace dg;

TEST_CASE("parameter count: 9,001,781 without text, 9,021,045 with text") {
  Generator init(0);
  DenoiserConfig dsg;
  Denoiser a(dsg, init);
  CHECK(a.parameter_count() == 9001781);
  DenoiserConfig dg;
  dg.text_dim = 300;
  Denoiser b(dg, init);
  CHECK(b.parameter_count() == 9021045);
}

TEST_CASE("parameter names and shapes are DSG's PyTorch state_dict entries") {
  Generator init(0);
  DenoiserConfig c;
  c.text_dim = 300;
  Denoiser m(c, init);
  std::map<std::string, Shape> got;
  for (auto& [n, p] : m.named_parameters()) got[n] = p.shape();
  std::map<std::string, Shape> want = {
      {"embed_timestep.time_embed.0.weight", {256, 256}}, {"embed_timestep.time_embed.0.bias", {256}},
      {"embed_timestep.time_embed.2.weight", {256, 256}}, {"embed_timestep.time_embed.2.bias", {256}},
      {"embed_style.weight", {64, 6}}, {"embed_style.bias", {64}},
      {"embed_text.weight", {192, 9128}}, {"embed_text.bias", {192}},
      {"WavEncoder.audio_feature_map.weight", {64, 1024}}, {"WavEncoder.audio_feature_map.bias", {64}},
      {"text_linear_encoder.text_feature_map.weight", {64, 300}}, {"text_linear_encoder.text_feature_map.bias", {64}},
      {"input_process.poseEmbedding.weight", {256, 1141}}, {"input_process.poseEmbedding.bias", {256}},
      {"input_process2.weight", {256, 576}}, {"input_process2.bias", {256}},
      {"output_process.poseFinal.weight", {1141, 256}}, {"output_process.poseFinal.bias", {1141}},
  };
  for (int i = 0; i < 8; ++i) {
    const std::string l = "seqTransEncoder.layers." + std::to_string(i) + ".";
    want[l + "self_attn.in_proj_weight"] = {768, 256};
    want[l + "self_attn.in_proj_bias"] = {768};
    want[l + "self_attn.out_proj.weight"] = {256, 256};
    want[l + "self_attn.out_proj.bias"] = {256};
    want[l + "linear1.weight"] = {1024, 256};
    want[l + "linear1.bias"] = {1024};
    want[l + "linear2.weight"] = {256, 1024};
    want[l + "linear2.bias"] = {256};
    for (const char* n : {"norm1.weight", "norm1.bias", "norm2.weight", "norm2.bias"}) want[l + n] = {256};
  }
  CHECK(got == want);
}
