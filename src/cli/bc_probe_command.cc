// `lcagent bc-probe BUFFER`: what BC learns from a run's own buffer at positions it has not seen
// (agent/bc_probe.h).
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "agent/agent_config.h"
#include "agent/bc_probe.h"
#include "cli/agent_options.h"
#include "cli/commands.h"
#include "core/color.h"

namespace lcagent::cli {

void AddBcProbeCommand(CLI::App& app, const GlobalOptions& global) {
  struct Options {
    std::string buffer, object = "red";
    agent::BcProbeConfig probe;
  };
  auto opt = std::make_shared<Options>();
  opt->probe.bc = agent::AgentBcDefaults();
  CLI::App* sub = app.add_subcommand(
      "bc-probe",
      "Train a fresh policy by BC on part of a run's buffer and test its greedy picks at object positions it has not "
      "seen: the buffer's labels against clean ones, with or without the scene's symmetries");
  sub->add_option("buffer", opt->buffer, "A task buffer: RUN/checkpoints/round_NNNNNN/buffer.safetensors")->required();
  sub->add_option("--labels", opt->probe.labels,
                  "What the nothing-held states are trained on: buffer (their own cells), centre (the object's centre "
                  "cell) or spread (the centre plus a random offset within --grasp-radius)")
      ->capture_default_str()
      ->check(CLI::IsMember(std::vector<std::string>(std::begin(agent::kBcProbeLabels), std::end(agent::kBcProbeLabels))));
  std::vector<std::string> colors;
  for (Color col : kAllColors) colors.emplace_back(ColorName(col));
  sub->add_option("--object", opt->object, "The object the picks are judged against")
      ->capture_default_str()->check(CLI::IsMember(colors));
  sub->add_option("--steps", opt->probe.steps, "BC steps")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--square", opt->probe.square, "Side (m) of the checkerboard that splits train from test by the object's xy")
      ->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--grasp-radius", opt->probe.grasp_radius, "A pick within this (m) of the object's centre counts as on it")
      ->capture_default_str()->check(CLI::PositiveNumber);
  AddPolicyHeadOptions(*sub, opt->probe.policy);
  sub->add_option("--grid", opt->probe.policy.grid, "K of the K x K action grid (the run's)")->capture_default_str();
  AddBcAugmentOptions(*sub, opt->probe.augment.symmetries, opt->probe.augment.shift_cells);
  sub->add_option("--batch", opt->probe.bc.batch_size, "BC minibatch size")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--lr", opt->probe.bc.learning_rate, "BC Adam learning rate")->capture_default_str();
  sub->add_option("--seed", opt->probe.seed, "Seed of the policy's init, the minibatches and the offsets")->capture_default_str();
  AddJsonFlag(*sub, global);
  sub->callback([opt, &global] {
    agent::BcProbeConfig c = opt->probe;
    c.object = ParseColor(opt->object);
    const auto progress = [&](int step, const agent::BcProbeResult& r) {
      if (!global.quiet) {
        fmt::print(stderr, "bc-probe: step {}/{} | loss {:.3f} | greedy picks on {}: train {:.3f}, unseen positions {:.3f}\n",
                   step, c.steps, r.loss, opt->object, r.train_on_object, r.test_on_object);
      }
    };
    const agent::BcProbeResult r = agent::RunBcProbe(opt->buffer, c, progress);
    const nlohmann::json j = {{"buffer", opt->buffer},
                              {"labels", c.labels},
                              {"object", opt->object},
                              {"head", c.policy.head},
                              {"bc_symmetry", c.augment.symmetries},
                              {"bc_shift", c.augment.shift_cells},
                              {"steps", c.steps},
                              {"seed", c.seed},
                              {"samples", r.samples},
                              {"train_samples", r.train_samples},
                              {"test_states", r.test_samples},
                              {"label_on_object", r.label_on_object},
                              {"train_on_object", r.train_on_object},
                              {"test_on_object", r.test_on_object},
                              {"loss", r.loss}};
    PrintResult(global, j,
                fmt::format("bc-probe {} ({} head, {} labels{}{}): {} samples, {} train, {} test states with nothing held\n"
                            "  training labels on {} (nothing held, by weight): {:.3f}\n"
                            "  greedy picks on {}: training states {:.3f}, unseen positions {:.3f} (loss {:.3f})\n",
                            opt->buffer, c.policy.head, c.labels, c.augment.symmetries ? ", symmetries" : "",
                            c.augment.shift_cells ? fmt::format(", shifts up to {} cells", c.augment.shift_cells) : "",
                            r.samples, r.train_samples, r.test_samples, opt->object, r.label_on_object, opt->object,
                            r.train_on_object, r.test_on_object, r.loss));
  });
}

}  // namespace lcagent::cli
