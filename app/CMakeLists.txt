# The default models are generated at build time by their documented generator
# (model/mesh/default_models.cpp) and embedded; nothing binary is kept in the source tree.
add_executable(drapery-modelgen model_generator_main.cpp)
target_link_libraries(drapery-modelgen PRIVATE drapery_model)
set(DRAPERY_MODEL_DIR ${CMAKE_BINARY_DIR}/generated/models)
set(DRAPERY_MODELS ${DRAPERY_MODEL_DIR}/skirt.drapery ${DRAPERY_MODEL_DIR}/curtain.drapery)
add_custom_command(
  OUTPUT ${DRAPERY_MODELS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${DRAPERY_MODEL_DIR}
  COMMAND drapery-modelgen ${DRAPERY_MODEL_DIR}
  DEPENDS drapery-modelgen
  COMMENT "Generating the default cloth models")

# Embedded resources (default models, icon), shared by the editor and the CLI.
add_library(drapery_resources STATIC embedded_models.cpp embedded_models.h)
target_include_directories(drapery_resources PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drapery_resources PUBLIC drapery_model)
qt_add_resources(drapery_resources drapery_models
  PREFIX /
  BASE ${CMAKE_BINARY_DIR}/generated
  FILES ${DRAPERY_MODELS})
qt_add_resources(drapery_resources drapery_icons
  PREFIX /
  BASE ${PROJECT_SOURCE_DIR}/resources
  FILES ${PROJECT_SOURCE_DIR}/resources/icons/drapery.svg)

add_library(drapery_cli_lib STATIC cli.cpp cli.h)
target_include_directories(drapery_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drapery_cli_lib PUBLIC drapery_commands drapery_resources drapery_views Qt6::Widgets)

add_library(drapery_app_lib STATIC main_window.cpp main_window.h gl_format.h
  mesh_dialogs.cpp mesh_dialogs.h
  import_options.cpp import_options.h
  background_jobs.cpp background_jobs.h document_menus.cpp document_menus.h
  image_export.cpp image_export.h sketch_import.cpp sketch_import.h
  simulation_controller.cpp simulation_controller.h recovery.cpp recovery.h
  mesh_actions.cpp mesh_actions.h window_place.cpp window_place.h)
target_include_directories(drapery_app_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drapery_app_lib PUBLIC drapery_views drapery_resources Qt6::Widgets Qt6::Concurrent)

add_executable(drapery main.cpp)
target_link_libraries(drapery PRIVATE drapery_app_lib)

add_executable(drapery-cli cli_main.cpp)
target_link_libraries(drapery-cli PRIVATE drapery_cli_lib)

# assimp runs in this process only (see its header): a crash there is a refused file, not a lost
# session. It shares the stream's header and file helpers with the model.
add_executable(drapery-scene-reader scene_reader_main.cpp)
target_link_libraries(drapery-scene-reader PRIVATE drapery_core assimp::assimp)
set_target_properties(drapery-scene-reader PROPERTIES AUTOMOC OFF AUTORCC OFF)
# Every binary that imports a mesh needs the reader: build it with them.
add_dependencies(drapery drapery-scene-reader)
add_dependencies(drapery-cli drapery-scene-reader)

install(TARGETS drapery-scene-reader RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/drapery)
install(TARGETS drapery drapery-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${DRAPERY_MODELS} DESTINATION ${CMAKE_INSTALL_DATADIR}/drapery/models)
