// ClassifierStates: the learned object states of the stage detector (§4.2) as a StateEstimator: a detector's
// boxes -> crops -> the object-state classifier; an object without a box has unknown_state. Optionally an
// uncertain prediction keeps the state the object last had in the same environment of the batch, and
// tune_hold_margins picks how uncertain, per object, on training videos.
#pragma once

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "victor/stage/detector.hpp"
#include "victor/stage/state_classifier.hpp"

namespace victor {

// The state an object has after a prediction with relevance margin `margin`: the prediction, unless the
// object already has a state and the prediction is less clear than `hold`.
inline StateId hold_rule(StateId last, StateId predicted, float margin, float hold) {
  return last == unknown_state || !(margin < hold) ? predicted : last;
}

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
  // hold_margins: beyond the paper, per object, a prediction whose relevance margin (StateClassifier::margin) is
  // below it does not change a state the object already has in that environment: a state changes only when it is
  // seen clearly. Some states cannot be seen in one frame (a held block keeps the support it was lifted from).
  // 0 makes every frame independent, as in the paper; tune_hold_margins picks them on training videos.
  ClassifierStates(StateClassifier<T> classifier, D detector, std::vector<float> hold_margins)
      : classifier_(std::move(classifier)), detector_(std::move(detector)), hold_margins_(std::move(hold_margins)) {
    if (hold_margins_.size() != classifier_.object_count())
      throw shape_error("ClassifierStates: " + std::to_string(hold_margins_.size()) + " hold margins for a classifier of " +
                        std::to_string(classifier_.object_count()) + " objects");
  }
  // One hold margin for every object.
  explicit ClassifierStates(StateClassifier<T> classifier, D detector = {}, float hold_margin = 0)
      : ClassifierStates(classifier, std::move(detector), std::vector<float>(classifier.object_count(), hold_margin)) {}

  const StateClassifier<T>& classifier() const { return classifier_; }
  const std::vector<float>& hold_margins() const { return hold_margins_; }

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
        if (!ws.boxes.found(c)) continue;
        if (obs[i].frame.empty()) throw shape_error("ClassifierStates: observation " + std::to_string(i) + " has no frame");
        ws.samples.push_back({obs[i].frame, ws.boxes.box[c], ObjectId(c), 0});
        ws.owner.emplace_back(i, ObjectId(c));
      }
    }
    if (ws.samples.empty()) return;
    classifier_.forward(ws.samples, ws.classifier);
    for (std::size_t s = 0; s < ws.samples.size(); ++s) {
      const auto [i, c] = ws.owner[s];
      StateId& last = ws.last[i][std::size_t(c)];
      last = hold_rule(last, classifier_.predict(ws.samples, s, ws.classifier), float(classifier_.margin(ws.samples, s, ws.classifier)),
                       hold_margins_[std::size_t(c)]);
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
  std::vector<float> hold_margins_;
};

// Per object, the hold margin among `candidates` with which ClassifierStates, run over each video from its first
// frame on the video's boxes, gets the most known states right; ties go to the smaller margin. Tune on training
// videos: the validation split is for measuring.
template <class T>
std::vector<float> tune_hold_margins(const StateClassifier<T>& classifier, std::span<const TrainingVideo> videos,
                                     std::span<const float> candidates) {
  if (candidates.empty()) throw error("tune_hold_margins: no candidate margins");
  const std::size_t objects = classifier.object_count();
  std::vector<std::vector<std::size_t>> right(objects, std::vector<std::size_t>(candidates.size(), 0));
  typename StateClassifier<T>::workspace_type ws;
  std::vector<StateSample> samples;
  std::vector<StateId> predicted, truth;
  std::vector<float> margin;
  for (const auto& v : videos) {
    samples.clear();
    truth.clear();
    for (std::size_t f = 0; f < v.frames.size() && f < v.boxes.size(); ++f)
      for (std::size_t c = 0; c < objects; ++c) {
        if (!v.boxes[f].found(c)) continue;
        samples.push_back({v.frames[f], v.boxes[f].box[c], ObjectId(c), 0});
        truth.push_back(f < v.states.size() && c < v.states[f].size() ? v.states[f][c] : unknown_state);
      }
    if (samples.empty()) continue;
    classifier.forward(samples, ws);
    predicted.clear();
    margin.clear();
    for (std::size_t s = 0; s < samples.size(); ++s) {
      predicted.push_back(classifier.predict(samples, s, ws));
      margin.push_back(float(classifier.margin(samples, s, ws)));
    }
    for (std::size_t h = 0; h < candidates.size(); ++h) {
      std::vector<StateId> last(objects, unknown_state);
      for (std::size_t s = 0; s < samples.size(); ++s) {
        const auto c = std::size_t(samples[s].object);
        last[c] = hold_rule(last[c], predicted[s], margin[s], candidates[h]);
        right[c][h] += truth[s] != unknown_state && last[c] == truth[s];
      }
    }
  }
  std::vector<float> best(objects);
  for (std::size_t c = 0; c < objects; ++c) {
    std::size_t h = 0;
    for (std::size_t k = 1; k < candidates.size(); ++k)
      if (right[c][k] > right[c][h] || (right[c][k] == right[c][h] && candidates[k] < candidates[h])) h = k;
    best[c] = candidates[h];
  }
  return best;
}

}  // namespace victor
