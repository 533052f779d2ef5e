#include "experiments/run_sections.h"

#include "core/agent.h"
#include "experiments/evaluation.h"
#include "experiments/run_metadata.h"
#include "experiments/run_options.h"
#include "experiments/safety_setup.h"

namespace guidedrl {

void check_run_sections(const ConfigDocument& doc, const Env& env) {
  ConfigDocument copy = doc;
  ConfigReader top = copy.top();
  const auto present = [&](const char* section) { return doc.root.contains(section); };
  if (present("train")) {
    ConfigReader train = top.child("train");
    TrainOptions::from_config(train);
  }
  if (present("eval") || present("test")) {
    ConfigReader eval_block = top.child("eval");
    const EvalOptions eval =
        EvalOptions::from_config(eval_block, copy.root["env"]["ground_motion"]);
    ConfigReader test_block = top.child("test");
    const TestOptions test = TestOptions::from_config(test_block, eval, copy.root["prior"]);
    // The records' envs are built as a run builds them before training, which reads and checks
    // each record block.
    const EvaluationBlocks blocks{copy.root["env"], copy.root["prior"], test.lqr_baseline,
                                  copy.origin, test.lqr_baseline_path};
    for (const auto& record : eval.records) RecordEvaluator(record, blocks);
    for (const auto& record : test.records) RecordEvaluator(record, blocks);
  }
  if (present("agent")) {
    ConfigReader agent = top.child("agent");
    make_agent(agent, AgentSpec{env.observation_dim(), env.action_dim(), 0});
  }
  if (present("safety")) build_safety_shield(copy, env);
}

}  // namespace guidedrl
