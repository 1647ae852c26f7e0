# The match rules fed table states, without DDS (referee::Referee), and foos-referee, which
# binds it to the topics.
add_library(foos_referee STATIC src/referee.cpp)
target_include_directories(foos_referee PUBLIC include)
target_link_libraries(foos_referee PUBLIC foos_sim2d)

add_executable(foos-referee main.cpp)
target_link_libraries(foos-referee PRIVATE foos_service foos_referee)
set_target_properties(foos-referee PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
