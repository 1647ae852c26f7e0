# The learners: an Eigen MLP with Adam, PPO, the paper-001 tasks on in-process tables. No DDS.
# MODULE mode: Debian's protobuf ships no CMake config.
find_package(Protobuf MODULE REQUIRED)
protobuf_generate_cpp(FOOS_LEARNING_PROTO_SRCS FOOS_LEARNING_PROTO_HDRS checkpoint.proto)
add_library(foos_learning STATIC
  src/mlp.cpp
  src/hyperparameters.cpp
  src/checkpoint.cpp
  src/observation.cpp
  src/tick_tack.cpp
  src/task_factory.cpp
  src/task_batch.cpp
  src/ppo.cpp
  ${FOOS_LEARNING_PROTO_SRCS}
)
target_include_directories(foos_learning PUBLIC include ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(foos_learning SYSTEM PUBLIC ${Protobuf_INCLUDE_DIRS})
target_link_libraries(foos_learning PUBLIC foos_config foos_sim2d foos_players Eigen3::Eigen
                                           ${Protobuf_LIBRARIES})
