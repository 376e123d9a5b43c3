semslam_add_tool(view_scene SOURCES main.cc
  DEPS semslam::io semslam::mapping semslam::eval_reconstruction semslam::pipeline nlohmann_json::nlohmann_json fmt::fmt)

# The page's script bundle (three.js + web/src/viewer.js), bundled at build time with esbuild from
# web/node_modules (`npm ci` in tools/view_scene/web installs the versions package-lock.json pins;
# npm is needed once, never at view time). Without it view_scene fails with the command to run and
# its tests skip. The flags are package.json's "build" script's.
set(view_scene_web ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(view_scene_bundle ${CMAKE_BINARY_DIR}/bin/view_scene_web/viewer.js)
find_program(SEMSLAM_NODE node)
if(SEMSLAM_NODE AND EXISTS ${view_scene_web}/node_modules/.bin/esbuild
   AND EXISTS ${view_scene_web}/node_modules/three/package.json)
  add_custom_command(OUTPUT ${view_scene_bundle}
    COMMAND ${view_scene_web}/node_modules/.bin/esbuild src/viewer.js --bundle --minify
            --format=iife --target=es2019 --legal-comments=eof --log-level=warning --outfile=${view_scene_bundle}
    WORKING_DIRECTORY ${view_scene_web}
    DEPENDS ${view_scene_web}/src/viewer.js ${view_scene_web}/package-lock.json
    COMMENT "view_scene: bundling three.js and the viewer page (esbuild)")
  add_custom_target(view_scene_bundle ALL DEPENDS ${view_scene_bundle})
  add_dependencies(view_scene view_scene_bundle)
else()
  message(STATUS "view_scene: no page bundle (needs node and `npm ci` in tools/view_scene/web, then re-run cmake); "
                 "view_scene will report it and its tests skip")
endif()
