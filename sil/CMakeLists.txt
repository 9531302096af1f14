# sil/: software-in-the-loop harness. ecodrive_sil is the host library (scenarios, closed-loop
# runs, virtual vehicle, cut-in agent, traffic); executables live next to it.
file(GLOB ECODRIVE_SIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/*.cpp)
add_library(ecodrive_sil STATIC ${ECODRIVE_SIL_SOURCES})
target_include_directories(ecodrive_sil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ecodrive_sil PUBLIC ecodrive_firmware)
target_compile_options(ecodrive_sil PRIVATE ${ECODRIVE_HOST_WARNINGS} -Werror)

file(GLOB ECODRIVE_SIL_APPS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cpp)
foreach(src ${ECODRIVE_SIL_APPS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ecodrive_sil)
  target_compile_options(${name} PRIVATE ${ECODRIVE_HOST_WARNINGS} -Werror)
endforeach()
