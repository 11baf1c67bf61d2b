# drapery_core: the pure algorithms (OpenMesh, Eigen, OpenCV, the standard library; no Qt, no VTK).
add_library(drapery_core STATIC
  errors.h project_state.h memory.cpp memory.h
  cloth_param_table.cpp cloth_param_table.h
  mesh/cloth_mesh.cpp mesh/cloth_mesh.h
  mesh/mesh_stats.cpp mesh/mesh_stats.h
  default_models.cpp default_models.h
  geometry/camera.cpp geometry/camera.h
  geometry/polyline.cpp geometry/polyline.h
  geometry/triangle_bvh.cpp geometry/triangle_bvh.h
  geometry/intersections.cpp geometry/intersections.h
  geometry/remeshing.cpp geometry/remeshing.h
  geometry/smoothing.cpp geometry/smoothing.h
  geometry/mesh_quality.cpp geometry/mesh_quality.h
  geometry/line_art.cpp geometry/line_art.h
  geometry/curvature.cpp geometry/curvature.h
  geometry/shadows.cpp geometry/shadows.h
  geometry/orient.cpp geometry/orient.h
  sketch/stroke.cpp sketch/stroke.h
  sketch/sketch_image.cpp sketch/sketch_image.h
  folds/fold_builder.cpp folds/fold_builder.h
  folds/eraser.cpp folds/eraser.h
  simulation/colliders.cpp simulation/colliders.h
  simulation/cloth_solver.cpp simulation/cloth_solver.h
  simulation/lanes.cpp simulation/lanes.h
  simulation/contact.cpp simulation/contact.h
  simulation/self_collision.cpp simulation/self_collision.h
  simulation/body_contacts.cpp simulation/body_contacts.h
  io/atomic_file.cpp io/atomic_file.h
  io/mesh_io.cpp io/mesh_io.h
  io/om_reader.cpp io/om_reader.h
  io/mesh_readers.cpp io/mesh_readers.h io/byte_cursor.h
  io/mesh_binary.cpp io/mesh_binary.h
  io/scene_import.cpp io/scene_import.h io/scene_stream.h
  io/gltf_writer.cpp io/gltf_writer.h
  io/seam_zip.cpp io/seam_zip.h
  io/picture_layers.cpp io/picture_layers.h parallel.h
)
set_target_properties(drapery_core PROPERTIES AUTOMOC OFF AUTORCC OFF)
# The solver's plain and AVX loops must round alike (see cloth_solver.cpp): no contraction into
# fused multiply-adds, whatever -march a build adds.
set_source_files_properties(simulation/cloth_solver.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
target_include_directories(drapery_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(drapery_core PUBLIC DRAPERY_VERSION="${PROJECT_VERSION}")
target_link_libraries(drapery_core PUBLIC OpenMeshCore Eigen3::Eigen
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(drapery_core SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# drapery_model: the Document and the project files (Qt Core for JSON, Qt Gui for QUndoStack).
add_library(drapery_model STATIC
  document.cpp document.h
  undo_stack.cpp undo_stack.h
  default_project.cpp default_project.h
  io/project_io.cpp io/project_io.h
  io/zip_archive.cpp io/zip_archive.h
  io/open_raster.cpp io/open_raster.h
  io/stroke_file.cpp io/stroke_file.h
  autosave.cpp autosave.h
)
target_link_libraries(drapery_model PUBLIC drapery_core Qt6::Core Qt6::Gui
  PRIVATE Qt6::Concurrent PkgConfig::LIBZIP ZLIB::ZLIB)
