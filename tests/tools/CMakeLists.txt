# End-to-end contracts every tool shares (--config, run.json, deprecated flag spellings).
set(contract_tools dataset vio_run fuse_tsdf segment eval_ate eval_completeness)
foreach(t IN LISTS contract_tools)
  if(NOT TARGET ${t})
    return()
  endif()
endforeach()
semslam_add_test(tool_contract_test SOURCES tool_contract_test.cc DEPS nlohmann_json::nlohmann_json)
add_dependencies(tool_contract_test ${contract_tools})
