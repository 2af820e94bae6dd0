// ClassifierStates: the learned object states of the stage detector (§4.2) as a StateEstimator: a detector's
// boxes -> crops -> the object-state classifier; an object without a box has unknown_state.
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
  };

  ClassifierStates() = default;
  explicit ClassifierStates(StateClassifier<T> classifier, D detector = {})
      : classifier_(std::move(classifier)), detector_(std::move(detector)) {}

  const StateClassifier<T>& classifier() const { return classifier_; }

  workspace_type make_workspace(const Schema& schema, std::size_t n) const {
    if (schema.objects.size() != classifier_.object_count())
      throw shape_error("ClassifierStates: the schema has " + std::to_string(schema.objects.size()) +
                        " objects, the classifier was trained for " + std::to_string(classifier_.object_count()));
    workspace_type ws;
    ws.objects = schema.objects.size();
    ws.samples.reserve(n * ws.objects);
    ws.owner.reserve(n * ws.objects);
    return ws;
  }

  void estimate(std::span<const Observation> obs, std::span<ObjectStates> out, workspace_type& ws) const {
    ws.samples.clear();
    ws.owner.clear();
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
    for (std::size_t s = 0; s < ws.samples.size(); ++s)
      out[ws.owner[s].first][std::size_t(ws.owner[s].second)] = classifier_.predict(ws.samples, s, ws.classifier);
  }

 private:
  StateClassifier<T> classifier_;
  D detector_;
};

}  // namespace victor
