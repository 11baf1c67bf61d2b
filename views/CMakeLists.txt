add_library(drapery_views STATIC
  cloth_view.cpp cloth_view.h
  mesh_to_polydata.cpp mesh_to_polydata.h
  profile_editor.cpp profile_editor.h
  fold_panels.cpp fold_panels.h
  simulation_panel.cpp simulation_panel.h
  sketch_import_panel.cpp sketch_import_panel.h
  overlay_stroke.h
  tools/tool.h
  tools/view_picker.cpp tools/view_picker.h
  tools/erase_selection.cpp tools/erase_selection.h
  tools/brush_tools.cpp tools/brush_tools.h
  tools/stroke_tools.cpp tools/stroke_tools.h
  tools/overlay_tool.cpp tools/overlay_tool.h
  tools/gesture_tools.cpp tools/gesture_tools.h
  tools/tool_box.cpp tools/tool_box.h
)
target_include_directories(drapery_views PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(drapery_views PUBLIC drapery_commands Qt6::Widgets Qt6::OpenGLWidgets
  PRIVATE ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS drapery_views MODULES ${VTK_LIBRARIES})
