# libs/pipeline: one RunXTool() per tool (open inputs through the codecs, call the stages, write
# outputs + run.json), the one run.json writer, --config loading and the one to/from-JSON
# definition per Options / Summary struct. nlohmann-json and yaml-cpp stay in its .cc files.
semslam_add_library(pipeline
  SOURCES
    src/config_loader.cc
    src/options_codec_datasets.cc
    src/options_codec_eval.cc
    src/options_codec_mapping.cc
    src/options_codec_mvs.cc
    src/options_codec_segmentation.cc
    src/options_codec_synth.cc
    src/options_codec_vio.cc
    src/options_json.cc
    src/options_json_datasets.cc
    src/options_json_eval.cc
    src/options_json_mapping.cc
    src/options_json_mvs.cc
    src/options_json_segmentation.cc
    src/options_json_synth.cc
    src/options_json_vio.cc
    src/run_record.cc
    src/staged_output.cc
    src/compare_runs.cc
    src/dataset_tool.cc
    src/eval_ate_tool.cc
    src/eval_completeness_tool.cc
    src/fuse_tsdf_tool.cc
    src/mvs_depth_tool.cc
    src/segment_tool.cc
    src/semantic_map_tool.cc
    src/vio_tool.cc
    src/view_scene_tool.cc
    src/eval_objects_tool.cc
    src/options_json_eval_objects.cc
    src/options_codec_eval_objects.cc
  PUBLIC_DEPS semslam::core semslam::io semslam::datasets semslam::synth semslam::mapping_pipeline semslam::mvs_pipeline semslam::segmentation
              semslam::vio semslam::eval_trajectory semslam::eval_reconstruction semslam::eval_objects
              semslam::io_image
  PRIVATE_DEPS nlohmann_json::nlohmann_json yaml-cpp)
target_compile_definitions(semslam_pipeline PRIVATE SEMSLAM_VERSION="${PROJECT_VERSION}")
# Unity batches by tool (SEMSLAM_UNITY): an archive member is one batch, so each batch holds what
# one tool links and nothing another tool needs; eval_ate must not link
# segment's OpenCV (CTest eval_ate_links_no_opencv). Measured with ld -Map: every tool links
# config_loader, run_record and staged_output, and its own options_json_* / options_codec_*
# The two eval tools share the eval codecs' batch; their own sources compile one by one.
semslam_unity_group(semslam_pipeline common config_loader run_record staged_output options_json)
semslam_unity_group(semslam_pipeline dataset
  dataset_tool options_json_datasets options_codec_datasets options_json_synth options_codec_synth)
semslam_unity_group(semslam_pipeline eval options_json_eval options_codec_eval)
# --compare and its regression gate (eval_ate, eval_completeness, eval_objects, mvs_depth): io only.
semslam_unity_group(semslam_pipeline compare compare_runs)
semslam_unity_group(semslam_pipeline mapping fuse_tsdf_tool options_json_mapping options_codec_mapping)
semslam_unity_group(semslam_pipeline mvs mvs_depth_tool options_json_mvs options_codec_mvs)
semslam_unity_group(semslam_pipeline segmentation segment_tool options_json_segmentation options_codec_segmentation)
# semantic_map (segment + fuse_tsdf in process): alone; it links both tools' batches.
semslam_unity_group(semslam_pipeline semantic_map semantic_map_tool)
semslam_unity_group(semslam_pipeline vio vio_tool options_json_vio options_codec_vio)
# view_scene's writer (view_scene, eval_completeness --viewer): alone, so eval_ate links none of it.
semslam_unity_group(semslam_pipeline view view_scene_tool)
semslam_unity_group(semslam_pipeline eval_objects eval_objects_tool options_json_eval_objects options_codec_eval_objects)

# fuse_octree's controller: its own target so that only fuse_octree links OctoMap
# (semslam::occupancy_pipeline, built when liboctomap-dev is installed).
if(TARGET semslam::occupancy_pipeline)
  add_library(semslam_pipeline_octree src/fuse_octree_tool.cc src/options_codec_octree.cc)
  add_library(semslam::pipeline_octree ALIAS semslam_pipeline_octree)
  target_link_libraries(semslam_pipeline_octree PUBLIC semslam::pipeline semslam::occupancy_pipeline
    PRIVATE nlohmann_json::nlohmann_json)
  semslam_set_warnings(semslam_pipeline_octree)
endif()

# map_objects' controller: its own target (as fuse_octree's) so that only map_objects links
# semslam::objects and through it PCL; the other tools' batches do not see libs/objects.
if(TARGET semslam::objects)
  add_library(semslam_pipeline_objects src/map_objects_tool.cc src/options_json_objects.cc src/options_codec_objects.cc)
  add_library(semslam::pipeline_objects ALIAS semslam_pipeline_objects)
  target_link_libraries(semslam_pipeline_objects PUBLIC semslam::pipeline semslam::objects
    PRIVATE nlohmann_json::nlohmann_json yaml-cpp)
  semslam_set_warnings(semslam_pipeline_objects)
  semslam_set_unity(semslam_pipeline_objects)
endif()
