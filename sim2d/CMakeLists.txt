add_subdirectory(config)

# The simulator: a planar Box2D model of the field with the 2.5D figure model. No DDS.
add_library(foos_sim2d STATIC
  src/table_config.cpp
  src/table_model.cpp
  src/table_state.cpp
  src/physics_world.cpp
  src/step.cpp
  src/motor_inputs.cpp
  src/batch.cpp
  src/match.cpp
  src/render.cpp
)
target_include_directories(foos_sim2d PUBLIC include)
target_link_libraries(foos_sim2d PUBLIC foos_config box2d::box2d Threads::Threads
                                        opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
target_include_directories(foos_sim2d SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# Which balls a figure held still catches, by rod angle and ball speed (docs/results.md, Fig. 8).
add_executable(catch_map src/catch_map.cpp)
target_link_libraries(catch_map PRIVATE foos_sim2d)
set_target_properties(catch_map PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
