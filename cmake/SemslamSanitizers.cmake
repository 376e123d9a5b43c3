# Sanitizer and fuzzing build modes (opt-in; the default build is unchanged).
#   SEMSLAM_SANITIZE=ON  ASan + UBSan for every semslam target, libraries and tests alike:
#                        -fsanitize=address,undefined -fno-sanitize-recover=undefined
#                        -fno-omit-frame-pointer -O1 -gline-tables-only (scripts/sanitize.sh, build-asan/).
#   SEMSLAM_FUZZ=ON      (clang only, implies SEMSLAM_SANITIZE) also builds fuzz/ as libFuzzer
#                        targets: the libraries carry -fsanitize=fuzzer-no-link coverage
#                        instrumentation (its callbacks are weak no-ops in the sanitizer runtime, so
#                        the unit tests of the same build dir link and run as usual) and each
#                        fuzz/<target>.cc links -fsanitize=fuzzer (scripts/fuzz.sh).
# Without SEMSLAM_FUZZ the fuzz targets still build (with any compiler) against a small driver
# that replays fuzz/corpus/<target>/ and fuzz/regressions/<target>/ as CTest tests.
option(SEMSLAM_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SEMSLAM_FUZZ "Build the fuzz/ targets as libFuzzer executables (clang; implies SEMSLAM_SANITIZE)" OFF)

if(SEMSLAM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SEMSLAM_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  set(SEMSLAM_SANITIZE ON CACHE BOOL "" FORCE)
endif()

if(SEMSLAM_SANITIZE)
  set(semslam_sanitizer_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined)
  # -gline-tables-only: file:line in every report at ~15% less compile time than -g.
  add_compile_options(${semslam_sanitizer_flags} -fno-omit-frame-pointer -O1 -gline-tables-only)
  add_link_options(${semslam_sanitizer_flags})
  if(SEMSLAM_FUZZ)
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
endif()
