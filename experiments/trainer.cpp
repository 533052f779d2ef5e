#include "experiments/trainer.h"

#include <fmt/format.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

#include "core/error.h"
#include "core/files.h"
#include "core/interrupt.h"
#include "core/progress.h"
#include "core/seeding.h"
#include "experiments/agent_checkpoint.h"
#include "experiments/checkpoint_manifest.h"
#include "experiments/run_directory.h"
#include "experiments/run_metadata.h"
#include "experiments/safety_setup.h"
#include "experiments/time_split.h"

namespace guidedrl {

namespace fs = std::filesystem;

namespace {

// Appended to progress.csv when the run has a `safety` block.
const std::vector<std::string> kSafetyColumns = {"safety_limit",
                                                 "peak_response_to_limit",
                                                 "steps_above_limit",
                                                 "supervisor_interventions",
                                                 "supervisor_step_fraction",
                                                 "rl_authority"};

// The agent's update stats (Agent::stat_names) stand between the episode's columns and "updates".
std::vector<std::string> progress_columns(const std::vector<std::string>& stat_names, bool safety) {
  std::vector<std::string> columns = {"episode",
                                      "env_steps",
                                      "return",
                                      "cost",
                                      "train_peak_abs_acceleration",
                                      "train_rms_abs_acceleration",
                                      "peak_displacement",
                                      "peak_force",
                                      "uncontrolled_peak_abs_acceleration",
                                      "exceeded_uncontrolled",
                                      "record"};
  columns.insert(columns.end(), stat_names.begin(), stat_names.end());
  columns.insert(columns.end(), {"updates", "eval_cost", "wall_seconds"});
  if (safety) columns.insert(columns.end(), kSafetyColumns.begin(), kSafetyColumns.end());
  return columns;
}

std::string cell(double value) { return fmt::format("{:.10g}", value); }

// The mean of one update stat over the updates of an episode that reported it.
struct StatMean {
  double sum = 0;
  long count = 0;
  void add(double value) {
    sum += value;
    ++count;
  }
  double mean() const { return sum / count; }
};

uint64_t episode_seed(uint64_t run_seed, int episode) {
  return mix_seed(derive_seed(run_seed, "train_episode") + static_cast<uint64_t>(episode));
}

// What a damaged checkpoint's message tells the user to do.
std::string checkpoint_remedy(const std::string& name) {
  return name == "last" ? "resume from the best checkpoint instead by copying checkpoints/best "
                          "over checkpoints/last, or start the run afresh in another --out"
                        : "the run tests its best policy from it: start the run afresh in "
                          "another --out";
}

// GUIDEDRL_TEST_CHECKPOINT_DELAY_MS holds a checkpoint half-written for that long, so that the
// crash tests can kill a run inside the writer.
void pause_inside_checkpoint_write() {
  static const char* delay = std::getenv("GUIDEDRL_TEST_CHECKPOINT_DELAY_MS");
  if (delay != nullptr) std::this_thread::sleep_for(std::chrono::milliseconds(std::atol(delay)));
}

}  // namespace

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::kOk:
      return "ok";
    case RunStatus::kDiverged:
      return "diverged";
    case RunStatus::kInterrupted:
      return "interrupted";
    case RunStatus::kFailed:
      return "failed";
  }
  return "failed";
}

// What the summary needs of every finished episode.
struct Trainer::EpisodeRecord {
  double peak = 0, rms = 0, uncontrolled_peak = 0;
  std::optional<SafetyEpisode> safety;

  Json to_json() const {
    Json j = {peak, rms, uncontrolled_peak};
    if (safety) {
      for (double v : {safety->limit, safety->peak_response}) j.push_back(v);
      for (long v : {safety->steps, safety->steps_above_limit, safety->interventions,
                     safety->supervised_steps})
        j.push_back(v);
    }
    return j;
  }

  static EpisodeRecord from_json(const Json& j) {
    if (!j.is_array() || (j.size() != 3 && j.size() != 9)) {
      throw std::invalid_argument("an episode record is not a list of 3 or 9 numbers");
    }
    EpisodeRecord e{j.at(0), j.at(1), j.at(2), std::nullopt};
    if (j.size() > 3) {
      e.safety = SafetyEpisode{j.at(3), j.at(4), j.at(5), j.at(6), j.at(7), j.at(8), std::nullopt};
    }
    return e;
  }
};

// Everything the trainer carries across episodes (saved with each checkpoint).
struct Trainer::State {
  int episodes_done = 0;
  long env_steps = 0;
  long updates = 0;
  double best_eval_cost = std::numeric_limits<double>::infinity();
  int best_episode = 0;
  double wall_seconds = 0;  // of earlier sessions of this run
  std::vector<EpisodeRecord> episodes;
  TimeSplit time_split;
  std::chrono::steady_clock::time_point session_start = std::chrono::steady_clock::now();

  double elapsed() const {
    return wall_seconds +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - session_start).count();
  }

  Json to_json() const {
    Json peaks = Json::array();
    for (const auto& e : episodes) peaks.push_back(e.to_json());
    return {{"episodes_done", episodes_done},
            {"env_steps", env_steps},
            {"updates", updates},
            {"best_eval_cost", best_eval_cost},
            {"best_episode", best_episode},
            {"wall_seconds", elapsed()},
            {"episodes", peaks},
            {"time_split", time_split.to_json(env_steps, updates)}};
  }

  void from_json(const Json& j) {
    episodes_done = j.at("episodes_done");
    env_steps = j.at("env_steps");
    updates = j.at("updates");
    best_eval_cost = j.at("best_eval_cost").is_number() ? j.at("best_eval_cost").get<double>()
                                                        : std::numeric_limits<double>::infinity();
    best_episode = j.at("best_episode");
    wall_seconds = j.at("wall_seconds");
    episodes.clear();
    for (const auto& e : j.at("episodes")) episodes.push_back(EpisodeRecord::from_json(e));
    if (episodes.size() != static_cast<size_t>(episodes_done) || best_episode > episodes_done) {
      throw std::invalid_argument(
          fmt::format("{} episode records and best episode {} after episode {}", episodes.size(),
                      best_episode, episodes_done));
    }
    time_split.from_json(j.value("time_split", Json::object()));
    session_start = std::chrono::steady_clock::now();
  }
};

Trainer::Trainer(ConfigDocument doc, std::string run_directory)
    : doc_(std::move(doc)),
      given_config_(doc_.root),
      directory_(std::move(run_directory)),
      state_(std::make_unique<State>()) {
  ConfigReader top = doc_.top();
  seed_ = static_cast<uint64_t>(top.integer("seed", 0, Range::exact_non_negative()));
  env_ = build_controlled_env(top.child("env"), top.child("prior"));
  ConfigReader train = top.child("train");
  train_ = TrainOptions::from_config(train);
  ConfigReader eval = top.child("eval");
  eval_ = EvalOptions::from_config(eval, doc_.root["env"]["ground_motion"]);
  ConfigReader test = top.child("test");
  test_ = TestOptions::from_config(test, eval_, doc_.root["prior"]);

  const AgentSpec spec{env_.env->observation_dim(), env_.env->action_dim(),
                       derive_seed(seed_, "agent")};
  ConfigReader agent = top.child("agent", false);
  agent_ = make_agent(agent, spec);
  held_ = HeldTransitions(spec.observation_dim, spec.action_dim);
  // Updates start once more than learning_starts transitions are stored.
  if (train_.learning_starts + 1 < agent_->minimum_transitions()) {
    train.fail("learning_starts",
               fmt::format("the agent needs at least {} stored transitions per update "
                           "(agent.batch_size, sampled without replacement); expected >= {}",
                           agent_->minimum_transitions(), agent_->minimum_transitions() - 1));
  }
  shield_ = build_safety_shield(doc_, *env_.env);
  accept_run_sections(top);
  top.done();

  uncontrolled_env_ = build_controlled_env(doc_.root["env"], Json{{"type", "zero"}}, doc_.origin);
  const EvaluationBlocks blocks{doc_.root["env"], doc_.root["prior"], test_.lqr_baseline,
                                doc_.origin, test_.lqr_baseline_path};
  for (const auto& record : eval_.records) {
    evaluators_.push_back(std::make_unique<RecordEvaluator>(record, blocks));
  }
  // Built now, so that a bad test record fails before training rather than after it.
  for (const auto& record : test_.records) {
    test_evaluators_.push_back(std::make_unique<RecordEvaluator>(record, blocks));
  }
}

Trainer::~Trainer() = default;

void Trainer::open_logs(bool resume) {
  const std::string progress = directory_ + "/progress.csv";
  const std::string monitor = directory_ + "/monitor.csv";
  if (resume) {
    // Both are checked before either is rewritten.
    const std::vector<std::string> columns =
        progress_columns(agent_->stat_names(), shield_ != nullptr);
    const std::vector<std::string> monitor_columns = {"r", "l", "t"};
    const std::string kept_progress = CsvLog::kept_on_resume(
        progress, columns, 0, state_->episodes_done, CsvLog::RowRules{0, {"record"}});
    const std::string kept_monitor = CsvLog::kept_on_resume(
        monitor, monitor_columns, 1, state_->episodes_done, CsvLog::RowRules{});
    progress_ = std::make_unique<CsvLog>(CsvLog::reopen(progress, columns, kept_progress));
    monitor_ = std::make_unique<CsvLog>(CsvLog::reopen(monitor, monitor_columns, kept_monitor));
    return;
  }
  progress_ = std::make_unique<CsvLog>(progress,
                                       progress_columns(agent_->stat_names(), shield_ != nullptr));
  // Stable-Baselines3 Monitor format: a JSON comment line, then reward, length, time.
  const double t_start =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const std::string env_id = doc_.root["env"].value("type", "env");
  monitor_ = std::make_unique<CsvLog>(
      monitor, std::vector<std::string>{"r", "l", "t"},
      std::vector<std::string>{
          fmt::format("#{{\"t_start\": {:.3f}, \"env_id\": \"{}\"}}", t_start, env_id)});
}

std::string Trainer::checkpoint_path(const std::string& name) const {
  return directory_ + "/checkpoints/" + name;
}

void Trainer::save_checkpoint(const std::string& name) const {
  StagedDirectory staged(checkpoint_path(name));
  agent_->save(staged.path() + "/agent");
  write_json_atomic(staged.path() + "/trainer.json", state_->to_json());
  pause_inside_checkpoint_write();
  write_checkpoint_manifest(staged.path());  // last: a checkpoint without it is torn
  staged.commit();
}

void Trainer::verify_checkpoint(const std::string& name) const {
  verify_checkpoint_manifest(checkpoint_path(name), checkpoint_remedy(name));
}

bool Trainer::load_checkpoint(const std::string& name) {
  const std::string dir = checkpoint_path(name);
  if (!fs::exists(dir)) return false;
  // A file that does not even load is named by its loader; one that loads is still checked
  // against the manifest before anything of it is used.
  const Json saved_state = read_json_file(dir + "/trainer.json");
  load_agent_checkpoint(*agent_, dir + "/agent");
  verify_checkpoint(name);
  try {
    state_->from_json(saved_state);
  } catch (const std::exception& e) {  // a value of the wrong type, a missing key, a mismatch
    throw InputError(
        fmt::format("{}/trainer.json: {} ({})", dir, e.what(), checkpoint_remedy(name)));
  }
  return true;
}

void Trainer::train_episode(int episode) {
  Env& env = *env_.env;
  const uint64_t seed = episode_seed(seed_, episode);
  std::vector<float> observation = env.reset(seed);
  std::vector<float> action(env.action_dim());

  // Uncontrolled response to the same record: the line that training must stay below.
  const bool keep_series = episode == 1 || episode % eval_.every == 0;
  Timeseries uncontrolled_series, series;
  const EpisodeResult uncontrolled = run_episode(*uncontrolled_env_.env, seed, zero_action(),
                                                 keep_series ? &uncontrolled_series : nullptr);
  if (keep_series) series.names = env.signal_names();

  held_.clear();
  if (shield_) {
    const Json peaks = uncontrolled.response.to_json();
    shield_->begin_episode(episode, peaks.at(shield_->options().peak_metric()).get<double>(),
                           env.reset_signals(), env.state());
  }

  ResponseAccumulator response(env.signal_names(), env.episode_info());
  std::map<std::string, StatMean> stat_means;
  const UpdateSchedule schedule{train_.learning_starts, train_.updates_per_step};
  long updates = 0;
  double total_cost = 0;
  const int steps = env.max_episode_steps();
  TimeSplit& time = state_->time_split;
  for (int k = 0; k < steps; ++k) {
    // While the supervisor is in control the agent is not asked (its RL part is switched off).
    if (!shield_ || !shield_->supervising()) {
      ScopedTimer timer(time.action);
      agent_->act(observation.data(), false, action.data());
    }
    const bool own_action = shield_ ? shield_->shape(action.data()) : true;
    const Step& step = [&]() -> const Step& {
      ScopedTimer timer(time.env);
      return env.step(action.data());
    }();
    ++state_->env_steps;
    double cost = step.info.cost;
    if (train_.inject_nan_at_step && state_->env_steps == *train_.inject_nan_at_step) {
      cost = std::numeric_limits<double>::quiet_NaN();
    }
    if (!std::isfinite(cost) || !std::all_of(step.observation.begin(), step.observation.end(),
                                             [](float v) { return std::isfinite(v); })) {
      throw DivergenceError(
          fmt::format("episode {}, step {} (env step {}): the plant gave a "
                      "non-finite cost or observation (cost = {})",
                      episode, k + 1, state_->env_steps, cost));
    }
    if (shield_) shield_->observe(step.info.signals, env.state());
    response.add(step.info.signals);
    if (keep_series) series.rows.push_back(step.info.signals);
    total_cost += step.info.cost;
    const Transition transition{
        observation.data(),      action.data(),   -cost,          cost,
        step.observation.data(), step.terminated, step.truncated, own_action};
    const bool learn = own_action || shield_->options().supervisor->learn_from_supervised;
    if (learn && train_.store == "step") {
      agent_->observe(transition);
    } else if (learn) {
      held_.push_back(transition);
    }
    if (const int due = agent_->updates_due(schedule); due > 0) {
      ScopedTimer timer(time.update);
      for (int u = 0; u < due; ++u) {
        const UpdateStats stats = agent_->update();
        ++updates;
        for (const auto& [name, value] : stats) {
          if (!std::isfinite(value)) {
            throw DivergenceError(
                fmt::format("episode {}, step {} (env step {}): update gave {} = {}", episode,
                            k + 1, state_->env_steps, name, value));
          }
          stat_means[name].add(value);
        }
      }
    }
    if (step.terminated) {
      throw DivergenceError(
          fmt::format("episode {}, step {}: {}", episode, k + 1, step.info.termination_reason));
    }
    observation = step.observation;
  }
  for (size_t i = 0; i < held_.size(); ++i) agent_->observe(held_.get(i));
  state_->updates += updates;
  if (keep_series) write_training_series(episode, series, uncontrolled_series);

  const ResponseMetrics m = response.finish();
  const double uncontrolled_peak = uncontrolled.response.peak_abs_acceleration;
  std::optional<SafetyEpisode> safety;
  if (shield_) safety = shield_->episode();
  state_->episodes.push_back(
      {m.peak_abs_acceleration, m.rms_abs_acceleration, uncontrolled_peak, safety});
  state_->episodes_done = episode;

  std::optional<double> eval_cost;
  if (episode % eval_.every == 0 || episode == train_.episodes) {
    double cost_sum = 0;
    for (auto& evaluator : evaluators_)
      cost_sum += evaluator->cost(*agent_, derive_seed(seed_, "eval"));
    eval_cost = cost_sum;
    if (cost_sum < state_->best_eval_cost) {
      state_->best_eval_cost = cost_sum;
      state_->best_episode = episode;
      save_checkpoint("best");
      try {  // now, not when the run ends and tests it
        verify_checkpoint("best");
      } catch (const InputError& e) {
        throw std::runtime_error(std::string("the best checkpoint did not save: ") + e.what());
      }
    }
  }

  std::vector<std::string> row = {std::to_string(episode),
                                  std::to_string(state_->env_steps),
                                  cell(-total_cost),
                                  cell(total_cost),
                                  cell(m.peak_abs_acceleration),
                                  cell(m.rms_abs_acceleration),
                                  cell(m.peak_displacement),
                                  cell(m.peak_force),
                                  cell(uncontrolled_peak),
                                  m.peak_abs_acceleration > uncontrolled_peak ? "1" : "0",
                                  env.episode_label()};
  for (const auto& name : agent_->stat_names()) {
    const auto it = stat_means.find(name);
    row.push_back(it == stat_means.end() ? "" : cell(it->second.mean()));
  }
  row.push_back(std::to_string(updates));
  row.push_back(eval_cost ? cell(*eval_cost) : "");
  row.push_back(fmt::format("{:.3f}", state_->elapsed()));
  if (safety) {
    row.insert(row.end(),
               {cell(safety->limit), cell(safety->peak_response / safety->limit),
                std::to_string(safety->steps_above_limit), std::to_string(safety->interventions),
                cell(static_cast<double>(safety->supervised_steps) / std::max(1L, safety->steps)),
                safety->authority ? cell(*safety->authority) : ""});
  }
  progress_->append(row);
  monitor_->append(
      {cell(-total_cost), std::to_string(steps), fmt::format("{:.3f}", state_->elapsed())});
  spdlog::get("run")->info("episode {}: peak abs acc {:.4g} (uncontrolled {:.4g}), cost {:.4g}{}{}",
                           episode, m.peak_abs_acceleration, uncontrolled_peak, total_cost,
                           eval_cost ? fmt::format(", eval cost {:.4g}", *eval_cost) : "",
                           safety ? fmt::format(", supervisor {} takeovers, {} steps",
                                                safety->interventions, safety->supervised_steps)
                                  : "");
}

void Trainer::write_training_series(int episode, const Timeseries& series,
                                    const Timeseries& uncontrolled) const {
  // The uncontrolled response on the same record, beside the training response, for the
  // paper's training-safety figure.
  const std::vector<std::string> columns = {"time", "x", "abs_acc", "force", "force_rl"};
  std::string csv = "time,x,abs_acc,force,force_rl,uncontrolled_x,uncontrolled_abs_acc\n";
  const auto index = [&](const std::string& name) {
    return signal_index(series.names, name, "training time series");
  };
  for (size_t k = 0; k < series.rows.size(); ++k) {
    const auto& row = series.rows[k];
    const auto& free = uncontrolled.rows.at(k);
    for (const auto& c : columns) csv += fmt::format("{:.10g},", row[index(c)]);
    csv += fmt::format("{:.10g},{:.10g}\n", free[index("x")], free[index("abs_acc")]);
  }
  fs::create_directories(directory_ + "/train_timeseries");
  write_file_atomic(fmt::format("{}/train_timeseries/episode_{:04d}.csv", directory_, episode),
                    csv);
}

Json Trainer::safety_totals() const {
  const SafetyOptions& o = shield_->options();
  long steps = 0, above = 0, interventions = 0, supervised = 0;
  int episodes_above = 0, episodes_supervised = 0;
  double max_ratio = 0;
  for (const auto& e : state_->episodes) {
    const SafetyEpisode& s = *e.safety;
    steps += s.steps;
    above += s.steps_above_limit;
    interventions += s.interventions;
    supervised += s.supervised_steps;
    episodes_above += s.steps_above_limit > 0 ? 1 : 0;
    episodes_supervised += s.interventions > 0 ? 1 : 0;
    max_ratio = std::max(max_ratio, s.peak_response / s.limit);
  }
  Json limit = {{"response", o.response_signal()}};
  if (o.limit_value) {
    limit["value"] = *o.limit_value;
  } else {
    limit["fraction_of_uncontrolled"] = o.limit_fraction;
  }
  return {{"limit", limit},
          {"supervisor", o.supervisor.has_value()},
          {"authority", o.authority.has_value()},
          {"max_peak_response_to_limit", max_ratio},
          {"episodes_exceeding_limit", episodes_above},
          {"steps_above_limit", above},
          {"supervisor_interventions", interventions},
          {"episodes_with_intervention", episodes_supervised},
          {"supervised_steps", supervised},
          {"supervised_step_fraction", static_cast<double>(supervised) / std::max(1L, steps)}};
}

Json Trainer::test_and_summarise(RunStatus status, const std::string& reason) {
  Json summary = {{"status", to_string(status)}};
  if (!reason.empty()) summary["reason"] = reason;
  summary["agent_backend"] = agent_->backend();
  // Taken before loading "best" rewinds the state.
  const double wall_seconds = state_->elapsed();
  const Json timing = state_->time_split.to_json(state_->env_steps, state_->updates);
  const auto& episodes = state_->episodes;
  double max_peak = 0, max_rms = 0;
  int exceeded = 0;
  Json first_below = nullptr;
  for (size_t i = 0; i < episodes.size(); ++i) {
    max_peak = std::max(max_peak, episodes[i].peak);
    max_rms = std::max(max_rms, episodes[i].rms);
    if (episodes[i].peak > episodes[i].uncontrolled_peak) ++exceeded;
    if (first_below.is_null() && episodes[i].peak < episodes[i].uncontrolled_peak) {
      first_below = static_cast<int>(i + 1);
    }
  }
  summary["training"] = {
      {"episodes", state_->episodes_done},
      {"env_steps", state_->env_steps},
      {"updates", state_->updates},
      {"max_train_peak_abs_acceleration", max_peak},
      {"max_train_rms_abs_acceleration", max_rms},
      {"episodes_exceeding_uncontrolled_peak", exceeded},
      {"first_episode_below_uncontrolled_peak", first_below},
      {"best_episode", state_->best_episode},
      {"best_eval_cost",
       std::isfinite(state_->best_eval_cost) ? Json(state_->best_eval_cost) : Json(nullptr)}};
  if (shield_) summary["safety"] = safety_totals();
  if (status == RunStatus::kOk) {
    load_checkpoint("best");
    agent_->export_policy(directory_ + "/policy.ts.pt");
    Json test = Json::object();
    for (size_t r = 0; r < test_.records.size(); ++r) {
      const EvalRecord& record = test_.records[r];
      Json metrics = test_evaluators_[r]->evaluate(*agent_, derive_seed(seed_, "test"),
                                                   directory_ + "/eval/" + record.name);
      for (const char* baseline : {"uncontrolled", "lqr", "prior"}) {
        if (!metrics.contains(baseline)) continue;
        Json ratios;
        for (const auto& [key, value] : metrics[baseline].items()) {
          if (key == "steps" || !value.is_number() || !metrics[key].is_number()) continue;
          const double base = value.get<double>();
          if (base != 0.0) ratios[key] = metrics[key].get<double>() / base;
        }
        metrics[std::string("ratio_to_") + baseline] = ratios;
      }
      test[record.name] = metrics;
    }
    summary["test"] = test;
  }
  summary["timing"] = timing;
  summary["wall_seconds"] = wall_seconds;
  return summary;
}

int Trainer::run(bool resume) {
  const std::string summary_path = directory_ + "/summary.json";
  RunDirectory run_directory(directory_);  // holds the directory's lock until the run returns
  const RunDirectory::Start start =
      run_directory.open(resume, given_config_, resolved_config(doc_));
  if (start == RunDirectory::Start::kFinished) {
    std::printf("%s: already finished (status ok); nothing to do\n", directory_.c_str());
    return 0;
  }
  const bool resumed = start == RunDirectory::Start::kResume;
  if (resumed) {
    if (fs::exists(checkpoint_path("best"))) verify_checkpoint("best");
    load_checkpoint("last");
  }
  open_logs(resumed);  // before anything of a resumed run is removed: it checks the logs
  fs::remove(summary_path);

  auto logger = spdlog::get("run");
  if (logger) spdlog::drop("run");
  logger = spdlog::basic_logger_mt("run", directory_ + "/log.txt");
  logger->flush_on(spdlog::level::info);
  logger->info("{} {} (seed {}, {} episodes, agent backend {})", resumed ? "resuming" : "starting",
               directory_, seed_, train_.episodes, agent_->backend());

  install_interrupt_handlers();
  RunStatus status = RunStatus::kOk;
  std::string reason;
  Progress progress("train " + directory_, train_.episodes, 30.0);
  try {
    for (int episode = state_->episodes_done + 1; episode <= train_.episodes; ++episode) {
      const long steps_before = state_->env_steps;
      const double time_before = state_->elapsed();
      {
        ScopedTimer timer(state_->time_split.episodes);
        train_episode(episode);
      }
      const double rate =
          (state_->env_steps - steps_before) / std::max(1e-9, state_->elapsed() - time_before);
      const auto& last = state_->episodes.back();
      const std::string supervised =
          last.safety ? fmt::format("  supervised {:.0f}%", 100.0 * last.safety->supervised_steps /
                                                                std::max(1L, last.safety->steps))
                      : "";
      progress.update(
          episode,
          fmt::format("peak {:.3g} (unc {:.3g})  best eval {:.4g}  {:.0f} steps/s{}", last.peak,
                      last.uncontrolled_peak, state_->best_eval_cost, rate, supervised));
      if (episode % train_.checkpoint_every == 0 || episode == train_.episodes) {
        save_checkpoint("last");
      }
      if (interrupt_requested() && episode < train_.episodes) {
        save_checkpoint("last");
        status = RunStatus::kInterrupted;
        reason = fmt::format("signal {} after episode {}; continue with --resume",
                             interrupt_signal(), episode);
        break;
      }
    }
  } catch (const DivergenceError& e) {
    status = RunStatus::kDiverged;
    reason = e.what();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    status = RunStatus::kFailed;
    reason = e.what();
  }
  progress.finish();

  const Json summary = test_and_summarise(status, reason);
  write_json_atomic(summary_path, summary);
  logger->info("finished: status {}{}", to_string(status),
               reason.empty() ? "" : " (" + reason + ")");
  std::printf("%s: status %s%s\n", directory_.c_str(), to_string(status),
              reason.empty() ? "" : (" - " + reason).c_str());
  switch (status) {
    case RunStatus::kOk:
      return 0;
    case RunStatus::kDiverged:
      return 3;
    case RunStatus::kInterrupted:
      return 130;
    case RunStatus::kFailed:
      return 1;
  }
  return 1;
}

}  // namespace guidedrl
