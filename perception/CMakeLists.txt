# perception: spot detection, pixel to point, smoothing, dwell, keyboard layouts, cloud filters,
# occupancy map, ArUco calibration. OpenCV, PCL and OctoMap stay private to this target.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d aruco dnn)
find_package(PCL 1.13 REQUIRED COMPONENTS common filters)
find_package(octomap REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)

add_library(laserbt_perception
  aruco_calibration.cpp
  classical_detector.cpp
  classical_detector_model.cpp
  crop_cnn.cpp
  crop_cnn_kernels.cpp
  crop_cnn_kernels_avx2.cpp
  cloud_filters.cpp
  dwell_tracker.cpp
  exposure_check.cpp
  half_res_maps.cpp
  hsv_baseline_detector.cpp
  keyboard_layout.cpp
  learned_detector.cpp
  mask_regions.cpp
  motion_cue.cpp
  proposal_ranker_model.cpp
  occupancy_map.cpp
  pixel_to_point.cpp
  spot_detector.cpp
  spot_pipeline.cpp
  spot_proposals.cpp
  spot_smoother.cpp
  steady_light_filter.cpp
  temporal_gate.cpp
)
add_library(laserbt::perception ALIAS laserbt_perception)
# The crop networks' kernels: once with the build's flags, once with AVX2 + FMA (used only where
# the CPU has them, perception/crop_cnn.h). Contraction lets a * b + c become one FMA.
set_source_files_properties(crop_cnn_kernels.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=fast")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|i.86")
  set_source_files_properties(crop_cnn_kernels_avx2.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=fast")
endif()
target_link_libraries(laserbt_perception
  PUBLIC
    laserbt::core
    Eigen3::Eigen
  PRIVATE
    laserbt::build_options
    ${OpenCV_LIBS}
    ${PCL_LIBRARIES}
    octomap
    octomath
    tinyxml2::tinyxml2
)
target_include_directories(laserbt_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_compile_definitions(laserbt_perception PRIVATE ${PCL_DEFINITIONS}
  LASERBT_PERCEPTION_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
