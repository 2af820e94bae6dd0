// What `experiment` writes: results.json, the success-rate tables in the layout of the paper's
// Tables 1–3 (markdown), learning curves, and the potential-curve figures (Figure 4, Appendix B.1's
// misordered action, correct versus incorrect videos).
#pragma once

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment.hpp"
#include "plot/line_chart.hpp"
#include "replay.hpp"

namespace victor::rl {

using Results = std::map<int, std::map<std::string, Summary>>;

// Per task and reward: over seeds, the success rate (the paper's tables) and the greedy policy's, where the
// evaluation episodes end (RunResult::end_potential and end_oracle_potential) and the sum of the runs' escape
// probes; and, when probed, the reward along expert demonstrations (probe_rewards_on_experts).
struct Outcomes {
  Results success, greedy_success, end_potential, end_oracle_potential;
  std::map<int, std::map<std::string, EscapeProbe>> escape, experts;
};

inline Outcomes outcomes(const std::vector<RunResult>& runs) {
  Outcomes o{summarise(runs), summarise(runs, &RunResult::greedy_success), summarise(runs, &RunResult::end_potential),
             summarise(runs, &RunResult::end_oracle_potential)};
  for (const auto& r : runs) o.escape[r.task][r.reward] += r.escape;
  return o;
}

// {"stopped", "continued", "motions": {motion: {"stops", "steps", "reward_rise", "oracle_rise", "against", "walls",
// "wall_height", "wall_tops": {motion read: count}, "wall_tops_misread"}}}, the motions where a probed episode
// stopped or an expert stepped.
inline nlohmann::ordered_json escape_json(const EscapeProbe& p) {
  nlohmann::ordered_json motions = nlohmann::ordered_json::object();
  for (int m = 0; m < tw::motion_count; ++m) {
    if (!p.touched(m)) continue;
    const MotionRise& r = p.motions[std::size_t(m)];
    nlohmann::ordered_json tops = nlohmann::ordered_json::object();
    for (int read = 0; read < tw::motion_count; ++read)
      if (const int n = r.top_read[std::size_t(read)]; n > 0) tops[std::string(tw::description(tw::Motion(read)))] = n;
    motions[std::string(tw::description(tw::Motion(m)))] = {
        {"stops", p.stops[std::size_t(m)]}, {"steps", r.steps},         {"reward_rise", r.reward},
        {"oracle_rise", r.oracle},          {"against", r.against},     {"walls", r.walls},
        {"wall_height", r.wall_height},     {"wall_tops", std::move(tops)}, {"wall_tops_misread", r.top_misread}};
  }
  return {{"stopped", p.stopped}, {"continued", p.continued}, {"motions", std::move(motions)}};
}

// {task: {reward: {"mean", "std", "per_seed", "seeds"}}} of the success rates ("seeds": the PPO seed of each of
// "per_seed"), each reward's entry also holding the same four of "greedy_success" (RunResult::greedy_success),
// "end_potential" and "end_oracle_potential", its "escape" probe (escape_json) and, when probed, its "experts"
// probe (escape_json: "stopped" counts the demonstrations and "stops" the motion each starts in).
inline void write_results_json(const std::filesystem::path& path, const Outcomes& o) {
  auto summary = [](const Summary& s) {
    return nlohmann::ordered_json{{"mean", s.mean}, {"std", s.std}, {"per_seed", s.per_seed}, {"seeds", s.seeds}};
  };
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [task, rewards] : o.success) {
    auto& t = j[std::string(tw::task_names[std::size_t(task)])];
    for (const auto& [name, s] : rewards) {
      t[name] = summary(s);
      t[name]["greedy_success"] = summary(o.greedy_success.at(task).at(name));
      t[name]["end_potential"] = summary(o.end_potential.at(task).at(name));
      t[name]["end_oracle_potential"] = summary(o.end_oracle_potential.at(task).at(name));
      t[name]["escape"] = escape_json(o.escape.at(task).at(name));
      if (const auto e = o.experts.find(task); e != o.experts.end() && e->second.count(name))
        t[name]["experts"] = escape_json(e->second.at(name));
    }
  }
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw io_error("cannot write '" + path.string() + "'");
}

namespace detail {

inline std::string percent(const Results& r, int task, const std::string& reward) {
  const auto t = r.find(task);
  if (t == r.end()) return "–";
  const auto s = t->second.find(reward);
  if (s == t->second.end()) return "–";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.1f%% ± %.1f", 100 * s->second.mean, 100 * s->second.std);
  return buf;
}

// A table with the given tasks as columns and rewards as rows, omitting what was not run; a cell is `cell`'s
// text of its task and reward, the success rate unless told.
inline void table(std::string& md, const Results& r, const std::string& caption, const std::vector<int>& tasks,
                  const std::vector<std::pair<std::string, std::string>>& rows, const std::vector<std::string>& header_rows,
                  const std::function<std::string(int, const std::string&)>& cell = {}) {
  std::vector<int> cols;
  for (int t : tasks)
    if (r.count(t)) cols.push_back(t);
  if (cols.empty()) return;
  md += "### " + caption + "\n\n";
  for (std::size_t h = 0; h < header_rows.size(); ++h) {
    md += "| " + header_rows[h] + " |";
    for (int t : cols) {
      const auto& spec = tw::task(t);
      std::size_t motions = 0;
      for (const auto& st : spec.stages) motions += st.motions.size();
      md += " " + (h == 0 ? std::string(tw::task_names[std::size_t(t)])
                          : h == 1 ? std::to_string(spec.stages.size()) : std::to_string(motions)) + " |";
    }
    md += "\n";
    if (h == 0) {
      md += "|---|";
      for (std::size_t c = 0; c < cols.size(); ++c) md += "---|";
      md += "\n";
    }
  }
  for (const auto& [reward, label] : rows) {
    bool any = false;
    for (int t : cols) any = any || r.at(t).count(reward);
    if (!any) continue;
    md += "| " + label + " |";
    for (int t : cols) md += " " + (cell && r.at(t).count(reward) ? cell(t, reward) : percent(r, t, reward)) + " |";
    md += "\n";
  }
  md += "\n";
}

// Per motion, the escape probes of `reward` summed over the tasks; false, writing nothing, when no episode of it
// was probed.
inline bool escape_table(std::string& md, const Outcomes& o, const std::string& reward) {
  EscapeProbe p;
  for (const auto& [task, rewards] : o.escape)
    if (const auto r = rewards.find(reward); r != rewards.end()) p += r->second;
  if (p.stopped == 0) return false;
  md += "### Where `" + reward + "`'s failed episodes stop, and whether it leads on (" + std::to_string(p.stopped) +
        " probed, " + std::to_string(p.continued) + " carried on to the goal by the experts)\n\n"
        "| motion | stops | expert steps | potential rise by the reward | by the oracle | steps against the oracle | "
        "walls (mean height) | most read at the wall tops (tops not read as the oracle's motion) |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (int m = 0; m < tw::motion_count; ++m) {
    if (!p.touched(m)) continue;
    const MotionRise& r = p.motions[std::size_t(m)];
    char buf[160];
    std::snprintf(buf, sizeof buf, " | %d | %ld | %+.3f | %+.3f | %.0f%% | %d (%.2f) | ", p.stops[std::size_t(m)],
                  r.steps, r.reward, r.oracle, r.steps ? 100.0 * double(r.against) / double(r.steps) : 0.0, r.walls,
                  r.walls ? r.wall_height / r.walls : 0.0);
    const auto most = std::max_element(r.top_read.begin(), r.top_read.end());
    std::string tops = "-";
    if (*most > 0)
      tops = std::string(tw::description(tw::Motion(most - r.top_read.begin()))) + ": " + std::to_string(*most) +
             " (" + std::to_string(r.top_misread) + ")";
    md += "| " + std::string(tw::description(tw::Motion(m))) + buf + tops + " |\n";
  }
  md += "\n";
  return true;
}

}  // namespace detail

// Tables 1 (one stage, more motions), 2 (more stages), 3 (ablation), every task × reward run, where the
// evaluation episodes of every run end, the walls along `expert_demonstrations` per task (when Outcomes::experts
// holds them), and the escape probes of up to `escape_episodes` failed episodes per run.
inline void write_tables_markdown(const std::filesystem::path& path, const Outcomes& o, const std::string& command,
                                  int escape_episodes, int expert_demonstrations) {
  const Results& r = o.success;
  std::string md = "# Success rates (mean ± std over seeds)\n\nProduced by: `" + command + "`\n\n";
  using Rows = std::vector<std::pair<std::string, std::string>>;
  // After the paper's rows: the halves of the ceiling (half_oracle.hpp), then the ceiling.
  auto with_oracles = [](Rows rows) {
    rows.insert(rows.end(), {{"victor-oracle-motion", "VICtoR, oracle motion"},
                             {"victor-oracle-progress", "VICtoR, oracle progress"},
                             {"victor-oracle", "VICtoR, oracle MPE (ceiling)"}});
    return rows;
  };
  const Rows t1 = with_oracles({{"sparse", "Sparse"}, {"liv", "LIV"}, {"lorel", "LOReL"},
                                {"victor-task", "VICtoR (task)"}, {"victor", "**VICtoR**"}});
  const Rows t2 = with_oracles(
      {{"sparse", "Sparse"}, {"stage", "Stage"}, {"liv", "LIV"}, {"lorel", "LOReL"}, {"victor", "**VICtoR**"}});
  detail::table(md, r, "Table 1: one stage, different numbers of motions", {0, 1, 2}, t1, {"Task", "#stages", "#motions"});
  detail::table(md, r, "Table 2: different numbers of stages and motions", {3, 4, 5, 6, 7, 8, 9}, t2,
                {"Task", "#stages", "#motions"});
  const int ablation = tw::task_index("open the box then pick the blue block");
  if (r.count(ablation)) {
    md += "### Table 3: ablation on \"open the box then pick the blue block\"\n\n| Stage | Motion | Progress | Success rate |\n|---|---|---|---|\n";
    const std::vector<std::pair<std::string, std::string>> rows = {
        {"sparse", "| - | - | - |"}, {"victor-stage", "| ✓ | - | - |"}, {"victor-stage-motion", "| ✓ | ✓ | - |"}, {"victor", "| ✓ | ✓ | ✓ |"}};
    for (const auto& [reward, marks] : rows)
      if (r.at(ablation).count(reward)) md += marks + " " + detail::percent(r, ablation, reward) + " |\n";
    md += "\n";
  }
  std::vector<int> all;
  for (int t = 0; t < tw::task_count; ++t) all.push_back(t);
  std::vector<std::pair<std::string, std::string>> every;
  for (const auto& n : reward_names()) every.push_back({n, n});
  detail::table(md, r, "Every task and reward that was run", all, every, {"Task", "#stages", "#motions"});
  detail::table(md, r, "Where the evaluation episodes end: potential by the reward / by the oracle", all, every,
                {"Task", "#stages", "#motions"}, [&](int t, const std::string& reward) {
                  char buf[32];
                  std::snprintf(buf, sizeof buf, "%.2f / %.2f", o.end_potential.at(t).at(reward).mean,
                                o.end_oracle_potential.at(t).at(reward).mean);
                  return std::string(buf);
                });
  md += "The potential of the episodes' last observation (0 at the start of the task, 1 when done; mean over episodes, "
        "then over seeds), read by the reward itself and by victor-oracle. The first well above the second: the policy "
        "settles where the reward overrates the state.\n\n";
  if (expert_demonstrations > 0 && !o.experts.empty()) {
    detail::table(md, r, "Along " + std::to_string(expert_demonstrations) +
                      " expert demonstrations per task: walls (mean depth)", all, every,
                  {"Task", "#stages", "#motions"}, [&](int t, const std::string& reward) {
                    const auto e = o.experts.find(t);
                    if (e == o.experts.end() || !e->second.count(reward)) return std::string("–");
                    const EscapeProbe& p = e->second.at(reward);
                    const int walls = wall_count(p);
                    double depth = 0;
                    for (const auto& m : p.motions) depth += m.wall_height;
                    char buf[48];
                    std::snprintf(buf, sizeof buf, "%d (%.2f)", walls, walls ? depth / walls : 0.0);
                    return std::string(buf);
                  });
    md += "The experts do each task from a start of its own (the same starts for every reward, probe_experts). A wall "
          "is a demonstration along which the reward's potential falls below its best so far by more than the "
          "escape probe's bound: a fall in the way of any policy that does the task as the experts do.\n\n";
  }
  bool probed = false;
  for (const auto& n : reward_names()) probed = detail::escape_table(md, o, n) || probed;
  char wall[16];
  std::snprintf(wall, sizeof wall, "%.2f", escape_wall);
  if (probed)
    md += "From the last world of up to " + std::to_string(escape_episodes) +
        " failed evaluation episodes per run, the task's experts carry on to the goal (escape_probe.hpp). \"stops\": "
        "the motion the oracle places those worlds in; the rises sum each potential's change over the experts' steps "
        "in that motion, summed over tasks and seeds; \"against\": the share of those steps where the oracle's "
        "potential rose and the reward's fell; \"walls\": the continuations whose reward potential falls by more than " +
        std::string(wall) +
        " below its best since the stop, counted at the motion of their deepest fall, with its mean depth; "
        "at their tops (where the potential stood before the fall), the motion the reward read most often there, and "
        "in brackets how many of those tops it read as another motion than the oracle's. A rise well below the "
        "oracle's, many steps against it or many walls stand between where the policies stop and the goal.\n";
  std::ofstream out(path);
  out << md;
  if (!out) throw io_error("cannot write '" + path.string() + "'");
}

// Success rate of training episodes against environment steps, mean ± std over seeds (Appendix F);
// one panel per task, smoothed over a few updates.
inline void write_learning_curves(const std::filesystem::path& path, const std::vector<RunResult>& runs,
                                  const std::vector<int>& tasks, const std::vector<std::string>& rewards) {
  plot::Figure fig;
  fig.title = "Learning curves (success rate of training episodes, mean +- std over seeds)";
  fig.columns = std::min<int>(3, int(tasks.size()));
  for (int t : tasks) {
    plot::Chart c;
    c.title = std::string(tw::task_names[std::size_t(t)]);
    c.x_label = "environment steps";
    c.y_label = "success rate";
    c.y_min = 0, c.y_max = 1;
    for (const auto& name : rewards) {
      std::vector<const RunResult*> mine;
      for (const auto& r : runs)
        if (r.task == t && r.reward == name && !r.curve_steps.empty()) mine.push_back(&r);
      if (mine.empty()) continue;
      std::size_t n = mine[0]->curve_steps.size();
      for (const auto* r : mine) n = std::min(n, r->curve_steps.size());
      plot::Series s;
      s.label = name;
      s.dashed = name == "sparse";
      const std::size_t window = std::max<std::size_t>(1, n / 25);
      for (std::size_t k = 0; k < n; ++k) {
        std::vector<double> at;
        for (const auto* r : mine) {
          double sum = 0;
          std::size_t cnt = 0;
          for (std::size_t w = k + 1 >= window ? k + 1 - window : 0; w <= k; ++w) sum += r->curve_success[w], ++cnt;
          at.push_back(sum / double(cnt));
        }
        const Summary m = summarise(at);
        s.x.push_back(double(mine[0]->curve_steps[k]));
        s.y.push_back(m.mean);
        s.std.push_back(m.std);
      }
      c.series.push_back(std::move(s));
    }
    fig.charts.push_back(std::move(c));
  }
  plot::write_figure_png(path.string(), fig);
}

// A chart of every reward's potential along one video of `task`.
inline plot::Chart potential_chart(const std::string& title, const std::vector<tw::World>& frames, int task,
                                   const RewardZoo& zoo, const std::vector<std::string>& rewards) {
  plot::Chart c;
  c.title = title;
  c.x_label = "frame";
  c.y_label = "potential (scaled)";
  c.y_min = -0.05, c.y_max = 1.05;  // every reward function's potential spans [0, 1] over the task
  for (const auto& name : rewards) {
    if (name == "sparse") continue;
    const auto reward = zoo.make(name, task);
    plot::Series s;
    s.label = name;
    s.y = potential_curve(*reward, frames, task, zoo.frame());
    for (std::size_t k = 0; k < s.y.size(); ++k) s.x.push_back(double(k));
    c.series.push_back(std::move(s));
  }
  return c;
}

// Figure 4 (expert videos of four tasks of growing length), Appendix B.1 (a misordered "reach the blue
// block" video under "open the light then open the drawer then reach the blue block"), and a correct
// and an incorrect video of one instruction (Figure 5's comparison).
inline void write_potential_figures(const std::filesystem::path& dir, const RewardZoo& zoo,
                                    const std::vector<std::string>& rewards) {
  const std::vector<int> fig4 = {tw::task_index("pick the blue block"),
                                 tw::task_index("open the drawer then move the blue block to the drawer"),
                                 tw::task_index("open the light then open the drawer then reach the blue block"),
                                 tw::task_index("open the box then open the light then open the drawer then reach the blue block")};
  plot::Figure f{"Potential along expert videos (Figure 4)", {}, 2};
  for (int t : fig4) f.charts.push_back(potential_chart(std::string(tw::task_names[std::size_t(t)]), tw::run_task(t, 424242).frames, t, zoo, rewards));
  plot::write_figure_png((dir / "potential_tasks.png").string(), f);

  const int misordered_task = tw::task_index("open the light then open the drawer then reach the blue block");
  const auto cases = tw::misordered_cases();
  const tw::MisorderedCase* latest = nullptr;  // the paper's case: the last stage, "reach the blue block"
  for (const auto& c : cases)
    if (c.task == misordered_task && (!latest || c.stage > latest->stage)) latest = &c;
  if (latest) {
    const tw::MisorderedCase& c = *latest;
    plot::Figure m{"Misordered action (Appendix B.1)", {}, 1, 800, 500};
    m.charts.push_back(potential_chart("instruction: " + std::string(tw::task_names[std::size_t(c.task)]) + "; video: " +
                                           std::string(tw::task(c.task).stages[std::size_t(c.stage)].name),
                                       tw::run_misordered(c, 777).frames, c.task, zoo, rewards));
    plot::write_figure_png((dir / "potential_misordered.png").string(), m);
  }

  // Correct: the expert of "open the drawer then open the light"; incorrect: the light first and then
  // the box instead of the drawer, under the same instruction (the goal is never reached).
  const int task = tw::task_index("open the drawer then open the light");
  tw::World start;
  start.reset(tw::task(task).initial, 99);
  const std::vector<tw::Motion> wrong = {tw::Motion::push_button, tw::Motion::reach_box_holder_back, tw::Motion::slide_box_forward};
  plot::Figure c{"Correct and incorrect videos for \"open the drawer then open the light\"", {}, 2};
  c.charts.push_back(potential_chart("correct video", tw::run_task(task, 99).frames, task, zoo, rewards));
  c.charts.push_back(potential_chart("incorrect video (light, then the box)", tw::run_motions(start, wrong, 99).frames, task, zoo, rewards));
  plot::write_figure_png((dir / "potential_correct_incorrect.png").string(), c);
}

}  // namespace victor::rl
