# Shared by the services: options, model loading, drop counting, topic <-> domain conversion,
# the players' input (table_state and the ball estimate), the experiments' table reset.
add_library(foos_service STATIC src/service.cpp src/convert.cpp src/player_input.cpp
            src/table_reset.cpp)
target_include_directories(foos_service PUBLIC include)
target_link_libraries(foos_service PUBLIC foos_bus foos_sim2d foos_control CLI11::CLI11)
