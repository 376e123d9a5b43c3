# Renderer speed: ours (TBB z-buffer + exact per-pixel shading) vs the naive single-threaded
# per-pixel x per-triangle reference renderer, on the default indoor scene; plus the whole
# `dataset synth` pipeline (render + PNG writes) for 600 frames.
if(NOT TARGET semslam_synth)
  return()
endif()
add_executable(synth_bench synth_bench.cc)
target_link_libraries(synth_bench PRIVATE semslam::synth TBB::tbb)
semslam_set_warnings(synth_bench)
set_target_properties(synth_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/benchmarks)

# Regenerates docs/images/synth_{color,depth,labels}.png: synth_docs_images OUT_DIR
add_executable(synth_docs_images synth_docs_images.cc)
target_link_libraries(synth_docs_images PRIVATE semslam::synth semslam::io semslam::io_image)
semslam_set_warnings(synth_docs_images)
set_target_properties(synth_docs_images PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/benchmarks)
