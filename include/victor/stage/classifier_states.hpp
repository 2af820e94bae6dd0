// ClassifierStates: the learned object states of the stage detector (§4.2) as a StateEstimator: a detector's
// boxes -> crops -> the object-state classifier; an object without a box has unknown_state. Optionally an
// uncertain prediction keeps the state the object last had in the same environment of the batch.
#pragma once

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "victor/stage/detector.hpp"
#include "victor/stage/state_classifier.hpp"

namespace victor {

template <Detector D = GroundTruthDetector, class T = float>
class ClassifierStates {
 public:
  struct workspace_type {
    std::size_t objects = 0;
    std::vector<StateSample> samples;
    std::vector<std::pair<std::size_t, ObjectId>> owner;  // (observation, object) of each sample
    ObjectBoxes boxes;
    typename StateClassifier<T>::workspace_type classifier;
    // Per environment of the batch (observation i of every call is environment i), the states last estimated.
    std::vector<ObjectStates> last;
  };

  ClassifierStates() = default;
  // hold_margin: beyond the paper, a prediction whose relevance margin (StateClassifier::margin) is below it
  // does not change a state the object already has in that environment: a state changes only when it is seen
  // clearly. Some states cannot be seen in one frame (a held block keeps the support it was lifted from).
  // 0 makes every frame independent, as in the paper.
  explicit ClassifierStates(StateClassifier<T> classifier, D detector = {}, float hold_margin = 0)
      : classifier_(std::move(classifier)), detector_(std::move(detector)), hold_margin_(hold_margin) {}

  const StateClassifier<T>& classifier() const { return classifier_; }
  float hold_margin() const { return hold_margin_; }

  workspace_type make_workspace(const Schema& schema, std::size_t n) const {
    if (schema.objects.size() != classifier_.object_count())
      throw shape_error("ClassifierStates: the schema has " + std::to_string(schema.objects.size()) +
                        " objects, the classifier was trained for " + std::to_string(classifier_.object_count()));
    workspace_type ws;
    ws.objects = schema.objects.size();
    ws.samples.reserve(n * ws.objects);
    ws.owner.reserve(n * ws.objects);
    ws.last.assign(n, ObjectStates(ws.objects));
    return ws;
  }

  void estimate(std::span<const Observation> obs, std::span<ObjectStates> out, workspace_type& ws) const {
    ws.samples.clear();
    ws.owner.clear();
    if (ws.last.size() != obs.size()) ws.last.assign(obs.size(), ObjectStates(ws.objects));  // another batch: no memory
    for (std::size_t i = 0; i < obs.size(); ++i) {
      out[i] = ObjectStates(ws.objects);
      detector_.detect(obs[i], ws.boxes);
      for (std::size_t c = 0; c < ws.objects; ++c) {
        const Box& b = ws.boxes.box[c];
        if (c >= ws.boxes.count || !ws.boxes.present[c] || !(b.width() > 0 && b.height() > 0)) continue;
        if (obs[i].frame.empty()) throw shape_error("ClassifierStates: observation " + std::to_string(i) + " has no frame");
        ws.samples.push_back({obs[i].frame, b, ObjectId(c), 0});
        ws.owner.emplace_back(i, ObjectId(c));
      }
    }
    if (ws.samples.empty()) return;
    classifier_.forward(ws.samples, ws.classifier);
    for (std::size_t s = 0; s < ws.samples.size(); ++s) {
      const auto [i, c] = ws.owner[s];
      StateId& last = ws.last[i][std::size_t(c)];
      if (last == unknown_state || !(classifier_.margin(ws.samples, s, ws.classifier) < T(hold_margin_)))
        last = classifier_.predict(ws.samples, s, ws.classifier);
      out[i][std::size_t(c)] = last;
    }
  }

  // Forgets what environment i of the batch has seen, for its next episode.
  void reset(workspace_type& ws, std::size_t i) const {
    if (i < ws.last.size()) ws.last[i] = ObjectStates(ws.objects);
  }

 private:
  StateClassifier<T> classifier_;
  D detector_;
  float hold_margin_ = 0;
};

}  // namespace victor
