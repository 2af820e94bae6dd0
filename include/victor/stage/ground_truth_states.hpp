// GroundTruthStates: object states read from the observation's ground truth, as the paper's policy
// training does with a ground-truth detector (§5.1); a missing annotation gives unknown states.
#pragma once

#include <span>
#include <string>

#include "victor/knowledge/schema.hpp"
#include "victor/observation.hpp"

namespace victor {

struct GroundTruthStates {
  struct workspace_type {
    std::size_t objects = 0;
  };

  workspace_type make_workspace(const Schema& s, std::size_t) const { return {s.objects.size()}; }

  void estimate(std::span<const Observation> obs, std::span<ObjectStates> out, workspace_type& ws) const {
    for (std::size_t i = 0; i < obs.size(); ++i) {
      if (obs[i].states && obs[i].states->size() != ws.objects)
        throw shape_error("GroundTruthStates: observation " + std::to_string(i) + " has " +
                          std::to_string(obs[i].states->size()) + " object states, the schema has " +
                          std::to_string(ws.objects));
      out[i] = obs[i].states ? *obs[i].states : ObjectStates(ws.objects);
    }
  }
};

}  // namespace victor
