# Shared by the services: options, model loading, drop counting, topic <-> domain conversion,
# the players' input (table_state and the ball estimate), the experiments' table reset.
# The lockstep protocol without a transport: the roster of who answers which tick, and one
# side's control in lockstep (foos-control's logic). No DDS; unit-tested without processes.
add_library(foos_lockstep STATIC src/roster.cpp src/side_control.cpp)
target_include_directories(foos_lockstep PUBLIC include)
target_link_libraries(foos_lockstep PUBLIC foos_control)

add_library(foos_service STATIC src/service.cpp src/convert.cpp src/player_input.cpp
            src/table_reset.cpp src/validate.cpp)
target_include_directories(foos_service PUBLIC include)
target_link_libraries(foos_service PUBLIC foos_bus foos_sim2d foos_control foos_players foos_lockstep CLI11::CLI11)
