# One Qt Test binary per area (tests mirror the source tree); GUI tests run under xvfb-run.
function(drapery_test name)
  cmake_parse_arguments(T "GUI" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)
  target_link_libraries(${name} PRIVATE ${T_LIBS} Qt6::Test)
  target_compile_definitions(${name} PRIVATE DRAPERY_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  add_test(NAME ${name} COMMAND ${name})
  if(T_GUI)
    set_tests_properties(${name} PROPERTIES LABELS gui)
  else()
    set_tests_properties(${name} PROPERTIES LABELS model ENVIRONMENT QT_QPA_PLATFORM=offscreen)
  endif()
endfunction()

# Tests that import glTF, FBX or COLLADA run the scene reader from the same folder.
set(DRAPERY_SCENE_TESTS test_mesh test_malformed test_cli test_main_window)

# The independent oracle for "the surface does not pass through itself" (CGAL), compiled once.
add_library(drapery_test_oracle STATIC common/self_intersections.cpp common/self_intersections.h)
target_link_libraries(drapery_test_oracle PUBLIC drapery_core PRIVATE CGAL::CGAL)
set_target_properties(drapery_test_oracle PROPERTIES AUTOMOC OFF)

drapery_test(test_mesh SOURCES model/test_mesh.cpp LIBS drapery_model drapery_test_oracle)
drapery_test(test_geometry SOURCES model/test_geometry.cpp LIBS drapery_model drapery_test_oracle)
drapery_test(test_folds SOURCES model/test_folds.cpp LIBS drapery_model drapery_test_oracle)
drapery_test(test_simulation SOURCES model/test_simulation.cpp LIBS drapery_model drapery_test_oracle)
drapery_test(test_eraser SOURCES model/test_eraser.cpp LIBS drapery_model)
drapery_test(test_malformed SOURCES model/test_malformed.cpp LIBS drapery_model)
drapery_test(test_sketch_image SOURCES model/test_sketch_image.cpp
  LIBS drapery_model opencv_core opencv_imgproc opencv_imgcodecs opencv_ximgproc)
drapery_test(test_project SOURCES model/test_project.cpp LIBS drapery_commands Qt6::Concurrent)
drapery_test(test_commands SOURCES commands/test_commands.cpp
  LIBS drapery_commands opencv_core opencv_imgproc opencv_imgcodecs)
# The property test's thousand command sequences take about three minutes alone (folds refine the
# sheet they are drawn on, and stay editable through simulation runs); two tests at a time need
# more than Qt Test's five-minute watchdog.
set_property(TEST test_commands APPEND PROPERTY ENVIRONMENT QTEST_FUNCTION_TIMEOUT=1200000)
# Several skirt simulations in one test function, with self-collision on: beyond Qt Test's
# default 5 minutes under the sanitizers.
set_property(TEST test_simulation APPEND PROPERTY ENVIRONMENT QTEST_FUNCTION_TIMEOUT=1200000)
drapery_test(test_cli SOURCES app/test_cli.cpp LIBS drapery_cli_lib opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_definitions(test_cli PRIVATE DRAPERY_CLI_PATH="$<TARGET_FILE:drapery-cli>")
add_dependencies(test_cli drapery-cli)
drapery_test(test_main_window GUI SOURCES app/test_main_window.cpp
  LIBS drapery_app_lib drapery_cli_lib opencv_core opencv_imgproc opencv_imgcodecs
  PkgConfig::LIBZIP)

foreach(t IN LISTS DRAPERY_SCENE_TESTS)
  add_dependencies(${t} drapery-scene-reader)
endforeach()

add_executable(drapery-bench bench/bench_main.cpp bench/bench_cgal.cpp)
target_link_libraries(drapery-bench PRIVATE drapery_commands drapery_cli_lib benchmark::benchmark PkgConfig::BULLET CGAL::CGAL
  opencv_core opencv_imgproc opencv_imgcodecs opencv_ximgproc)
target_include_directories(drapery-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)
add_dependencies(drapery-bench drapery-scene-reader)
# CGAL's hole fairing solves with Eigen.
target_compile_definitions(drapery-bench PRIVATE CGAL_EIGEN3_ENABLED DRAPERY_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")

# No include from a lower layer into a higher one, and no Qt or VTK in the pure algorithms.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(layering PROPERTIES LABELS model)
