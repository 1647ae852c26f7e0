# The learners: an Eigen MLP with Adam, PPO, the paper-001 tasks on in-process tables. No DDS.
# MODULE mode: Debian's protobuf ships no CMake config.
find_package(Protobuf MODULE REQUIRED)
protobuf_generate_cpp(FOOS_LEARNING_PROTO_SRCS FOOS_LEARNING_PROTO_HDRS checkpoint.proto)
add_library(foos_learning STATIC
  src/mlp.cpp
  src/hyperparameters.cpp
  src/checkpoint.cpp
  src/observation.cpp
  src/rod_task.cpp
  src/tick_tack.cpp
  src/shaping.cpp
  src/dribble.cpp
  src/forward_pass.cpp
  src/task_factory.cpp
  src/task_batch.cpp
  src/ppo.cpp
  src/curriculum.cpp
  src/policy_runner.cpp
  src/policy_player.cpp
  src/policy_agent.cpp
  ${FOOS_LEARNING_PROTO_SRCS}
)
target_include_directories(foos_learning PUBLIC include ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(foos_learning SYSTEM PUBLIC ${Protobuf_INCLUDE_DIRS})
target_link_libraries(foos_learning PUBLIC foos_config foos_sim2d foos_players Eigen3::Eigen
                                           ${Protobuf_LIBRARIES})

# Paper 000 (Star-Kick): lock by parameter search, slide-kick by imitation, on sim2d. No DDS.
protobuf_generate_cpp(FOOS_STARKICK_PROTO_SRCS FOOS_STARKICK_PROTO_HDRS starkick.proto)
add_library(foos_starkick STATIC
  src/starkick/ball_model.cpp
  src/starkick/lock.cpp
  src/starkick/table_rig.cpp
  src/starkick/lock_action.cpp
  src/starkick/trial.cpp
  src/starkick/segments.cpp
  src/starkick/slide_kick.cpp
  src/starkick/experiment.cpp
  src/starkick/files.cpp
  src/starkick/session.cpp
  ${FOOS_STARKICK_PROTO_SRCS}
)
target_include_directories(foos_starkick PUBLIC include ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(foos_starkick SYSTEM PUBLIC ${Protobuf_INCLUDE_DIRS})
target_link_libraries(foos_starkick PUBLIC foos_learning foos_sim2d foos_control foos_vision
                                           ${Protobuf_LIBRARIES})

# Diagnostic: which open-loop passes get past an opponent from the forward pass's start.
add_executable(pass_search src/pass_search.cpp)
target_link_libraries(pass_search PRIVATE foos_learning)
set_target_properties(pass_search PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
