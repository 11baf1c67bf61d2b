cmake_minimum_required(VERSION 3.25)
# Checks that no source file includes a header of a higher layer (docs/NOTES.md, "Layers"), and
# that the pure algorithm layers include no Qt or VTK. Run as a CTest test:
#   cmake -DROOT=<source dir> -P tests/check_layers.cmake
# Layers, lowest first; a file may include its own layer and the ones below it.
set(layer_patterns
  "^model/errors\\.h$|^model/parallel\\.h$|^model/mesh/"    # 0 the mesh, errors, threads
  "^model/project_state\\.h$|^model/cloth_param_table\\.|^model/memory\\.|^model/geometry/" # 1 state
  "^model/simulation/|^model/sketch/"                        # 2 solver, strokes and scans
  "^model/folds/"                                            # 3 fold builder, eraser
  "^model/io/"                                               # 4 files (Qt Core)
  "^model/[^/]+$"                                            # 5 Document, undo, autosave, defaults
  "^commands/"                                               # 6 commands
  "^views/"                                                  # 7 view, tools, panels
  "^app/")                                                   # 8 window, CLI
set(pure_layers 0 1 2 3)
set(include_roots model commands views app)

function(layer_of path out)
  set(i 0)
  foreach(pattern IN LISTS layer_patterns)
    if(path MATCHES "${pattern}")
      set(${out} ${i} PARENT_SCOPE)
      return()
    endif()
    math(EXPR i "${i} + 1")
  endforeach()
  set(${out} -1 PARENT_SCOPE)
endfunction()

file(GLOB_RECURSE sources RELATIVE "${ROOT}" "${ROOT}/model/*.h" "${ROOT}/model/*.cpp"
     "${ROOT}/commands/*.h" "${ROOT}/commands/*.cpp" "${ROOT}/views/*.h" "${ROOT}/views/*.cpp"
     "${ROOT}/app/*.h" "${ROOT}/app/*.cpp")
set(problems "")
set(checked 0)
foreach(source IN LISTS sources)
  layer_of("${source}" own)
  get_filename_component(dir "${source}" DIRECTORY)
  file(STRINGS "${ROOT}/${source}" lines REGEX "^#include [<\"]")
  foreach(line IN LISTS lines)
    if(line MATCHES "^#include \"([^\"]+)\"")
      set(name "${CMAKE_MATCH_1}")
      set(target "")
      foreach(base IN ITEMS "${dir}" ${include_roots})
        if(EXISTS "${ROOT}/${base}/${name}")
          set(target "${base}/${name}")
          break()
        endif()
      endforeach()
      if(target STREQUAL "")
        continue()  # generated (moc) or outside the tree
      endif()
      file(RELATIVE_PATH target "${ROOT}" "${ROOT}/${target}")
      layer_of("${target}" theirs)
      math(EXPR checked "${checked} + 1")
      if(theirs GREATER own)
        list(APPEND problems "${source} (layer ${own}) includes ${target} (layer ${theirs})")
      endif()
    elseif(own IN_LIST pure_layers AND line MATCHES "^#include <(Q[A-Za-z]*|vtk[A-Za-z]*)")
      list(APPEND problems "${source} is pure C++ (layer ${own}) but includes <${CMAKE_MATCH_1}>")
    endif()
  endforeach()
endforeach()
list(LENGTH sources files)
if(problems)
  list(JOIN problems "\n  " text)
  message(FATAL_ERROR "Layering: an include points upwards:\n  ${text}")
endif()
message(STATUS "Layering: ${files} files, ${checked} includes, none upwards")
