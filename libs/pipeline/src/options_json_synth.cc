// to JSON of libs/synth's summary (dataset synth's run.json results).
#include "options_json.h"

namespace semslam::synth {

// SynthOptions' codec is libs/synth's own (synth/synth_options_json.h), the one definition of
// the layout semslam_synth.json also carries.

// run.json "results" of dataset synth. Elsewhere in run.json: total_s, render_ms_median
// (timings); out_dir and camera are not written.
void to_json(nlohmann::json& j, const SynthSummary& s) {
  j = {{"frames", s.frames},
       {"imu_samples", s.imu_samples},
       {"triangles", s.triangles},
       {"objects", s.objects},
       {"classes", s.classes},
       {"scene", s.scene},
       {"trajectory", s.trajectory},
       {"duration_s", s.duration_s},
       {"path_length_m", s.path_length_m}};
}

}  // namespace semslam::synth
