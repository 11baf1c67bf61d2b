add_library(drapery_commands STATIC
  command_ids.h document_command.h settings_commands.h
  job.cpp job.h
  mesh_commands.cpp mesh_commands.h
  geometry_commands.cpp geometry_commands.h
  fold_commands.cpp fold_commands.h
  simulation_commands.cpp simulation_commands.h
)
target_include_directories(drapery_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drapery_commands PUBLIC drapery_model)
