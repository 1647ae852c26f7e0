# Topic types: generated from the IDL at build time into the build tree (never committed).
# fastddsgen without -replace silently keeps stale files, hence -replace.
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(FOOS_IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(FOOS_IDL_SOURCES ${FOOS_IDL_OUT}/foos.cxx ${FOOS_IDL_OUT}/foosPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${FOOS_IDL_SOURCES} ${FOOS_IDL_OUT}/foos.h ${FOOS_IDL_OUT}/foosPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FOOS_IDL_OUT}
  COMMAND ${FASTDDSGEN} -replace -d ${FOOS_IDL_OUT} ${CMAKE_CURRENT_SOURCE_DIR}/foos.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/foos.idl
  COMMENT "fastddsgen foos.idl"
  VERBATIM)
add_library(foos_msgs STATIC ${FOOS_IDL_SOURCES})
target_include_directories(foos_msgs SYSTEM PUBLIC ${FOOS_IDL_OUT})
target_link_libraries(foos_msgs PUBLIC fastrtps fastcdr)
# Generated code is not ours to keep warning-free.
target_compile_options(foos_msgs PRIVATE -w)
