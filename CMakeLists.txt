cmake_minimum_required(VERSION 3.25)
# C is needed: VTK's CMake config looks for MPI, which wants a C compiler.
project(Drapery VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(DRAPERY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(DRAPERY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# Fuzzing (clang): the whole build instrumented for libFuzzer with ASan and UBSan; only the
# tests/fuzz targets are meant to be built in such a tree (scripts/fuzz).
option(DRAPERY_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(DRAPERY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DRAPERY_FUZZ needs clang: cmake -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
add_compile_definitions(_USE_MATH_DEFINES)

include(GNUInstallDirs)

find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Concurrent Test)
find_package(OpenMesh REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(ZLIB REQUIRED)
# Only the OpenCV modules Drapery uses: highgui (and everything above it) links Qt5 on Debian.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs ximgproc)
# Only the VTK modules the view needs. Never GUISupportQt: Debian builds it against Qt5.
find_package(VTK REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonColor RenderingCore RenderingOpenGL2 RenderingAnnotation
  InteractionStyle InteractionWidgets RenderingFreeType RenderingUI)
find_package(benchmark REQUIRED)
# Bullet's soft body is the simulation benchmark's peer baseline; nothing else links it.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
# CGAL's hole filling is the eraser benchmark's peer baseline (header-only; the benchmark only).
find_package(CGAL REQUIRED)
# glTF, FBX and COLLADA are read by assimp, in a process of its own (app/scene_reader_main.cpp).
find_package(assimp 5.2 REQUIRED)

set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)

enable_testing()

add_subdirectory(model)
add_subdirectory(commands)
add_subdirectory(views)
add_subdirectory(app)
add_subdirectory(tests)
if(DRAPERY_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

install(FILES resources/drapery.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES resources/icons/drapery.svg
        DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)

