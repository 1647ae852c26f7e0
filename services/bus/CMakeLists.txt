# The bus: DDS participant, typed writers/readers with per-topic QoS, the writers' identities
# under DDS Security (foos/bus/identity.h), shutdown on signals, and the gettid cache
# (foos/bus/gettid_cache.h): --undefined makes every executable that links the bus take our
# `syscall` from the archive, so that libfastrtps.so's calls bind to it.
add_library(foos_bus STATIC src/bus.cpp src/qos.cpp src/gettid_cache.cpp src/guard.cpp
            src/identity.cpp)
target_include_directories(foos_bus PUBLIC include)
# OpenSSL (libssl-dev, which libfastrtps-dev depends on and Fast DDS's security plugins use):
# the SHA-256 of a certificate subject, to check it against a participant's GUID (identity.h).
find_package(OpenSSL REQUIRED)
target_link_libraries(foos_bus PUBLIC foos_msgs fastrtps Threads::Threads ${CMAKE_DL_LIBS}
                      PRIVATE OpenSSL::Crypto)
target_link_options(foos_bus INTERFACE "LINKER:--undefined=syscall")
