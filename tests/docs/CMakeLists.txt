# docs/tutorial.md, run as a user would (tests/docs/run_tutorial.py): one CTest per user path.
# Paths that need ../shared data or models carry the label realdata and skip (exit 77) without it;
# the others use only the generator. Label "docs", not "unit": they run the whole tool chain, so
# the sanitizer build (which builds only some tools) leaves them out.
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND OR NOT TARGET dataset OR NOT TARGET vio_run OR NOT TARGET eval_ate
   OR NOT TARGET fuse_tsdf OR NOT TARGET eval_completeness OR NOT TARGET segment)
  message(STATUS "tests/docs: python3 or a tool is missing; tutorial tests skipped")
  return()
endif()
get_filename_component(semslam_shared_dir ${CMAKE_SOURCE_DIR}/../shared ABSOLUTE)
foreach(path_labels IN ITEMS "evo:realdata" "semantic_mesh:realdata" "odometry_mesh:docs" "compare_seeds:docs")
  string(REPLACE ":" ";" pl "${path_labels}")
  list(GET pl 0 path)
  list(GET pl 1 label)
  add_test(NAME tutorial.${path}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_tutorial.py
                   --doc ${CMAKE_SOURCE_DIR}/docs/tutorial.md --path ${path} --bin ${CMAKE_BINARY_DIR}/bin
                   --source ${CMAKE_SOURCE_DIR} --shared ${semslam_shared_dir})
  set_tests_properties(tutorial.${path} PROPERTIES LABELS "docs;${label}" SKIP_RETURN_CODE 77 TIMEOUT 900)
endforeach()
