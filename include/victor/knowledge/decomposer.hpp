// The offline decomposer: instruction + initial states -> TaskKnowledge without an LLM (§4.1's role).
// It matches the instruction's clauses to the schema's stage templates, orders them (then, after,
// before, ...), and simulates the templates' effects to fill in each stage's environment and the goal.
#pragma once

#include <algorithm>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "victor/knowledge/lenient_json.hpp"
#include "victor/knowledge/task_knowledge.hpp"
#include "victor/utf8.hpp"

namespace victor {

namespace detail {

using Words = std::vector<std::string>;

inline constexpr std::size_t max_instruction_bytes = 4096;

// Lower-cased words; sentence punctuation becomes a "," separator, other symbols split words.
inline Words words_of(std::string_view text) {
  Words out;
  std::string word;
  const auto flush = [&] {
    if (!word.empty()) out.push_back(std::move(word)), word.clear();
  };
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c >= 0x80) {
      word += char(c);
    } else if (c >= 'A' && c <= 'Z') {
      word += char(c - 'A' + 'a');
    } else if (c == '\'') {
      continue;  // "don't" -> "dont": apostrophes never separate
    } else {
      flush();
      if (std::string_view(",;.!?:").find(char(c)) != std::string_view::npos) out.emplace_back(",");
    }
  }
  flush();
  return out;
}

inline std::string join(const Words& w, std::size_t from = 0, std::size_t to = std::string::npos) {
  std::string out;
  for (std::size_t i = from; i < std::min(to, w.size()); ++i) out += (out.empty() ? "" : " ") + w[i];
  return out;
}

inline bool starts_with_at(const Words& w, std::size_t i, const Words& phrase) {
  if (phrase.empty() || i + phrase.size() > w.size()) return false;
  return std::equal(phrase.begin(), phrase.end(), w.begin() + std::ptrdiff_t(i));
}

inline Words without_articles(const Words& w) {
  Words out;
  for (const auto& x : w)
    if (x != "the" && x != "a" && x != "an") out.push_back(x);
  return out;
}

inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// Words of the English frame around the steps; removed before matching.
inline const std::vector<Words>& filler_phrases() {
  static const std::vector<Words> fillers = {
      {"i", "would", "like", "you", "to"}, {"i", "want", "you", "to"}, {"could", "you"}, {"can", "you"},
      {"would", "you"}, {"will", "you"}, {"you", "should"}, {"the", "robot", "should"}, {"go", "ahead", "and"},
      {"please"}, {"kindly"}, {"robot"}};
  return fillers;
}

// Words that end one step and start the next.
inline const std::vector<Words>& separator_phrases() {
  static const std::vector<Words> separators = {
      {"and", "after", "that"}, {"and", "then"}, {"after", "that"}, {"and", "finally"}, {"then"}, {"next"},
      {"finally"}, {"first"}, {"firstly"}, {"second"}, {"secondly"}, {"third"}, {"lastly"}, {"afterwards"},
      {"subsequently"}, {"also"}, {"and"}, {","}};
  return separators;
}

class InstructionParser {
 public:
  explicit InstructionParser(const Schema& s) : schema_(s) {
    for (const auto& [from, to] : s.synonyms) synonyms_.emplace_back(words_of(from), words_of(to));
    // Longest phrase first, so "turn on" wins over "on".
    std::stable_sort(synonyms_.begin(), synonyms_.end(),
                     [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
    for (const auto& t : s.stages) {
      templates_.push_back(without_articles(words_of(t.name)));
      for (const auto& w : templates_.back()) vocabulary_.push_back(w);
    }
    for (const auto& [from, to] : synonyms_) vocabulary_.insert(vocabulary_.end(), from.begin(), from.end());
  }

  // The stage templates the instruction names, in the order they are to be done.
  std::vector<std::size_t> parse(std::string_view instruction) const {
    require_utf8(instruction, "instruction");
    if (instruction.size() > max_instruction_bytes)
      throw parse_error("instruction: " + std::to_string(instruction.size()) + " bytes; at most " +
                        std::to_string(max_instruction_bytes) + " are accepted");
    const Words words = rewrite(strip_fillers(base_forms(words_of(instruction))));
    std::vector<std::size_t> order;
    std::vector<std::size_t> deferred;  // "before X, Y": X waits until Y is placed
    for (const Words& clause : split(words)) {
      const auto relation = std::find_if(clause.begin(), clause.end(),
                                         [](const std::string& w) { return w == "before" || w == "after"; });
      std::vector<std::size_t> steps;
      if (relation == clause.end()) {
        steps.push_back(match(clause));
      } else {
        const Words left(clause.begin(), relation), right(relation + 1, clause.end());
        const bool before = *relation == "before";
        if (left.empty()) {  // leading "before X" / "after X"
          const std::size_t x = match(right);
          if (before) {
            deferred.push_back(x);
            continue;
          }
          steps.push_back(x);
        } else {  // "A before B" = A, B; "A after B" = B, A
          const std::size_t a = match(left), b = match(right);
          steps = before ? std::vector{a, b} : std::vector{b, a};
        }
      }
      order.insert(order.end(), steps.begin(), steps.end());
      order.insert(order.end(), deferred.begin(), deferred.end());
      deferred.clear();
    }
    order.insert(order.end(), deferred.begin(), deferred.end());
    if (order.empty()) throw parse_error("instruction: no step found in \"" + std::string(instruction) + "\"");
    return order;
  }

 private:
  bool known_word(const std::string& w) const {
    return std::find(vocabulary_.begin(), vocabulary_.end(), w) != vocabulary_.end();
  }

  // "opening" -> "open", "placing" -> "place", "putting" -> "put" when the base form is a schema word.
  Words base_forms(Words w) const {
    for (auto& x : w) {
      if (x.size() < 5 || !x.ends_with("ing") || known_word(x)) continue;
      const std::string stem = x.substr(0, x.size() - 3);
      for (const std::string& base : {stem, stem + "e", stem.substr(0, stem.size() - 1)})
        if (known_word(base)) {
          x = base;
          break;
        }
    }
    return w;
  }

  static Words strip_fillers(const Words& w) {
    Words out;
    for (std::size_t i = 0; i < w.size();) {
      const auto& fillers = filler_phrases();
      const auto f = std::find_if(fillers.begin(), fillers.end(), [&](const Words& p) { return starts_with_at(w, i, p); });
      if (f != fillers.end()) {
        i += f->size();
        continue;
      }
      out.push_back(w[i++]);
    }
    return out;
  }

  Words rewrite(const Words& w) const {
    Words out;
    for (std::size_t i = 0; i < w.size();) {
      const auto s = std::find_if(synonyms_.begin(), synonyms_.end(),
                                  [&](const auto& p) { return starts_with_at(w, i, p.first); });
      if (s == synonyms_.end()) {
        out.push_back(w[i++]);
        continue;
      }
      out.insert(out.end(), s->second.begin(), s->second.end());
      i += s->first.size();
    }
    return out;
  }

  static std::vector<Words> split(const Words& w) {
    std::vector<Words> clauses(1);
    for (std::size_t i = 0; i < w.size();) {
      const auto& seps = separator_phrases();
      const auto s = std::find_if(seps.begin(), seps.end(), [&](const Words& p) { return starts_with_at(w, i, p); });
      if (s == seps.end()) {
        clauses.back().push_back(w[i++]);
        continue;
      }
      i += s->size();
      if (!clauses.back().empty()) clauses.emplace_back();
    }
    if (clauses.back().empty()) clauses.pop_back();
    return clauses;
  }

  std::size_t match(const Words& clause) const {
    const Words key = without_articles(clause);
    for (std::size_t t = 0; t < templates_.size(); ++t)
      if (templates_[t] == key) return t;
    // Name the unparsed words and the closest stage names.
    const std::string text = join(clause);
    std::vector<std::pair<std::size_t, std::size_t>> ranked;
    for (std::size_t t = 0; t < schema_.stages.size(); ++t)
      ranked.emplace_back(edit_distance(text, schema_.stages[t].name), t);
    std::sort(ranked.begin(), ranked.end());
    std::string closest;
    for (std::size_t r = 0; r < std::min<std::size_t>(3, ranked.size()); ++r)
      closest += (r ? ", \"" : "\"") + schema_.stages[ranked[r].second].name + "\"";
    throw parse_error("instruction: cannot parse \"" + (text.empty() ? std::string("(nothing)") : text) +
                      "\"; closest stages: " + closest);
  }

  const Schema& schema_;
  std::vector<std::pair<Words, Words>> synonyms_;
  std::vector<Words> templates_;
  Words vocabulary_;
};

inline std::string describe(const Schema& s, const Conditions& c) {
  std::string out;
  for (const auto& [o, st] : c) out += (out.empty() ? "\"" : " and \"") + s.objects[o].states[st] + "\"";
  return out;
}

}  // namespace detail

// Decomposes `instruction` from `initial` states (unknown entries take the schema's defaults).
// Deterministic; throws parse_error for words it cannot parse and schema_error for a plan whose
// preconditions fail (e.g. placing into a closed drawer that no earlier stage opens).
inline TaskKnowledge decompose(std::shared_ptr<const Schema> schema, std::string_view instruction,
                               ObjectStates initial = {}) {
  const Schema& s = *schema;
  ObjectStates states = s.default_states();
  for (std::size_t o = 0; o < s.objects.size() && o < initial.size(); ++o)
    if (initial.known(o)) {
      if (initial[o] < 0 || std::size_t(initial[o]) >= s.objects[o].states.size())
        throw schema_error("initial state of \"" + s.objects[o].name + "\": index " + std::to_string(initial[o]) +
                           " is out of range");
      states[o] = initial[o];
    }
  TaskKnowledge k;
  k.schema = schema;
  k.instruction = std::string(instruction);
  for (const std::size_t t : detail::InstructionParser(s).parse(instruction)) {
    const StageTemplate& tpl = s.stages[t];
    const std::string where = "stage " + std::to_string(k.stages.size()) + " \"" + tpl.name + "\"";
    if (!k.stages.empty() && k.stages.back().interacted_object == tpl.object)
      throw schema_error(where + ": interacts with \"" + s.objects[tpl.object].name +
                         "\" like the stage before it; adjacent stages must interact with different objects");
    if (!Schema::holds_any(states, tpl.preconditions)) {
      std::string needs;
      for (const auto& alt : tpl.preconditions) needs += (needs.empty() ? "" : " or ") + detail::describe(s, alt);
      throw schema_error(where + ": its precondition does not hold " +
                         (k.stages.empty() ? std::string("in the initial states") : "after the stages before it") +
                         ": needs " + needs + "; no earlier stage brings it about");
    }
    k.stages.push_back(Stage{tpl.name, tpl.object, states, tpl.motions});
    if (std::find(k.interact_objects.begin(), k.interact_objects.end(), tpl.object) == k.interact_objects.end())
      k.interact_objects.push_back(tpl.object);
    for (const auto& [o, st] : tpl.effects) states[o] = st;
  }
  k.goal = states;
  return k;
}

}  // namespace victor
