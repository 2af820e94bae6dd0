// The task-knowledge prompt of the paper's appendix, rendered for any schema, instruction and
// initial states, so that any LLM can be asked and its answer fed to read_knowledge().
#pragma once

#include <algorithm>
#include <string>

#include "victor/knowledge/decomposer.hpp"
#include "victor/knowledge/knowledge_json.hpp"

namespace victor {

namespace detail {

inline std::string quoted_list(std::vector<std::string> items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", \"" : "\"") + items[i] + "\"";
  return out + "]";
}

inline std::string initial_lines(const Schema& s, const ObjectStates& states) {
  std::string out;
  for (std::size_t o = 0; o < s.objects.size(); ++o)
    out += "- " + s.objects[o].name + ": \"" + s.objects[o].states[states[o]] + "\"\n";
  return out;
}

// The answer format the prompt asks for: the prompt's keys, without the task and goal.
inline std::string answer_json(const TaskKnowledge& k) {
  auto j = to_json(k);
  j.erase("task");
  j.erase("goal_environment");
  return j.dump(4);
}

}  // namespace detail

inline std::string build_prompt(const Schema& s, const std::string& instruction, ObjectStates initial = {}) {
  ObjectStates states = s.default_states();
  for (std::size_t o = 0; o < s.objects.size() && o < initial.size(); ++o)
    if (initial.known(o)) states[o] = initial[o];
  std::string p;
  p += "You are a task splitter. Given a task, you should split it into stages and motions. Also, during "
       "transitions between stages, you must provide the environment status.\n\n## Possible Motions\n";
  for (std::size_t o = 0; o < s.objects.size(); ++o) {
    p += "\n### " + s.objects[o].name + (s.objects[o].note.empty() ? "" : " (" + s.objects[o].note + ")") + "\n";
    for (const auto& m : s.motion_names(ObjectId(o))) p += "- " + m + "\n";
  }
  auto sorted = s.object_names();
  std::sort(sorted.begin(), sorted.end());
  p += "\n## Environment Objects and States\n\nThe environment contains these objects: " + detail::quoted_list(sorted) +
       "\n\n### Possible Environment Status Sets for Each Object\n";
  for (const auto& o : s.objects) p += "- " + o.name + ": " + detail::quoted_list(o.states) + "\n";
  p += "\n## Output Format\n\nOutput should be in this JSON format:\n\n```json\n{\n    \"interact_objects\": [\"\", ...],\n"
       "    \"stages\": [\n        {\n            \"name\": \"\",\n            \"interacted_object\": \"\",\n"
       "            \"environment\": {\n                // list all the interacted object environment statuses\n"
       "            },\n            \"motions\": [\n                \"...\", // should be the motion of the "
       "interact_objects\n                \"...\"\n            ]\n        },\n        ...\n    ]\n}\n```\n\n";
  p += "## Guidelines\n\nFor every task, you should split the task into stages, motions, and also provide the "
       "environment status during stages if there are two or more stages.\n\n### Notices\n"
       "- This task involves a robot arm that is initially far from all the objects.\n"
       "  - Therefore, unless mentioned in the task goal, the first phase should be \"reach xxx.\"\n"
       "- The definition of a stage is: Complete interaction with an object.\n"
       "  - If the task has interacted with multiple objects, the stage will only change during the transition "
       "between interacted objects\n"
       "- Only perform behaviors that are mentioned in the task.\n"
       "- In the environment for each stage, list the initial environment status for each object in that stage.\n"
       "- The listed of \"environment\" object for each stage should be all of the objects\n"
       "- \"interact_objects\" should only contain the object that will be interacted\n"
       "- The adjacent interact_object should be different\n"
       "- The motion in each stage can only be subset of the interacted_object's motion list\n";
  auto schema = std::shared_ptr<const Schema>(std::shared_ptr<const Schema>{}, &s);  // non-owning alias
  for (const auto& ex : s.examples) {
    p += "\nExample:\nTask: " + ex.instruction + "\nInitial environment:\n" + detail::initial_lines(s, ex.initial) +
         "Output:\n```json\n" + detail::answer_json(decompose(schema, ex.instruction, ex.initial)) + "\n```\n";
  }
  p += "\n=====\n\nTask: " + instruction + "\nInitial environment:\n" + detail::initial_lines(s, states) + "Output:\n";
  return p;
}

}  // namespace victor
