// A user's program: decomposes a task and scores one step, through the umbrella header only.
#include <victor/victor.hpp>

int main() {
  const auto k = victor::decompose(victor::schemas::paper_sim(), "open the box then pick the blue block");
  const victor::OracleVictor model;
  auto episode = model.begin(k);
  victor::ObjectStates states = k.stages[1].environment;
  victor::Observation obs;
  obs.states = &states;
  const victor::StepInfo info = model.step(episode, obs);
  return info.stage == 1 && info.potential == 36.0f * 2 ? 0 : 1;
}
