// clbench config check | show | schema
#include <filesystem>
#include <iostream>
#include <memory>

#include "clbench/config/config.hpp"
#include "clbench/core/files.hpp"
#include "clbench/sim/experiment.hpp"
#include "commands.hpp"

namespace clb::cli {
namespace fs = std::filesystem;

void addConfigCommands(CLI::App& app) {
  CLI::App* config =
      app.add_subcommand("config", "Validate, resolve and document configuration files");
  config->require_subcommand(1);

  // check
  struct CheckArgs {
    std::vector<std::string> files;
    std::string kind;
  };
  auto check = std::make_shared<CheckArgs>();
  CLI::App* check_cmd = config->add_subcommand(
      "check",
      "Validate config files; the kind comes from each file's folder (imus/, experiments/, ...)");
  check_cmd->add_option("files", check->files, "YAML files to check")
      ->required()
      ->check(CLI::ExistingFile);
  check_cmd->add_option("--kind", check->kind, "force the kind for every file (e.g. imus)");
  check_cmd->callback([check] {
    for (const auto& file : check->files) {
      sim::checkConfigFile(file, check->kind);
      std::cout << file << ": ok\n";
    }
  });

  // show
  struct ShowArgs {
    std::string experiment = "default";
    std::vector<std::string> overrides;
    std::string out;
  };
  auto show = std::make_shared<ShowArgs>();
  CLI::App* show_cmd =
      config->add_subcommand("show", "Print the fully resolved config of an experiment");
  show_cmd
      ->add_option("experiment", show->experiment,
                   "experiment name (configs/experiments/NAME.yaml) or path")
      ->capture_default_str();
  show_cmd->add_option("--set", show->overrides, "override a field: a.b=value (repeatable)");
  show_cmd->add_option("--out", show->out, "write to this file instead of standard output");
  show_cmd->callback([show] {
    const sim::Experiment e = sim::loadExperiment(show->experiment, show->overrides);
    const std::string yaml = config::toYaml(e);
    if (show->out.empty()) {
      std::cout << yaml;
    } else {
      writeFileAtomic(show->out, yaml);
    }
  });

  // schema
  CLI::App* schema_cmd = config->add_subcommand(
      "schema", "Print the reference of every experiment field (Markdown), or the kinds");
  auto kinds_only = std::make_shared<bool>(false);
  schema_cmd->add_flag("--kinds", *kinds_only, "list the config kinds and exit");
  schema_cmd->callback([kinds_only] {
    if (*kinds_only) {
      for (const auto& k : sim::configKinds()) std::cout << k << "\n";
      return;
    }
    sim::Experiment e;
    std::cout << config::describeMarkdown(config::rootOf(e));
  });
}

}  // namespace clb::cli
