// to/from JSON of libs/datasets' options (dataset info / convert) and their summaries.
#include "options_json.h"
#include "semslam/core/camera.h"
#include "semslam/core/check.h"
#include "semslam/core/trajectory.h"

namespace semslam::datasets {

SEMSLAM_JSON_DEFINE_FIELDS(SummaryOptions, depth_samples)
SEMSLAM_JSON_DEFINE_FIELDS(OpenOptions, layout, max_time_diff_s, time_offset_s, fail_on_error_diagnostics, max_gt_gap_s,
                           skip_bad_frames)
// Skipped: progress (callback).
SEMSLAM_JSON_DEFINE_FIELDS(ConvertOptions, input, output, to, open, overwrite, first_frame, stride, max_frames)

// The one definition is datasets::SummaryToJson (what `dataset info --json` prints): layout, root,
// frames, first_stamp_s / last_stamp_s (decimal strings, 9 digits), duration_s, rate_hz,
// resolution, camera, depth, imu (+ imu_from_cam when known), gravity_world (when known),
// ground_truth, diagnostics.
void to_json(nlohmann::json& j, const DatasetSummary& s) { j = nlohmann::json::parse(SummaryToJson(s)); }

// run.json "results" of `dataset convert`. Elsewhere in run.json: input_layout (inputs.layout);
// input_diagnostics are logged, not written.
void to_json(nlohmann::json& j, const ConvertSummary& s) {
  j = {{"frames", s.frames},
       {"gt_poses", s.gt_poses},
       {"imu_samples", s.imu_samples},
       {"depth_pixels_clipped", s.depth_pixels_clipped}};
}

}  // namespace semslam::datasets
