#pragma once
// Measured statistics of one depth image: what to compare between a simulated and a real frame
// (how much is valid, where the holes are, how wide the shadow bands are and on which side, how
// noisy and how quantised the surfaces are, by distance). A pure function of its inputs.

#include <cstddef>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace orient::sim {

/// How measure_depth() looks. The defaults suit 640x480 room-scale frames.
struct DepthStatsParams {
  double bin_m = 0.25;       ///< width of the depth bins, metres
  double max_depth_m = 8.0;  ///< bins cover [0, max_depth_m); farther readings count as valid only
  double fx_px = 525.0;      ///< focal length, for the baseline a band width implies
  /// Two readings of a row are on two sides of a depth edge when the farther exceeds the nearer
  /// by more than this fraction of the nearer.
  double edge_jump_rel = 0.1;
  int max_band_px = 60;      ///< longer runs of no reading are not shadow bands
  int ring_px = 3;           ///< width of the rings inside and outside the person mask
  int noise_patch_px = 7;    ///< side of the square patches the local plane is fitted to (odd)
  int level_min_count = 20;  ///< a depth level needs this many pixels to count as used
  /// Throws orient::InvalidParams naming the first bad field.
  void validate() const;
};

/// The horizontal transitions across depth edges whose nearer surface lies on one side: a row
/// goes from a reading to a reading farther by more than edge_jump_rel, with a run of
/// 0..max_band_px pixels of no reading between them (the band). With edges == 0 every other
/// field is NaN.
struct BandStats {
  std::size_t edges = 0;          ///< number of such transitions
  double with_band_fraction = 0;  ///< share of them with a band of at least 1 px
  double mean_width_px = 0;       ///< band width over all of them (0 for none), pixels
  double median_width_px = 0;
  /// Median over the transitions with a band of width / (fx_px * (1/z_near - 1/z_far)): the
  /// baseline of a pure occlusion band that wide (NaN when none has a band), metres.
  double median_baseline_m = 0;
};

/// One depth bin [z_lo_m, z_hi_m).
struct DepthBin {
  double z_lo_m = 0, z_hi_m = 0;
  std::size_t pixels = 0;  ///< valid pixels in the bin (the histogram)
  /// Median over the patches whose mean depth is in the bin of the std of the residual of a
  /// least-squares plane z(u, v) fitted to the patch; only patches without a hole or a depth edge
  /// count. NaN when there is none. Metres.
  double noise_m = 0;
  std::size_t noise_patches = 0;
  /// Distinct depths in the bin, rounded to 1 mm as a depth_scale 0.001 PNG stores them, that
  /// hold at least level_min_count pixels.
  std::size_t levels = 0;
  /// Mean gap between consecutive used levels, gaps over three times their median (surfaces
  /// absent from the scene) left out: the quantisation step. NaN with fewer than two levels.
  double level_step_m = 0;
};

struct DepthStats {
  int width = 0, height = 0;
  std::size_t valid = 0;                ///< pixels with a reading (> 0 and finite)
  double valid_fraction = 0;            ///< valid / (width * height)
  std::vector<DepthBin> bins;           ///< ceil(max_depth_m / bin_m) bins from 0
  bool has_mask = false;                ///< a person mask was given and is not empty
  double mask_hole_fraction = 0;        ///< share of mask pixels without a reading (NaN: no mask)
  double inner_ring_hole_fraction = 0;  ///< same for mask pixels within ring_px of its outline
  double outer_ring_hole_fraction = 0;  ///< same for non-mask pixels within ring_px of it
  BandStats band_left;   ///< bands left of the nearer surface (nearer reading on the right)
  BandStats band_right;  ///< bands right of the nearer surface
  /// The same for the transitions whose nearer reading is on the person mask (the person's own
  /// silhouette against what is behind); edges == 0 without a mask.
  BandStats person_band_left;
  BandStats person_band_right;
};

/// Statistics of `depth_m` (CV_32FC1 metres, 0 = no reading; NaN and infinity count as no
/// reading). `person_mask`, when not empty, is CV_8UC1 of the same size, non-zero on the person.
/// Throws orient::BadInput for a wrong type or size, orient::InvalidParams for bad params.
DepthStats measure_depth(const cv::Mat& depth_m, const cv::Mat& person_mask = {},
                         const DepthStatsParams& params = {});

}  // namespace orient::sim
