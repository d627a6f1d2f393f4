#pragma once
// Test support: a detector trained on synthetic_depth scenes (about 240 positives and 450
// negatives; a fraction of a second), for tests of the detector's mechanics.

#include <random>
#include <vector>

#include "orient/detector_trainer.hpp"
#include "synthetic_depth.hpp"

namespace orient::synth {

/// Training frames: `with_person` scenes with one random person, `empty` ones without.
inline std::vector<TrainingFrame> training_frames(int with_person, int empty, unsigned seed) {
  std::mt19937 rng(seed);
  const Camera cam = camera();
  std::vector<TrainingFrame> frames;
  for (int k = 0; k < with_person + empty; ++k) {
    const Rendered r = render(random_scene(rng, k < with_person ? 1 : 0), cam);
    frames.push_back({r.frame, cam, visible(r.persons), {}});
  }
  return frames;
}

// No verifier: the tests of the detector's mechanics look at the linear stage (the verifier's
// own tests turn it on).
inline DetectorTrainerParams small_training_params() {
  DetectorTrainerParams p;
  p.hard_negative_rounds = 1;
  p.verifier = false;
  return p;
}

inline TrainingResult train_small_detector(unsigned seed = 7) {
  return DetectorTrainer(small_training_params()).train(training_frames(40, 10, seed));
}

}  // namespace orient::synth
