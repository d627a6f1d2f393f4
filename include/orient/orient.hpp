#pragma once
// Umbrella header: everything a robot program needs from orient.

#include "orient/angles.hpp"
#include "orient/box.hpp"
#include "orient/camera.hpp"
#include "orient/depth_frame.hpp"
#include "orient/error.hpp"
#include "orient/kalman.hpp"
#include "orient/labels.hpp"
#include "orient/results.hpp"
