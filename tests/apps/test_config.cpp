// The YAML run configuration: defaults, strict errors naming key and file, overrides, round trip.
#include <catch2/catch.hpp>
#include <fstream>

#include "config.hpp"

using namespace dg;
using Catch::Contains;

TEST_CASE("config: an empty document gives the SPEC §3 defaults", "[config]") {
  const Config c = parse_config("", "empty.yaml");
  CHECK(c.train.batch_size == 300);
  CHECK(c.train.lr == 3e-5);
  CHECK(c.train.weight_decay == 0.0);
  CHECK(c.train.p_style_mask == 0.1);
  CHECK(c.train.p_seed_mask == 0.1);
  CHECK(c.diffusion.steps == 1000);
  CHECK(c.model.latent_dim == 256);
  CHECK(c.model.audio_dim == 1024);
  CHECK(c.model.text_dim == 0);
}

TEST_CASE("config: values are read and the data section sets the model's input widths", "[config]") {
  const Config c = parse_config(
      "model:\n  latent_dim: 64\n  style_latent: 16\n  layers: 2\n  styles: [A, B]\n"
      "data:\n  dataset: x.h5\n  audio_feature: zeggs-logmel81\n  audio_dim: 81\n  text: true\n"
      "train:\n  batch_size: 16\n  lr: 1e-3\n",
      "a.yaml");
  CHECK(c.model.latent_dim == 64);
  CHECK(c.model.layers == 2);
  CHECK(c.model.styles == std::vector<std::string>{"A", "B"});
  CHECK(c.model.audio_dim == 81);
  CHECK(c.model.text_dim == 300);
  CHECK(c.data.dataset == "x.h5");
  CHECK(c.train.batch_size == 16);
  CHECK(c.train.lr == 1e-3);
}

TEST_CASE("config: errors name the key and the file (with the line)", "[config]") {
  CHECK_THROWS_WITH(parse_config("train:\n  batch_sise: 4\n", "cfg/a.yaml"),
                    Contains("cfg/a.yaml:2") && Contains("unknown key 'train.batch_sise'") && Contains("batch_size"));
  CHECK_THROWS_WITH(parse_config("trian:\n  steps: 4\n", "a.yaml"), Contains("a.yaml:1") && Contains("unknown section 'trian'"));
  CHECK_THROWS_WITH(parse_config("train:\n  steps: four\n", "a.yaml"),
                    Contains("a.yaml:2") && Contains("train.steps") && Contains("expected an integer") && Contains("'four'"));
  CHECK_THROWS_WITH(parse_config("train:\n  batch_size: 2.5\n", "a.yaml"), Contains("train.batch_size") && Contains("integer"));
  CHECK_THROWS_WITH(parse_config("train:\n  batch_size: 0\n", "a.yaml"), Contains("train.batch_size") && Contains("out of range"));
  CHECK_THROWS_WITH(parse_config("train:\n  p_seed_mask: 1.5\n", "a.yaml"), Contains("train.p_seed_mask") && Contains("out of range"));
  CHECK_THROWS_WITH(parse_config("train:\n  lr: 0\n", "a.yaml"), Contains("train.lr") && Contains("out of range"));
  CHECK_THROWS_WITH(parse_config("data:\n  text: maybe\n", "a.yaml"), Contains("data.text") && Contains("true or false"));
  CHECK_THROWS_WITH(parse_config("data:\n  audio_feature: mfcc\n", "a.yaml"), Contains("data.audio_feature") && Contains("precomputed"));
  CHECK_THROWS_WITH(parse_config("data:\n  load: lazy\n", "a.yaml"), Contains("data.load") && Contains("stream"));
  CHECK_THROWS_WITH(parse_config("train:\n  precision: fp16\n", "a.yaml"),
                    Contains("train.precision") && Contains("float32, bf16"));
  CHECK_THROWS_WITH(parse_config("train:\n  velocity_loss: -1\n", "a.yaml"),
                    Contains("train.velocity_loss") && Contains("out of range"));
  CHECK(parse_config("train:\n  velocity_loss: 2.5\n", "a.yaml").train.velocity_loss == 2.5);
  // The learning-rate schedule.
  const Config lr = parse_config("train:\n  lr: 1e-3\n  lr_decay: cosine\n  lr_final: 1e-5\n  warmup_steps: 10\n  steps: 100\n", "a.yaml");
  CHECK(lr.train.lr_decay == "cosine");
  CHECK(lr.train.lr_final == 1e-5);
  CHECK(lr.train.warmup_steps == 10);
  CHECK(parse_config("", "a.yaml").train.lr_decay == "constant");
  CHECK_THROWS_WITH(parse_config("train:\n  lr_decay: linear\n", "a.yaml"), Contains("train.lr_decay") && Contains("cosine"));
  CHECK_THROWS_WITH(parse_config("train:\n  lr: 1e-4\n  lr_final: 1e-3\n", "a.yaml"),
                    Contains("a.yaml") && Contains("train.lr_final") && Contains("must not exceed train.lr"));
  CHECK_THROWS_WITH(parse_config("train:\n  steps: 10\n  warmup_steps: 11\n", "a.yaml"),
                    Contains("train.warmup_steps") && Contains("must not exceed train.steps"));
  CHECK_THROWS_WITH(parse_config("train:\n  warmup_steps: -1\n", "a.yaml"), Contains("train.warmup_steps") && Contains("out of range"));
  // The sample section: how the model is best sampled (recorded in its checkpoints).
  const Config s = parse_config("data:\n  audio_feature: zeggs-logmel81\n  audio_dim: 81\nsample:\n  eta: 1\n  guidance: 1.5\n  guide_against: silence\n  smooth_window: 7\n", "a.yaml");
  CHECK(s.sample.eta == 1.0);
  CHECK(s.sample.guidance == 1.5);
  CHECK(s.sample.guide_against == "silence");
  CHECK(s.sample.smooth_window == 7);
  CHECK(parse_config("", "a.yaml").sample.smooth_window == 15);  // the programs' own defaults
  CHECK(parse_config("sample:\n  smooth_window: 0\n", "a.yaml").sample.smooth_window == 0);  // no smoothing
  CHECK_THROWS_WITH(parse_config("sample:\n  smooth_window: 8\n", "a.yaml"), Contains("sample.smooth_window") && Contains("odd"));
  CHECK_THROWS_WITH(parse_config("sample:\n  smooth_window: 5\n  smooth_order: 5\n", "a.yaml"), Contains("sample.smooth_order"));
  CHECK_THROWS_WITH(parse_config("sample:\n  guide_against: audio\n", "a.yaml"),
                    Contains("sample.guide_against") && Contains("silence"));
  CHECK_THROWS_WITH(parse_config("sample:\n  eta: -1\n", "a.yaml"), Contains("sample.eta") && Contains("out of range"));
  CHECK(parse_config("", "a.yaml").sample.steps == 0);  // dg-sample's own default
  CHECK(parse_config("sample:\n  steps: 100\n", "a.yaml").sample.steps == 100);
  CHECK_THROWS_WITH(parse_config("sample:\n  steps: -1\n", "a.yaml"), Contains("sample.steps") && Contains("out of range"));
  CHECK_THROWS_WITH(parse_config("diffusion:\n  steps: 100\nsample:\n  steps: 101\n", "a.yaml"),
                    Contains("a.yaml") && Contains("sample.steps (101) exceeds diffusion.steps (100)"));
  CHECK_THROWS_WITH(parse_config("data:\n  audio_feature: precomputed\nsample:\n  guidance: 2\n  guide_against: silence\n", "a.yaml"),
                    Contains("sample.guide_against: silence") && Contains("data.audio_feature is 'precomputed'"));
  CHECK(parse_config("data:\n  load: stream\n", "a.yaml").data.load == "stream");
  CHECK_THROWS_WITH(parse_config("model:\n  styles: Happy\n", "a.yaml"), Contains("model.styles") && Contains("list"));
  CHECK_THROWS_WITH(parse_config("model:\n  styles: [A, A]\n", "a.yaml"), Contains("model.styles") && Contains("twice"));
  CHECK_THROWS_WITH(parse_config("train:\n  steps:\n", "a.yaml"), Contains("train.steps") && Contains("no value"));
  CHECK_THROWS_WITH(parse_config("train: [1, 2]\n", "a.yaml"), Contains("a.yaml:1") && Contains("'train' must be a mapping"));
  CHECK_THROWS_WITH(parse_config("train:\n  steps: [\n", "a.yaml"), Contains("a.yaml") && Contains("YAML syntax error"));
  // Relations between keys.
  CHECK_THROWS_WITH(parse_config("model:\n  n_poses: 90\n", "a.yaml"),
                    Contains("a.yaml") && Contains("model.n_poses") && Contains("model.attention_window"));
  CHECK_THROWS_WITH(parse_config("model:\n  latent_dim: 60\n  style_latent: 60\n", "a.yaml"), Contains("model.style_latent"));
}

TEST_CASE("config: --set overrides apply in order and are checked like the file", "[config]") {
  const Config c = parse_config("train:\n  batch_size: 8\n", "a.yaml",
                                {"train.batch_size=16", "data.text=true", "train.output_dir=runs/x", "train.lr=2e-4"});
  CHECK(c.train.batch_size == 16);
  CHECK(c.model.text_dim == 300);
  CHECK(c.train.output_dir == "runs/x");
  CHECK(c.train.lr == 2e-4);
  CHECK_THROWS_WITH(parse_config("", "a.yaml", {"train.batch_size=x"}),
                    Contains("--set train.batch_size=x") && Contains("train.batch_size") && Contains("integer"));
  CHECK_THROWS_WITH(parse_config("", "a.yaml", {"train.nope=1"}), Contains("unknown key 'train.nope'"));
  CHECK_THROWS_WITH(parse_config("", "a.yaml", {"batch_size=1"}), Contains("section.key=value"));
  CHECK_THROWS_WITH(parse_config("", "a.yaml", {"train.batch_size"}), Contains("section.key=value"));
}

TEST_CASE("config: to_yaml round-trips every value exactly", "[config]") {
  Config c = parse_config("model:\n  latent_dim: 96\n  styles: [x, y, z]\ndata:\n  dataset: \"a b.h5\"\n  text: true\n",
                          "a.yaml", {"train.lr=3e-5", "train.weight_decay=0.01", "train.seed=42", "model.dropout=0"});
  const std::string text = to_yaml(c);
  CHECK_THAT(text, Contains("lr: 3e-05"));
  const Config d = parse_config(text, "round-trip");
  CHECK(to_yaml(d) == text);
  CHECK(d.model.latent_dim == 96);
  CHECK(d.model.styles == c.model.styles);
  CHECK(d.data.dataset == "a b.h5");
  CHECK(d.train.lr == c.train.lr);
  CHECK(d.train.weight_decay == 0.01);
  CHECK(d.model.dropout == 0.0);
  CHECK(d.train.seed == 42);
}

TEST_CASE("config: the shipped configs load", "[config]") {
  const std::string dir = std::string(DG_SOURCE_DIR) + "/configs/";
  const Config z = load_config(dir + "zeroeggs.yaml");
  CHECK(z.train.batch_size == 300);
  CHECK(z.train.lr == 3e-5);
  CHECK(z.model.audio_dim == 1024);
  CHECK(z.model.text_dim == 0);
  CHECK(z.model.latent_dim == 256);
  CHECK(z.model.layers == 8);
  const Config g = load_config(dir + "deepgesture.yaml");
  CHECK(g.train.batch_size == 640);
  CHECK(g.model.text_dim == 300);
  const Config q = load_config(dir + "quickstart.yaml");
  CHECK(q.model.latent_dim <= 128);
  CHECK(q.model.layers <= 4);
  CHECK(q.train.lr > z.train.lr);
  CHECK_THROWS_WITH(load_config(dir + "missing.yaml"), Contains("missing.yaml") && Contains("no such configuration file"));
}
