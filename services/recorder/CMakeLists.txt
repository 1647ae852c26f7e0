# Recordings: the protobuf file format (recording.proto, generated into the build tree at build
# time), the foos_recording library (writer, reader, IDL <-> protobuf) and foos-recorder.
# MODULE mode: Debian's protobuf ships no CMake config, only FindProtobuf's view of it.
find_package(Protobuf MODULE REQUIRED)

protobuf_generate_cpp(FOOS_RECORDING_PB_SRCS FOOS_RECORDING_PB_HDRS recording.proto)
# Generated code is not ours to keep warning-free; a separate target so that -w stays on it.
add_library(foos_recording_pb STATIC ${FOOS_RECORDING_PB_SRCS} ${FOOS_RECORDING_PB_HDRS})
target_include_directories(foos_recording_pb SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}
                                                           ${Protobuf_INCLUDE_DIRS})
target_link_libraries(foos_recording_pb PUBLIC protobuf::libprotobuf)
target_compile_options(foos_recording_pb PRIVATE -w)

add_library(foos_recording STATIC src/recording.cpp src/convert.cpp)
target_include_directories(foos_recording PUBLIC include)
target_link_libraries(foos_recording PUBLIC foos_recording_pb foos_msgs)

add_executable(foos-recorder main.cpp)
target_link_libraries(foos-recorder PRIVATE foos_recording foos_service)
set_target_properties(foos-recorder PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
