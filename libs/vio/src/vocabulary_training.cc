// `vio_run --train_vocabulary`: a vocabulary from the ORB descriptors of dataset frames.
#include "semslam/core/timer.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/vio/vio_run.h"

namespace semslam::vio {

Status VocabularyTrainingOptions::Check() const {
  if (datasets.empty()) return InvalidArgument("--train_vocabulary needs at least one --train_dataset");
  if (out.empty()) return InvalidArgument("--train_vocabulary: output file is empty");
  if (stride == 0) return InvalidArgument("--train_stride must be >= 1");
  SEMSLAM_RETURN_IF_ERROR(orb.Check());
  return vocabulary.Check();
}

Expected<VocabularyTrainingSummary> TrainVocabularyFromDatasets(const VocabularyTrainingOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  Stopwatch watch;
  VocabularyTrainingSummary summary;
  std::vector<std::vector<OrbDescriptor>> images;
  datasets::ReadOptions read;
  read.color = true;
  read.gray = true;
  read.depth = false;
  read.imu = false;
  for (const auto& path : options.datasets) {
    SEMSLAM_ASSIGN_OR_RETURN(auto source, datasets::OpenDataset(path, {}));
    for (size_t i = 0; i < source->size(); i += options.stride) {
      SEMSLAM_ASSIGN_OR_RETURN(RgbdFrame frame, source->Read(i, read));
      const GrayImage gray = !frame.gray.empty() ? frame.gray : ToGray(frame.color);
      LoopFeatures f = ExtractLoopFeatures(gray, DepthImage(), source->camera(), options.orb);
      summary.descriptors += f.descriptors.size();
      images.push_back(std::move(f.descriptors));
    }
  }
  summary.images = images.size();
  SEMSLAM_ASSIGN_OR_RETURN(const Vocabulary vocabulary, Vocabulary::Train(images, options.vocabulary));
  SEMSLAM_RETURN_IF_ERROR(vocabulary.Save(options.out));
  summary.words = vocabulary.num_words();
  summary.nodes = vocabulary.num_nodes();
  summary.bytes = vocabulary.Serialize().size();
  summary.seconds = watch.ElapsedSeconds();
  return summary;
}

}  // namespace semslam::vio
