// guidedrl bench train --config CONFIG --episodes N: end-to-end speed of a real training run and
// where its time goes (updates, action selection, environment, everything else).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>

#include "experiments/cli/command.h"
#include "experiments/trainer.h"

namespace guidedrl {

namespace {

struct BenchTrainArgs {
  std::string config, out;
  int episodes = 3;
};

int bench_train(const BenchTrainArgs& args, const CommonOptions& common) {
  ConfigDocument doc = load_with_overrides(args.config, common);
  doc.root["train"]["episodes"] = args.episodes;
  namespace fs = std::filesystem;
  std::string dir = args.out;
  if (dir.empty()) {
    std::string pattern = (fs::temp_directory_path() / "guidedrl-bench-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("cannot create a temp dir");
    dir = pattern + "/run";
  }
  Trainer trainer(std::move(doc), dir);
  const int status = trainer.run(false);
  const Json summary = read_json_file(dir + "/summary.json");
  if (args.out.empty()) fs::remove_all(fs::path(dir).parent_path());
  const Json& t = summary["timing"];
  const double total = t["episodes_seconds"].get<double>();
  Json split = Json::object();
  for (const char* part : {"update", "action", "env", "other"}) {
    split[part] = total > 0 ? t[std::string(part) + "_seconds"].get<double>() / total : 0.0;
  }
  const Json report = {{"config", args.config},
                       {"status", summary["status"]},
                       {"episodes", summary["training"]["episodes"]},
                       {"env_steps", summary["training"]["env_steps"]},
                       {"updates", summary["training"]["updates"]},
                       {"training_seconds", total},
                       {"env_steps_per_second", t["env_steps_per_second"]},
                       {"ms_per_update", t["ms_per_update"]},
                       {"split", split},
                       {"seconds", t}};
  std::printf("%s\n", report.dump(2).c_str());
  return status;
}

}  // namespace

GUIDEDRL_REGISTER_COMMAND(
    "bench", "train", "end-to-end training speed of a config and its time split, JSON",
    [](CLI::App& app, const CommonOptions& common) -> std::function<int()> {
      auto args = std::make_shared<BenchTrainArgs>();
      app.add_option("--config", args->config, "experiment config (JSON)")->required();
      app.add_option("--episodes", args->episodes, "training episodes (default 3)")
          ->check(integer_in(1, 100000));
      app.add_option("--out", args->out, "keep the run in this directory (default: a temp dir)");
      return [args, &common] { return bench_train(*args, common); };
    });

}  // namespace guidedrl
