# ecodrive_add_child_directories(): add every subfolder of the current source folder that has a
# CMakeLists.txt, in sorted order (tests/<area>/, tools/<tool>/).
function(ecodrive_add_child_directories)
  file(GLOB children LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT children)
  foreach(child ${children})
    if(IS_DIRECTORY ${child} AND EXISTS ${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()
