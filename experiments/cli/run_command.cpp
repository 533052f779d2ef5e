// guidedrl run CONFIG --out DIR [--resume]: train, evaluate and test one configuration.
#include "experiments/cli/command.h"
#include "experiments/trainer.h"

namespace guidedrl {

GUIDEDRL_REGISTER_COMMAND(
    "", "run", "train an agent, select the best checkpoint, test it against its baselines",
    [](CLI::App& app, const CommonOptions& common) -> std::function<int()> {
      auto config = std::make_shared<std::string>();
      auto out = std::make_shared<std::string>();
      auto resume = std::make_shared<bool>(false);
      app.add_option("config", *config, "experiment config (JSON)")->required();
      app.add_option("--out", *out, "run directory")->required();
      app.add_flag("--resume", *resume, "continue the run in --out from its last checkpoint");
      return [config, out, resume, &common] {
        Trainer trainer(load_with_overrides(*config, common), *out);
        return trainer.run(*resume);
      };
    });

}  // namespace guidedrl
