// The schema of a world: its objects with their state descriptions and motions, and the stage
// templates (name, interacted object, preconditions, effects, motions) that tasks are built from.
#pragma once

#include <algorithm>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "victor/error.hpp"
#include "victor/observation.hpp"

namespace victor {

struct ObjectSpec {
  std::string name;                 // JSON key, e.g. "blue_block"
  std::vector<std::string> states;  // state descriptions, e.g. "The drawer is open"
  std::vector<MotionId> motions;    // the motions that act on this object
  StateId default_state = 0;        // the state an object starts in when none is given
  std::string note;                 // shown beside the object in the prompt, e.g. how the box opens
};

using Condition = std::pair<ObjectId, StateId>;  // "object is in state"
using Conditions = std::vector<Condition>;       // all must hold

struct StageTemplate {
  std::string name;                      // canonical phrase, e.g. "open the drawer"
  ObjectId object = 0;                   // the interacted object
  std::vector<Conditions> preconditions;  // one of these must hold when the stage starts (none: always)
  Conditions effects;                     // hold once the stage is done
  std::vector<MotionId> motions;         // in order
};

// An instruction with its initial states, decomposed into the prompt's worked examples.
struct SchemaExample {
  std::string instruction;
  ObjectStates initial;
};

struct Schema {
  std::string name;
  std::vector<ObjectSpec> objects;
  std::vector<std::string> motions;                    // canonical motion strings
  std::vector<ObjectId> motion_object;                 // the object each motion belongs to
  std::map<std::string, MotionId, std::less<>> motion_aliases;  // e.g. Table 7's "handle top" variants
  std::vector<StageTemplate> stages;
  std::vector<std::pair<std::string, std::string>> synonyms;    // phrase rewrites for the offline decomposer
  std::vector<SchemaExample> examples;

  std::optional<ObjectId> find_object(std::string_view object) const {
    for (std::size_t i = 0; i < objects.size(); ++i)
      if (objects[i].name == object) return ObjectId(i);
    return std::nullopt;
  }
  std::optional<StateId> find_state(ObjectId object, std::string_view state) const {
    const auto& s = objects.at(object).states;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (s[i] == state) return StateId(i);
    return std::nullopt;
  }
  std::optional<MotionId> find_motion(std::string_view motion) const {
    for (std::size_t i = 0; i < motions.size(); ++i)
      if (motions[i] == motion) return MotionId(i);
    if (auto it = motion_aliases.find(motion); it != motion_aliases.end()) return it->second;
    return std::nullopt;
  }
  std::optional<std::size_t> find_stage(std::string_view stage) const {
    for (std::size_t i = 0; i < stages.size(); ++i)
      if (stages[i].name == stage) return i;
    return std::nullopt;
  }

  // The throwing forms name what was looked up and list what is allowed.
  ObjectId object_index(std::string_view object, std::string_view where = "object") const {
    if (auto i = find_object(object)) return *i;
    throw schema_error(std::string(where) + ": unknown object \"" + std::string(object) + "\"; allowed: " +
                       join_quoted(object_names()));
  }
  StateId state_index(ObjectId object, std::string_view state, std::string_view where = "state") const {
    if (auto i = find_state(object, state)) return *i;
    throw schema_error(std::string(where) + ": unknown state \"" + std::string(state) + "\" for object \"" +
                       objects.at(object).name + "\"; allowed: " + join_quoted(objects.at(object).states));
  }
  MotionId motion_index(std::string_view motion, std::string_view where = "motion") const {
    if (auto i = find_motion(motion)) return *i;
    throw schema_error(std::string(where) + ": unknown motion \"" + std::string(motion) + "\"; allowed: " +
                       join_quoted(motions));
  }

  std::vector<std::string> object_names() const {
    std::vector<std::string> names;
    for (const auto& o : objects) names.push_back(o.name);
    return names;
  }
  std::vector<std::string> motion_names(ObjectId object) const {
    std::vector<std::string> names;
    for (MotionId m : objects.at(object).motions) names.push_back(motions[m]);
    return names;
  }
  ObjectStates default_states() const {
    ObjectStates s(objects.size());
    for (std::size_t i = 0; i < objects.size(); ++i) s[i] = objects[i].default_state;
    return s;
  }
  static bool holds(const ObjectStates& states, const Conditions& conditions) {
    return std::all_of(conditions.begin(), conditions.end(),
                       [&](const Condition& c) { return states[c.first] == c.second; });
  }
  static bool holds_any(const ObjectStates& states, const std::vector<Conditions>& alternatives) {
    return alternatives.empty() || std::any_of(alternatives.begin(), alternatives.end(),
                                               [&](const Conditions& c) { return holds(states, c); });
  }

  static std::string join_quoted(const std::vector<std::string>& items) {
    std::string out;
    for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", \"" : "\"") + items[i] + "\"";
    return out.empty() ? "(none)" : out;
  }
};

}  // namespace victor
