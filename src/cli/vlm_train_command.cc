// `lcagent vlm-train`: trains the VLM on a `vlm-data` file and saves a model directory.
#include <cstdio>
#include <fstream>
#include <memory>

#include <fmt/format.h>
#include <torch/torch.h>

#include "cli/commands.h"
#include "core/error.h"
#include "vlm/clip_init.h"
#include "vlm/clip_tokenizer.h"
#include "vlm/detector.h"
#include "vlm/trainer.h"
#include "vlm/vlm_dataset.h"
#include "vlm/word_tokenizer.h"

namespace lcagent::cli {

void AddVlmTrainCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string data, eval, out;
    std::string init, init_config, tokenizer_file;
    int64_t limit = -1;
    int threads = 0;
    vlm::TrainConfig train;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("vlm-train", "Train the VLM (multi-label, boundary at gamma) and save a model directory");
  sub->add_option("--data", opt->data, "Training data (.h5 from `lcagent vlm-data`)")->required();
  sub->add_option("--out", opt->out, "Model directory to write (model.safetensors, config.json, tokenizer)")->required();
  sub->add_option("--eval", opt->eval, "Held-out data (.h5); default: a seeded split of --data");
  sub->add_option("--limit", opt->limit, "Use only the first N samples of --data");
  sub->add_option("--init", opt->init, "Start from OpenAI CLIP weights (.safetensors, OpenAI names)");
  sub->add_option("--init-config", opt->init_config, "config.json with the CLIP constructor arguments (with --init)");
  sub->add_option("--tokenizer-file", opt->tokenizer_file, "bpe_simple_vocab_16e6.txt.gz (with --init)");
  sub->add_option("--epochs", opt->train.epochs, "Passes over the data")->capture_default_str();
  sub->add_option("--batch", opt->train.batch_size, "Images per step")->capture_default_str();
  sub->add_option("--lr", opt->train.learning_rate, "Adam learning rate")->capture_default_str();
  sub->add_option("--gamma", opt->train.gamma, "Cosine threshold (saved in the config)")->capture_default_str();
  sub->add_option("--shift", opt->train.shift_pixels, "Augmentation: random shift of each view, pixels")->capture_default_str();
  sub->add_option("--holdout", opt->train.holdout_fraction, "Held-out share when --eval is absent")->capture_default_str();
  sub->add_option("--eval-every", opt->train.eval_every, "Evaluate the held-out set after every k-th epoch (and the last)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--seed", opt->train.seed, "Seed of the weights, the split and the shuffling")->capture_default_str();
  sub->add_option("--threads", opt->threads, "Torch intra-op threads (0: libtorch default)")->capture_default_str();
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    if (opt->threads > 0) torch::set_num_threads(opt->threads);
    const vlm::VlmDataset data = vlm::LoadVlmDataset(opt->data, opt->limit);
    std::unique_ptr<vlm::VlmDataset> eval;
    if (!opt->eval.empty()) eval = std::make_unique<vlm::VlmDataset>(vlm::LoadVlmDataset(opt->eval));
    torch::manual_seed(opt->train.seed);
    std::shared_ptr<const vlm::Tokenizer> tok;
    vlm::ClipModel model{nullptr};
    if (opt->init.empty()) {
      auto word = std::make_shared<vlm::WordTokenizer>(vlm::WordTokenizer::FromTexts(data.captions));
      vlm::ClipConfig c;
      c.num_views = static_cast<int>(data.images.size(1));
      c.image_resolution = static_cast<int>(data.images.size(2));
      c.vocab_size = static_cast<int>(word->VocabSize());
      c.eot_id = word->EotId();
      c.gamma = opt->train.gamma;
      model = vlm::ClipModel(c);
      tok = word;
    } else {
      if (opt->init_config.empty() || opt->tokenizer_file.empty()) {
        throw Error("--init needs --init-config (the CLIP config.json) and --tokenizer-file (bpe_simple_vocab_16e6.txt.gz)");
      }
      std::ifstream in(opt->init_config);
      if (!in) throw Error("cannot open --init-config '" + opt->init_config + "'");
      vlm::ClipConfig c = vlm::ClipConfigFromJson(nlohmann::json::parse(in), opt->init_config);
      c.num_views = static_cast<int>(data.images.size(1));
      c.image_resolution = static_cast<int>(data.images.size(2));
      c.gamma = opt->train.gamma;
      tok = std::make_shared<vlm::ClipTokenizer>(vlm::ClipTokenizer::Load(opt->tokenizer_file));
      model = vlm::ClipModel(c);
      const StateDictLoadReport r = vlm::InitFromClipWeights(model, opt->init);
      std::fprintf(stderr, "vlm-train: initialised %d tensors from %s\n", r.loaded, opt->init.c_str());
    }
    const vlm::TrainResult r = vlm::TrainVlm(model, *tok, data, eval.get(), opt->train);
    vlm::SaveModelDir(opt->out, model, *tok);
    nlohmann::json per_caption = nlohmann::json::array();
    for (std::size_t j = 0; j < data.captions.size(); ++j) {
      const auto& row = r.heldout.per_caption[j];
      const double p = row[0] + row[1] ? double(row[0]) / double(row[0] + row[1]) : 1.0;
      const double rc = row[0] + row[2] ? double(row[0]) / double(row[0] + row[2]) : 1.0;
      per_caption.push_back({{"caption", data.captions[j]}, {"tp", row[0]}, {"fp", row[1]}, {"fn", row[2]},
                             {"tn", row[3]}, {"precision", p}, {"recall", rc}});
    }
    nlohmann::json history = nlohmann::json::array();
    for (const vlm::EpochStats& e : r.history) {
      history.push_back({{"epoch", e.epoch}, {"train_loss", e.train_loss}, {"heldout_loss", e.heldout.loss},
                         {"precision", e.heldout.Precision()}, {"recall", e.heldout.Recall()},
                         {"logit_scale_exp", e.logit_scale_exp}});
    }
    const nlohmann::json j = {{"out", opt->out},
                              {"train_samples", r.train_samples},
                              {"heldout_samples", r.heldout_samples},
                              {"gamma", opt->train.gamma},
                              {"precision", r.heldout.Precision()},
                              {"recall", r.heldout.Recall()},
                              {"heldout_loss", r.heldout.loss},
                              {"train_samples_per_s", r.samples_per_second},
                              {"per_caption", per_caption},
                              {"history", history}};
    std::ofstream(opt->out + "/metrics.json") << j.dump(1) << "\n";
    PrintResult(global, j,
                fmt::format("vlm-train: {} train / {} held-out samples; held-out precision {:.4f}, recall {:.4f} at "
                            "gamma {}; model in {}\n",
                            r.train_samples, r.heldout_samples, r.heldout.Precision(), r.heldout.Recall(),
                            opt->train.gamma, opt->out));
  });
}

}  // namespace lcagent::cli
