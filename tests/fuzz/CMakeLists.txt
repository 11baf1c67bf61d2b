# libFuzzer targets (clang only; configured with -DDRAPERY_FUZZ=ON, run by scripts/fuzz). The whole
# build is instrumented (fuzzer-no-link, ASan, UBSan) so coverage reaches into the model.
foreach(target fuzz_mesh fuzz_project fuzz_sketch fuzz_scene)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE drapery_model)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_sketch PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
