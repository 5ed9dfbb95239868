// `lcagent vlm-train`: trains the VLM on a `vlm-data` file and saves a model directory.
#include <cstdio>
#include <filesystem>
#include <memory>

#include <fmt/format.h>
#include <torch/torch.h>

#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "cli/config_file.h"
#include "cli/logging.h"
#include "cli/vlm_model_options.h"
#include "core/error.h"
#include "core/files.h"
#include "vlm/detector.h"
#include "vlm/trainer.h"
#include "vlm/vlm_dataset.h"

namespace lcagent::cli {

void AddVlmTrainCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string data, eval, out, resume;
    vlm::ModelSpec model;
    int64_t limit = -1;
    int threads = 0;
    int checkpoint_every = 1;
    vlm::TrainConfig train;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("vlm-train", "Train the VLM (multi-label, boundary at gamma) and save a model directory");
  sub->add_option("--data", opt->data, "Training data (.h5 from `lcagent vlm-data`)")->required();
  sub->add_option("--out", opt->out, "Model directory to write (model.safetensors, config.json, tokenizer)")->required();
  sub->add_option("--eval", opt->eval, "Held-out data (.h5); default: a seeded split of --data");
  sub->add_option("--limit", opt->limit, "Use only the first N samples of --data");
  AddVlmModelFlags(*sub, opt->model);
  sub->add_option("--epochs", opt->train.epochs, "Passes over the data")->capture_default_str();
  sub->add_option("--batch", opt->train.batch_size, "Images per step")->capture_default_str();
  sub->add_option("--lr", opt->train.learning_rate, "Adam learning rate")->capture_default_str();
  sub->add_option("--gamma", opt->train.gamma, "Cosine threshold (saved in the config)")->capture_default_str();
  sub->add_option("--shift", opt->train.shift_pixels, "Augmentation: random shift of each view, pixels")->capture_default_str();
  sub->add_flag("--mirror", opt->train.mirror, "Augmentation: mirror half the training samples left-right");
  sub->add_option("--pos-weight", opt->train.pos_weight, "Weight of the true (image, caption) pairs in the loss (< 1 trades recall for precision)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--state-loss", opt->train.state_loss_weight,
                  "Weight of the auxiliary loss that regresses the simulator state (object and tool positions) from the "
                  "image embedding during training (needs /states in --data, which `lcagent vlm-data` writes); 0: off")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--weight-decay", opt->train.weight_decay, "Adam L2 term")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--holdout", opt->train.holdout_fraction, "Held-out share when --eval is absent")->capture_default_str();
  sub->add_option("--eval-every", opt->train.eval_every, "Evaluate the held-out set after every k-th epoch (and the last)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--seed", opt->train.seed, "Seed of the weights, the split and the shuffling")->capture_default_str();
  sub->add_option("--threads", opt->threads, "Torch intra-op threads (0: libtorch default)")->capture_default_str();
  sub->add_option("--checkpoint-every", opt->checkpoint_every,
                  "Save OUT/checkpoint/ (weights, Adam, RNG, epoch) after every k-th epoch and the last; 0: never")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--resume", opt->resume,
                  "Continue an interrupted run from its checkpoint (its --out directory or the checkpoint directory); "
                  "same data, options and --threads give the weights of an uninterrupted run");
  sub->add_option("--stop-after", opt->train.stop_after_epoch,
                  "Stop after this epoch (checkpointed; continue later with --resume)")->check(CLI::PositiveNumber);
  AddJsonFlag(*sub, global);
  AddConfigFileOptions(*sub);
  sub->callback([opt, sub, &global] {
    opt->train.progress = !global.quiet;
    if (opt->threads > 0) torch::set_num_threads(opt->threads);
    const vlm::VlmDataset data = vlm::LoadVlmDataset(opt->data, opt->limit);
    std::unique_ptr<vlm::VlmDataset> eval;
    if (!opt->eval.empty()) eval = std::make_unique<vlm::VlmDataset>(vlm::LoadVlmDataset(opt->eval));
    torch::manual_seed(opt->train.seed);
    if (!opt->resume.empty()) {
      const std::string nested = opt->resume + "/checkpoint";
      opt->train.resume_from = std::filesystem::is_directory(nested) ? nested : opt->resume;
    }
    if (opt->checkpoint_every > 0) {
      opt->train.checkpoint_dir = opt->out + "/checkpoint";
      opt->train.checkpoint_every = opt->checkpoint_every;
    }
    const vlm::BuiltModel built = vlm::BuildModel(opt->model, data, opt->train.gamma, /*load_weights=*/opt->resume.empty());
    if (built.initialised_tensors > 0) spdlog::info("initialised {} tensors from {}", built.initialised_tensors, opt->model.init);
    vlm::ClipModel model = built.model;
    const std::shared_ptr<const vlm::Tokenizer> tok = built.tokenizer;
    LogToRunDirectory(opt->out);  // once the data and the model are known good: no directory on a refusal
    if (opt->resume.empty()) WriteCommandConfig(*sub, opt->out);
    const vlm::TrainResult r = vlm::TrainVlm(model, *tok, data, eval.get(), opt->train);
    vlm::SaveModelDir(opt->out, model, *tok);
    nlohmann::json history = nlohmann::json::array();
    for (const vlm::EpochStats& e : r.history) {
      history.push_back({{"epoch", e.epoch}, {"train_loss", e.train_loss}, {"train_state_loss", e.train_state_loss},
                         {"heldout_loss", e.heldout.loss},
                         {"precision", e.heldout.Precision()}, {"recall", e.heldout.Recall()},
                         {"logit_scale_exp", e.logit_scale_exp}});
    }
    const nlohmann::json j = {{"out", opt->out},
                              {"epochs", opt->train.epochs},
                              {"epochs_done", r.epochs_done},
                              {"resumed_from_epoch", r.resumed_from_epoch},
                              {"train_samples", r.train_samples},
                              {"heldout_samples", r.heldout_samples},
                              {"gamma", opt->train.gamma},
                              {"state_loss_weight", opt->train.state_loss_weight},
                              {"precision", r.heldout.Precision()},
                              {"recall", r.heldout.Recall()},
                              {"heldout_loss", r.heldout.loss},
                              {"train_samples_per_s", r.samples_per_second},
                              {"per_caption", vlm::PerCaptionJson(r.heldout, data.captions)},
                              {"history", history}};
    WriteTextFile(opt->out + "/metrics.json", j.dump(1) + "\n");
    PrintResult(global, j,
                fmt::format("vlm-train: {} train / {} held-out samples, epoch {}/{}; held-out precision {:.4f}, "
                            "recall {:.4f} at gamma {}; model in {}\n",
                            r.train_samples, r.heldout_samples, r.epochs_done, opt->train.epochs, r.heldout.Precision(),
                            r.heldout.Recall(), opt->train.gamma, opt->out));
  });
}

}  // namespace lcagent::cli
