# The camera and the ball tracker: geometry, calibration, detection, tracking and the simulated
# camera. No DDS here (the service is services/vision).
add_library(foos_vision STATIC
  src/camera.cpp
  src/calibration.cpp
  src/detector.cpp
  src/tracker.cpp
  src/pipeline.cpp
  src/frame_source.cpp
  src/sim_camera.cpp
)
target_include_directories(foos_vision PUBLIC include)
target_link_libraries(foos_vision PUBLIC foos_sim2d foos_config Eigen3::Eigen
                                         opencv_core opencv_imgproc opencv_calib3d opencv_aruco
                                         opencv_videoio opencv_imgcodecs)
target_include_directories(foos_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# GCC 12 reports Eigen's 2-vector AVX loads as out of bounds (a false positive of its
# -Warray-bounds with -mavx2; the code reads inside the object).
target_compile_options(foos_vision PRIVATE -Wno-array-bounds)
