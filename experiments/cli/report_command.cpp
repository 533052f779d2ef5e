// guidedrl report DIR: results.csv, table.csv and table.md of a sweep (finished or not).
#include <cstdio>

#include "experiments/cli/command.h"
#include "experiments/sweep/sweep_report.h"

namespace guidedrl {

GUIDEDRL_REGISTER_COMMAND(
    "", "report", "tabulate a sweep: results.csv, table.csv, table.md",
    [](CLI::App& app, const CommonOptions&) -> std::function<int()> {
      auto dir = std::make_shared<std::string>();
      app.add_option("dir", *dir, "sweep directory")->required();
      return [dir] {
        std::fputs(write_report(SweepPlan::open(*dir)).c_str(), stdout);
        return 0;
      };
    },
    /*reads_config=*/false);

}  // namespace guidedrl
