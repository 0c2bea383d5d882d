# Tests of laserbt::perception. Rendered-frame tests use the simulated camera (laserbt::sim).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc aruco dnn)

# The suites of the hand-vectorised code (and of the proposals' vectorised peak test and the
# run labelling); tools/test.sh also runs them under AddressSanitizer + UBSan (label simd).
set(LASERBT_SIMD_SUITES crop_cnn_test half_res_maps_test mask_regions_test spot_proposals_test)

function(laserbt_perception_test test_name)
  add_executable(perception_${test_name} ${test_name}.cpp)
  target_link_libraries(perception_${test_name} PRIVATE
    laserbt::build_options laserbt::perception GTest::gtest_main ${ARGN})
  target_compile_definitions(perception_${test_name} PRIVATE
    LASERBT_TREES_DIR="${PROJECT_SOURCE_DIR}/trees")
  if(test_name IN_LIST LASERBT_SIMD_SUITES)
    gtest_discover_tests(perception_${test_name} TEST_PREFIX "perception."
      PROPERTIES LABELS simd)
  else()
    gtest_discover_tests(perception_${test_name} TEST_PREFIX "perception.")
  endif()
endfunction()

laserbt_perception_test(cloud_filters_test)
laserbt_perception_test(dwell_tracker_test)
laserbt_perception_test(half_res_maps_test)
laserbt_perception_test(mask_regions_test ${OpenCV_LIBS})
laserbt_perception_test(motion_cue_test)
laserbt_perception_test(keyboard_layout_test)
laserbt_perception_test(occupancy_map_test)
laserbt_perception_test(pixel_to_point_test)
laserbt_perception_test(spot_detector_test)
laserbt_perception_test(spot_smoother_test)
laserbt_perception_test(temporal_gate_test)
# CropCnn against OpenCV DNN on the checked-in ONNX models (perception/models/, the test's data).
laserbt_perception_test(crop_cnn_test ${OpenCV_LIBS})
target_compile_definitions(perception_crop_cnn_test PRIVATE
  LASERBT_PERCEPTION_MODELS_DIR="${PROJECT_SOURCE_DIR}/perception/models"
  LASERBT_PERCEPTION_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# Tests on frames from the simulated camera (and images drawn with OpenCV).
if(TARGET laserbt::sim)
  laserbt_perception_test(aruco_calibration_test laserbt::sim ${OpenCV_LIBS})
  laserbt_perception_test(classical_detector_test laserbt::sim ${OpenCV_LIBS})
  laserbt_perception_test(exposure_check_test laserbt::sim)
  laserbt_perception_test(spot_pipeline_test laserbt::sim ${OpenCV_LIBS})
  laserbt_perception_test(steady_light_filter_test laserbt::sim laserbt::sim_world)
  find_package(nlohmann_json REQUIRED)
  laserbt_perception_test(spot_proposals_test laserbt::sim nlohmann_json::nlohmann_json
    ${OpenCV_LIBS})
  target_compile_definitions(perception_spot_proposals_test PRIVATE
    LASERBT_PERCEPTION_MODELS_DIR="${PROJECT_SOURCE_DIR}/perception/models")
  # The checked-in ONNX models (perception/models/) are the test's data.
  laserbt_perception_test(learned_detector_test laserbt::sim GTest::gmock)
  target_compile_definitions(perception_learned_detector_test PRIVATE
    LASERBT_PERCEPTION_MODELS_DIR="${PROJECT_SOURCE_DIR}/perception/models")
else()
  message(WARNING "laserbt::sim not found: rendered-frame perception tests are not built")
endif()
