#pragma once
// Umbrella header: everything a robot program needs from orient (the simulator, orient::sim, is
// a library of its own with headers in orient/sim/).

#include "orient/angles.hpp"
#include "orient/box.hpp"
#include "orient/camera.hpp"
#include "orient/dataset.hpp"
#include "orient/depth_frame.hpp"
#include "orient/depth_source.hpp"
#include "orient/detector.hpp"
#include "orient/detector_trainer.hpp"
#include "orient/draw.hpp"
#include "orient/error.hpp"
#include "orient/kalman.hpp"
#include "orient/labels.hpp"
#include "orient/position.hpp"
#include "orient/results.hpp"
#include "orient/tracker.hpp"
