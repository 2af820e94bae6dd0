// TaskKnowledge in the appendix prompt's JSON format: a strict validator for LLM output (read
// leniently first) and a canonical writer, with read(write(x)) == x.
#pragma once

#include <memory>
#include <algorithm>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "victor/knowledge/lenient_json.hpp"
#include "victor/knowledge/task_knowledge.hpp"

namespace victor {

namespace detail {

inline std::string stage_where(std::size_t i) { return "stages[" + std::to_string(i) + "]"; }

inline const std::string& json_string(const nlohmann::ordered_json& j, const std::string& where) {
  if (!j.is_string()) throw schema_error(where + ": expected a string, got " + std::string(j.type_name()));
  return j.get_ref<const std::string&>();
}

inline ObjectStates read_environment(const Schema& s, const nlohmann::ordered_json& env, const std::string& where) {
  if (!env.is_object()) throw schema_error(where + ": expected an object mapping every object to its state");
  ObjectStates states(s.objects.size());
  for (auto& [object, state] : env.items()) {
    const ObjectId o = s.object_index(object, where);
    states[o] = s.state_index(o, json_string(state, where + "." + object), where + "." + object);
  }
  for (std::size_t o = 0; o < s.objects.size(); ++o)
    if (!states.known(o))
      throw schema_error(where + ": missing \"" + s.objects[o].name + "\"; every object must be listed: " +
                         Schema::join_quoted(s.object_names()));
  return states;
}

// The goal when the reader has none: the effects of the schema template the last stage instantiates.
inline ObjectStates derive_goal(const Schema& s, const Stage& last) {
  ObjectStates goal = last.environment;
  for (const auto& t : s.stages)
    if (t.object == last.interacted_object && (t.name == last.name || t.motions == last.motions)) {
      for (const auto& [o, st] : t.effects) goal[o] = st;
      break;
    }
  return goal;
}

}  // namespace detail

// Validates parsed JSON against the schema. Errors name the stage index, the field and the allowed values.
inline TaskKnowledge knowledge_from_json(const nlohmann::ordered_json& j, std::shared_ptr<const Schema> schema,
                                         std::string instruction = {}) {
  const Schema& s = *schema;
  if (!j.is_object()) throw schema_error("task knowledge: expected a JSON object with \"stages\"");
  TaskKnowledge k;
  k.schema = schema;
  k.instruction = j.contains("task") ? detail::json_string(j["task"], "task") : std::move(instruction);
  const auto stages = j.find("stages");
  if (stages == j.end() || !stages->is_array()) throw schema_error("stages: missing, or not a list");
  if (stages->empty()) throw schema_error("stages: the list is empty; at least one stage is required");
  for (std::size_t i = 0; i < stages->size(); ++i) {
    const std::string where = detail::stage_where(i);
    const auto& st = (*stages)[i];
    if (!st.is_object()) throw schema_error(where + ": expected an object");
    Stage stage;
    stage.name = st.contains("name") ? detail::json_string(st["name"], where + ".name") : std::string{};
    // The paper's own prompt spells the key "interated_object".
    const char* key = st.contains("interacted_object") ? "interacted_object" : "interated_object";
    if (!st.contains(key)) throw schema_error(where + ".interacted_object: missing");
    stage.interacted_object = s.object_index(detail::json_string(st[key], where + ".interacted_object"),
                                             where + ".interacted_object");
    if (i > 0 && k.stages.back().interacted_object == stage.interacted_object)
      throw schema_error(where + ".interacted_object: \"" + s.objects[stage.interacted_object].name +
                         "\" is also the interacted object of stage " + std::to_string(i - 1) +
                         "; adjacent stages must interact with different objects");
    if (!st.contains("environment")) throw schema_error(where + ".environment: missing");
    stage.environment = detail::read_environment(s, st["environment"], where + ".environment");
    const auto motions = st.find("motions");
    if (motions == st.end() || !motions->is_array() || motions->empty())
      throw schema_error(where + ".motions: expected a non-empty list; allowed: " +
                         Schema::join_quoted(s.motion_names(stage.interacted_object)));
    for (std::size_t m = 0; m < motions->size(); ++m) {
      const std::string mwhere = where + ".motions[" + std::to_string(m) + "]";
      const std::string& text = detail::json_string((*motions)[m], mwhere);
      const auto id = s.find_motion(text);
      if (!id || s.motion_object[*id] != stage.interacted_object)
        throw schema_error(mwhere + ": " +
                           (id ? "\"" + text + "\" is a motion of \"" + s.objects[s.motion_object[*id]].name +
                                     "\", not of the stage's interacted object"
                               : "unknown motion \"" + text + "\"") +
                           "; allowed for \"" + s.objects[stage.interacted_object].name +
                           "\": " + Schema::join_quoted(s.motion_names(stage.interacted_object)));
      stage.motions.push_back(*id);
    }
    k.stages.push_back(std::move(stage));
  }
  // interact_objects: as listed (each must be known and cover every stage), or derived in stage order.
  if (auto io = j.find("interact_objects"); io != j.end()) {
    if (!io->is_array()) throw schema_error("interact_objects: expected a list of object names");
    for (std::size_t i = 0; i < io->size(); ++i) {
      const std::string where = "interact_objects[" + std::to_string(i) + "]";
      const ObjectId o = s.object_index(detail::json_string((*io)[i], where), where);
      if (std::find(k.interact_objects.begin(), k.interact_objects.end(), o) == k.interact_objects.end())
        k.interact_objects.push_back(o);
    }
    for (std::size_t i = 0; i < k.stages.size(); ++i) {
      const ObjectId o = k.stages[i].interacted_object;
      if (std::find(k.interact_objects.begin(), k.interact_objects.end(), o) == k.interact_objects.end())
        throw schema_error("interact_objects: does not list \"" + s.objects[o].name +
                           "\", the interacted object of " + detail::stage_where(i));
    }
  } else {
    for (const auto& st : k.stages)
      if (std::find(k.interact_objects.begin(), k.interact_objects.end(), st.interacted_object) ==
          k.interact_objects.end())
        k.interact_objects.push_back(st.interacted_object);
  }
  k.goal = j.contains("goal_environment") ? detail::read_environment(s, j["goal_environment"], "goal_environment")
                                          : detail::derive_goal(s, k.stages.back());
  return k;
}

// Reads an LLM's answer (prose, fences, comments and all) and validates it strictly.
inline TaskKnowledge read_knowledge(std::string_view llm_output, std::shared_ptr<const Schema> schema,
                                    std::string instruction = {}) {
  return knowledge_from_json(LenientJsonReader::parse(llm_output), std::move(schema), std::move(instruction));
}

inline nlohmann::ordered_json environment_json(const Schema& s, const ObjectStates& states) {
  nlohmann::ordered_json env = nlohmann::ordered_json::object();
  for (std::size_t o = 0; o < s.objects.size(); ++o)
    env[s.objects[o].name] = states.known(o) ? nlohmann::ordered_json(s.objects[o].states[states[o]]) : nullptr;
  return env;
}

// The prompt's format (interact_objects; stages with name, interacted_object, environment, motions)
// preceded by the task and followed by the goal environment.
inline nlohmann::ordered_json to_json(const TaskKnowledge& k) {
  const Schema& s = *k.schema;
  nlohmann::ordered_json j;
  j["task"] = k.instruction;
  j["interact_objects"] = nlohmann::ordered_json::array();
  for (ObjectId o : k.interact_objects) j["interact_objects"].push_back(s.objects[o].name);
  j["stages"] = nlohmann::ordered_json::array();
  for (const auto& st : k.stages) {
    nlohmann::ordered_json js;
    js["name"] = st.name;
    js["interacted_object"] = s.objects[st.interacted_object].name;
    js["environment"] = environment_json(s, st.environment);
    js["motions"] = nlohmann::ordered_json::array();
    for (MotionId m : st.motions) js["motions"].push_back(s.motions[m]);
    j["stages"].push_back(std::move(js));
  }
  j["goal_environment"] = environment_json(s, k.goal);
  return j;
}

inline std::string write_knowledge(const TaskKnowledge& k) { return to_json(k).dump(4) + "\n"; }

}  // namespace victor
