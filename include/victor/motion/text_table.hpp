// The frozen language embeddings the MPE is trained and run against: l^mo of every schema motion, by
// MotionId, then l^n of "arbitrary movement" in the last row (§4.3).
#pragma once

#include <string>
#include <vector>

#include "victor/concepts.hpp"
#include "victor/knowledge/schema.hpp"

namespace victor {

inline const std::string arbitrary_movement_text = "arbitrary movement";

template <TextEncoder Text>
Matrix motion_text_table(const Schema& schema, const Text& text) {
  std::vector<std::string> texts = schema.motions;
  texts.push_back(arbitrary_movement_text);
  Matrix out;
  text.encode(texts, out);
  return out;
}

}  // namespace victor
