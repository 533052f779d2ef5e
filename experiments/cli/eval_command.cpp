// guidedrl eval RUN_DIR --record FILE|builtin:NAME --out DIR: the best policy of a finished run,
// with its baselines, on any other record (the files of eval/<record>/).
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/files.h"
#include "core/seeding.h"
#include "experiments/agent_checkpoint.h"
#include "experiments/checkpoint_manifest.h"
#include "experiments/cli/command.h"
#include "experiments/evaluation.h"
#include "experiments/run_metadata.h"
#include "experiments/run_options.h"

namespace guidedrl {

namespace {

struct EvalArguments {
  std::string run, record, out;
  int steps = 0;  // 0: the run's env.steps
};

int evaluate_run(const EvalArguments& args, const CommonOptions& common) {
  ConfigDocument doc = load_run_config(args.run);
  apply_overrides(doc, common.overrides);
  ConfigReader top = doc.top();
  const uint64_t seed = static_cast<uint64_t>(top.integer("seed", 0, Range::exact_non_negative()));
  ControlledEnv controlled = build_controlled_env(top.child("env"), top.child("prior"));
  const AgentSpec spec{controlled.env->observation_dim(), controlled.env->action_dim(),
                       derive_seed(seed, "agent")};
  ConfigReader agent_block = top.child("agent", false);
  std::unique_ptr<Agent> agent = make_agent(agent_block, spec);
  const std::string checkpoint = args.run + "/checkpoints/best";
  if (!std::filesystem::exists(checkpoint + "/agent")) {
    throw InputError(args.run + ": no best checkpoint (checkpoints/best); has the run evaluated?");
  }
  load_agent_checkpoint(*agent, checkpoint + "/agent");  // names a file that does not load
  verify_checkpoint_manifest(checkpoint, "restore it from a copy, or train the run again");

  EvalRecord record;
  Json ground_motion = {{"type", "record"}, {"path", args.record}};
  // The record is played as the run played its own: interpolated alike, in the structure's time.
  const Json& run_motion = doc.root["env"]["ground_motion"];
  ground_motion["interpolation"] = run_motion.value("interpolation", std::string("linear"));
  if (run_motion.contains("time_scale")) ground_motion["time_scale"] = run_motion["time_scale"];
  record.ground_motion = ground_motion;
  record.name = args.record;
  // The record and its length come from the flags, so errors in them name the flags.
  auto origin = std::make_shared<ConfigOrigin>(*doc.origin);
  origin->overrides.emplace_back("env.ground_motion", "--record " + args.record);
  origin->directory = "";  // --record is relative to the working directory, not to the run's
  Json env = doc.root["env"];
  if (args.steps > 0) {
    env["steps"] = args.steps;
    origin->overrides.emplace_back("env.steps", "--steps " + std::to_string(args.steps));
  }
  // The run's own test baselines (the LQR at α = 1 unless test.lqr_baseline says otherwise).
  ConfigReader eval_block = top.child("eval");
  const EvalOptions eval = EvalOptions::from_config(eval_block, doc.root["env"]["ground_motion"]);
  ConfigReader test_block = top.child("test");
  const TestOptions test = TestOptions::from_config(test_block, eval, doc.root["prior"]);
  RecordEvaluator evaluator(record, EvaluationBlocks{env, doc.root["prior"], test.lqr_baseline,
                                                     origin, test.lqr_baseline_path});
  StagedDirectory staged(args.out, StagedDirectory::Owner{"eval", "--out"});
  const Json metrics = evaluator.evaluate(*agent, derive_seed(seed, "test"), staged.path());
  staged.commit();
  std::printf("%s: peak abs acc %.4g (uncontrolled %.4g), RMS abs acc %.4g (uncontrolled %.4g)\n",
              args.out.c_str(), metrics["peak_abs_acceleration"].get<double>(),
              metrics["uncontrolled"]["peak_abs_acceleration"].get<double>(),
              metrics["rms_abs_acceleration"].get<double>(),
              metrics["uncontrolled"]["rms_abs_acceleration"].get<double>());
  return 0;
}

}  // namespace

GUIDEDRL_REGISTER_COMMAND(
    "", "eval", "evaluate the best policy of a run, with its baselines, on another record",
    [](CLI::App& app, const CommonOptions& common) -> std::function<int()> {
      auto args = std::make_shared<EvalArguments>();
      app.add_option("run", args->run, "run directory of `guidedrl run`")->required();
      app.add_option("--record", args->record, "record: CSV or AT2 file, or builtin:NAME")
          ->required();
      app.add_option("--out", args->out, "output directory (replaced)")->required();
      app.add_option("--steps", args->steps, "episode length in control steps (default: the run's)")
          ->check(integer_in(1, 10000000));
      return [args, &common] { return evaluate_run(*args, common); };
    });

}  // namespace guidedrl
