// The object that carries tests/CMakeLists.txt's precompiled header (semslam_test_pch); test
// executables reuse that header. Nothing to compile here.
