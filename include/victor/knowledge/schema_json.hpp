// Reads a world schema from victor's schema JSON (the format of knowledge/schemas/*.hpp) and gives
// the built-in schemas `paper-sim` and `xskill`.
#pragma once

#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "victor/knowledge/schema.hpp"
#include "victor/knowledge/schemas/paper_sim.hpp"
#include "victor/knowledge/schemas/xskill.hpp"

namespace victor {

namespace detail {

inline const nlohmann::json& require(const nlohmann::json& j, const char* key, nlohmann::json::value_t type,
                                     const std::string& where) {
  auto it = j.find(key);
  if (it == j.end()) throw schema_error(where + ": missing field \"" + key + "\"");
  if (it->type() != type && !(type == nlohmann::json::value_t::number_unsigned && it->is_number_integer()))
    throw schema_error(where + "." + key + ": expected " + nlohmann::json(type).type_name() + ", got " +
                       it->type_name());
  return *it;
}

inline std::string require_string(const nlohmann::json& j, const std::string& where) {
  if (!j.is_string()) throw schema_error(where + ": expected a string, got " + std::string(j.type_name()));
  return j.get<std::string>();
}

inline Conditions read_conditions(const Schema& s, const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw schema_error(where + ": expected an object mapping object names to states");
  Conditions out;
  for (auto& [object, state] : j.items()) {
    const ObjectId o = s.object_index(object, where);
    out.emplace_back(o, s.state_index(o, require_string(state, where + "." + object), where + "." + object));
  }
  return out;
}

}  // namespace detail

// Parses and validates a schema; every error names the field and what was expected.
inline Schema schema_from_json(const std::string& text, const std::string& source = "schema") {
  using V = nlohmann::json::value_t;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw parse_error(source + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw schema_error(source + ": expected a JSON object");
  Schema s;
  s.name = detail::require(j, "name", V::string, source).get<std::string>();
  const auto& objects = detail::require(j, "objects", V::array, source);
  if (objects.empty() || objects.size() > max_objects)
    throw schema_error(source + ".objects: expected 1.." + std::to_string(max_objects) + " objects");
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const std::string where = source + ".objects[" + std::to_string(i) + "]";
    const auto& o = objects[i];
    if (!o.is_object()) throw schema_error(where + ": expected an object");
    ObjectSpec spec;
    spec.name = detail::require(o, "name", V::string, where).get<std::string>();
    if (s.find_object(spec.name)) throw schema_error(where + ": duplicate object \"" + spec.name + "\"");
    for (const auto& st : detail::require(o, "states", V::array, where))
      spec.states.push_back(detail::require_string(st, where + ".states"));
    if (spec.states.empty()) throw schema_error(where + ".states: an object needs at least one state");
    spec.note = o.value("note", "");
    s.objects.push_back(spec);
    const ObjectId id = ObjectId(s.objects.size() - 1);
    if (o.contains("default"))
      s.objects.back().default_state = s.state_index(id, detail::require_string(o["default"], where + ".default"),
                                                     where + ".default");
    for (const auto& m : detail::require(o, "motions", V::array, where)) {
      const std::string motion = detail::require_string(m, where + ".motions");
      if (s.find_motion(motion)) throw schema_error(where + ".motions: \"" + motion + "\" is listed twice");
      s.motions.push_back(motion);
      s.motion_object.push_back(id);
      s.objects.back().motions.push_back(MotionId(s.motions.size() - 1));
    }
  }
  if (auto it = j.find("motion_aliases"); it != j.end()) {
    if (!it->is_object()) throw schema_error(source + ".motion_aliases: expected an object");
    for (auto& [alias, target] : it->items())
      s.motion_aliases.emplace(alias, s.motion_index(detail::require_string(target, source + ".motion_aliases"),
                                                     source + ".motion_aliases." + alias));
  }
  const auto& stages = detail::require(j, "stages", V::array, source);
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const std::string where = source + ".stages[" + std::to_string(i) + "]";
    const auto& st = stages[i];
    if (!st.is_object()) throw schema_error(where + ": expected an object");
    StageTemplate t;
    t.name = detail::require(st, "name", V::string, where).get<std::string>();
    t.object = s.object_index(detail::require(st, "object", V::string, where).get<std::string>(), where + ".object");
    if (auto pre = st.find("preconditions"); pre != st.end()) {
      if (!pre->is_array()) throw schema_error(where + ".preconditions: expected a list of alternatives");
      for (std::size_t k = 0; k < pre->size(); ++k)
        t.preconditions.push_back(detail::read_conditions(s, (*pre)[k], where + ".preconditions[" + std::to_string(k) + "]"));
    }
    if (auto eff = st.find("effects"); eff != st.end()) t.effects = detail::read_conditions(s, *eff, where + ".effects");
    for (const auto& m : detail::require(st, "motions", V::array, where)) {
      const MotionId id = s.motion_index(detail::require_string(m, where + ".motions"), where + ".motions");
      if (s.motion_object[id] != t.object)
        throw schema_error(where + ".motions: \"" + s.motions[id] + "\" belongs to \"" +
                           s.objects[s.motion_object[id]].name + "\", not to the stage's object \"" +
                           s.objects[t.object].name + "\"");
      t.motions.push_back(id);
    }
    if (t.motions.empty()) throw schema_error(where + ".motions: a stage needs at least one motion");
    s.stages.push_back(std::move(t));
  }
  if (auto it = j.find("synonyms"); it != j.end()) {
    if (!it->is_object()) throw schema_error(source + ".synonyms: expected an object of phrase rewrites");
    for (auto& [from, to] : it->items()) s.synonyms.emplace_back(from, detail::require_string(to, source + ".synonyms"));
  }
  if (auto it = j.find("examples"); it != j.end()) {
    if (!it->is_array()) throw schema_error(source + ".examples: expected a list");
    for (std::size_t i = 0; i < it->size(); ++i) {
      const std::string where = source + ".examples[" + std::to_string(i) + "]";
      const auto& e = (*it)[i];
      SchemaExample ex{detail::require(e, "instruction", V::string, where).get<std::string>(), s.default_states()};
      if (e.contains("initial"))
        for (const auto& [o, st] : detail::read_conditions(s, e["initial"], where + ".initial")) ex.initial[o] = st;
      s.examples.push_back(std::move(ex));
    }
  }
  return s;
}

inline Schema schema_from_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io_error("cannot open schema file \"" + path + "\"");
  std::ostringstream text;
  text << in.rdbuf();
  return schema_from_json(text.str(), path);
}

namespace schemas {

inline std::shared_ptr<const Schema> paper_sim() {
  static const auto s = std::make_shared<const Schema>(schema_from_json(paper_sim_json, "paper-sim"));
  return s;
}
inline std::shared_ptr<const Schema> xskill() {
  static const auto s = std::make_shared<const Schema>(schema_from_json(xskill_json, "xskill"));
  return s;
}
// "paper-sim", "xskill", or the path of a schema JSON file.
inline std::shared_ptr<const Schema> by_name(const std::string& name) {
  if (name == "paper-sim") return paper_sim();
  if (name == "xskill") return xskill();
  return std::make_shared<const Schema>(schema_from_file(name));
}

}  // namespace schemas
}  // namespace victor
