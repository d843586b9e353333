cmake_minimum_required(VERSION 3.16)
project(valvetrain_hil VERSION 0.1.0 LANGUAGES C CXX)

# Layers (DESIGN.md): model <- config, output, analysis <- ros glue <- executables. Only the ROS
# glue and the executables see ROS headers.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS roscpp rosbag std_msgs std_srvs sensor_msgs rosgraph_msgs diagnostic_updater message_generation)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(OpenSSL REQUIRED)

add_message_files(FILES
  CamState.msg CamContact.msg CamContactArray.msg ValveTrainMotion.msg
  ValveTrainMotionArray.msg CamshaftState.msg AccelerometerBatch.msg SimulationMetadata.msg
  SimulatorStatus.msg ComparisonReport.msg)
add_service_files(FILES SetSpeed.srv Reload.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES vt_model vt_config vt_solver vt_can vt_runtime vt_output vt_analysis vt_ros
  CATKIN_DEPENDS roscpp rosbag std_msgs std_srvs sensor_msgs rosgraph_msgs diagnostic_updater message_runtime
  DEPENDS EIGEN3 YAML_CPP)

# --- physics: Eigen only ---------------------------------------------------------------
add_library(vt_model
  src/model/periodic_smoothing_spline.cpp
  src/model/cam_profile.cpp
  src/model/names.cpp
  src/model/phasing.cpp
  src/model/lubricant.cpp
  src/model/ehl_line_contact.cpp
  src/model/rigid_valve_train.cpp
  src/model/kinematic_engine.cpp
  src/model/camshaft_fe.cpp
  src/model/valve_train_element.cpp
  src/model/engine_structure.cpp
  src/model/speed_profile.cpp
  src/model/reference_model.cpp
  src/model/modal_reduction.cpp
  src/model/reduced_element.cpp
  src/model/modal_kernels.cpp
  src/model/cam_tappet_parameters.cpp
  src/model/realtime_model.cpp)
target_include_directories(vt_model PUBLIC include)
target_link_libraries(vt_model PUBLIC Eigen3::Eigen)
# The real-time model's modal loops say where reordering a sum is fine (omp simd); no OpenMP runtime.
target_compile_options(vt_model PRIVATE -fopenmp-simd)

# --- configuration: YAML -> parameter structs -------------------------------------------
add_library(vt_config
  src/config/config_error.cpp
  src/config/yaml_reader.cpp
  src/config/engine_reader.cpp
  src/config/engine_validation.cpp
  src/config/engine_loader.cpp
  src/config/speed_profile_file.cpp)
target_include_directories(vt_config PUBLIC include)
target_link_libraries(vt_config PUBLIC vt_model PRIVATE yaml-cpp OpenSSL::Crypto)

# --- integration: SUNDIALS CVODE / ARKODE with KLU ---------------------------------------
find_package(SUNDIALS 6 REQUIRED)
add_library(vt_solver src/solver/integrator.cpp)
target_include_directories(vt_solver PUBLIC include)
target_link_libraries(vt_solver PUBLIC vt_model
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::sunlinsolklu_shared
          SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixsparse_shared
          SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared)

# --- runtime: model runs independent of ROS ----------------------------------------------
# --- CAN: the frames' C code is generated from the DBC by cantools (pinned in .venv) -------
if(NOT VT_PYTHON)
  set(VT_PYTHON ${CMAKE_CURRENT_SOURCE_DIR}/.venv/bin/python)
endif()
set(VT_CAN_GENERATED ${CMAKE_BINARY_DIR}/generated/can)
add_custom_command(
  OUTPUT ${VT_CAN_GENERATED}/valvetrain_hil.c ${VT_CAN_GENERATED}/valvetrain_hil.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${VT_CAN_GENERATED}
  COMMAND ${VT_PYTHON} -m cantools generate_c_source --use-round --database-name valvetrain_hil
          -o ${VT_CAN_GENERATED} ${CMAKE_CURRENT_SOURCE_DIR}/config/valvetrain_hil.dbc
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/config/valvetrain_hil.dbc
  COMMENT "cantools: C code of the frames in config/valvetrain_hil.dbc")
add_library(vt_can src/can/in_memory_bus.cpp src/can/socketcan_bus.cpp ${VT_CAN_GENERATED}/valvetrain_hil.c)
target_include_directories(vt_can PUBLIC include PRIVATE ${VT_CAN_GENERATED})
target_include_directories(vt_can INTERFACE $<BUILD_INTERFACE:${VT_CAN_GENERATED}>)

find_package(Threads REQUIRED)
add_library(vt_runtime src/runtime/simulation.cpp src/runtime/paced_simulation.cpp src/runtime/realtime_setup.cpp
  src/runtime/can_frames.cpp src/runtime/can_bridge.cpp src/runtime/can_profile.cpp)
target_include_directories(vt_runtime PUBLIC include)
target_link_libraries(vt_runtime PUBLIC vt_model vt_solver vt_can Threads::Threads)

# --- analysis ---------------------------------------------------------------------------
find_library(FFTW3_LIBRARY fftw3 REQUIRED)
add_library(vt_analysis src/analysis/run_summary.cpp src/analysis/real_fft.cpp src/analysis/spectrum.cpp
  src/analysis/order_tracking.cpp src/analysis/comparison_metrics.cpp src/analysis/channel_comparison.cpp
  src/analysis/resonance_fit.cpp src/analysis/streaming_order_tracking.cpp src/analysis/welch_accumulator.cpp
  src/analysis/channel_analysis.cpp)
target_include_directories(vt_analysis PUBLIC include)
target_link_libraries(vt_analysis PUBLIC vt_model PRIVATE ${FFTW3_LIBRARY})

# --- output: files without ROS (CSV, atomic writes, provenance) --------------------------
set(BUILD_INFO_CPP ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
add_custom_target(vt_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUTPUT=${BUILD_INFO_CPP}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${BUILD_INFO_CPP}
  COMMENT "Recording the git revision")
add_library(vt_output src/output/atomic_file.cpp src/output/csv_sink.cpp ${BUILD_INFO_CPP})
add_dependencies(vt_output vt_build_info)
target_include_directories(vt_output PUBLIC include)
target_link_libraries(vt_output PUBLIC vt_model)

# --- ROS glue: messages, bags ------------------------------------------------------------
add_library(vt_ros src/ros/message_conversion.cpp src/ros/message_stream.cpp src/ros/bag_sink.cpp
  src/ros/bag_channels.cpp)
target_include_directories(vt_ros PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(vt_ros PUBLIC vt_output vt_analysis ${catkin_LIBRARIES})
add_dependencies(vt_ros ${PROJECT_NAME}_generate_messages_cpp)

# --- executables ---------------------------------------------------------------------------
add_executable(simulator_node src/nodes/simulator_node.cpp)
target_link_libraries(simulator_node PRIVATE vt_config vt_runtime vt_ros ${catkin_LIBRARIES})
add_dependencies(simulator_node ${PROJECT_NAME}_generate_messages_cpp)

add_executable(comparison_node src/nodes/comparison_node.cpp)
target_link_libraries(comparison_node PRIVATE vt_analysis ${catkin_LIBRARIES})
target_include_directories(comparison_node PRIVATE ${catkin_INCLUDE_DIRS})
add_dependencies(comparison_node ${PROJECT_NAME}_generate_messages_cpp)

add_executable(valvetrain
  src/cli/main.cpp src/cli/arguments.cpp src/cli/check_command.cpp src/cli/simulate_command.cpp
  src/cli/modes_command.cpp
  src/cli/engine_arguments.cpp src/cli/candump_sink.cpp src/cli/run_command.cpp src/cli/can_arguments.cpp
  src/cli/bus_load_command.cpp src/cli/compare_command.cpp
  src/cli/simulate_on_recording.cpp)
target_compile_definitions(valvetrain PRIVATE VT_SCRIPTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scripts")
target_link_libraries(valvetrain PRIVATE vt_config vt_analysis vt_runtime vt_ros)
set_target_properties(valvetrain PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/bin)

# Benchmarks are not tests: built and run by `make bench`.
add_executable(bench_reference EXCLUDE_FROM_ALL bench/bench_reference.cpp)
target_link_libraries(bench_reference PRIVATE vt_config vt_solver)
add_executable(bench_reduced_element EXCLUDE_FROM_ALL bench/bench_reduced_element.cpp)
target_link_libraries(bench_reduced_element PRIVATE vt_config vt_solver)
add_executable(bench_cutoff EXCLUDE_FROM_ALL bench/bench_cutoff.cpp)
target_link_libraries(bench_cutoff PRIVATE vt_config vt_runtime)
add_executable(bench_rt_node EXCLUDE_FROM_ALL bench/bench_rt_node.cpp)
target_link_libraries(bench_rt_node PRIVATE vt_config vt_runtime)
add_executable(bench_compare EXCLUDE_FROM_ALL bench/bench_compare.cpp)
target_link_libraries(bench_compare PRIVATE ${catkin_LIBRARIES})
target_include_directories(bench_compare PRIVATE ${catkin_INCLUDE_DIRS})
add_dependencies(bench_compare ${PROJECT_NAME}_generate_messages_cpp)
add_executable(bench_models EXCLUDE_FROM_ALL bench/bench_models.cpp)
target_link_libraries(bench_models PRIVATE vt_config vt_runtime)

install(TARGETS valvetrain comparison_node vt_model vt_config vt_solver vt_runtime vt_output vt_analysis vt_ros
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/valvetrain_hil/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# --- tests ------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  # The layer rule, checked at build time: no ROS, SUNDIALS or YAML header below the glue.
  # (catkin_run_tests_target takes the command as one string.)
  catkin_run_tests_target("layers" "header_rules" "layers-header_rules.xml"
    COMMAND "/usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/python/check_layers.py ${CMAKE_CURRENT_SOURCE_DIR} --junit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/layers-header_rules.xml")

  set(VT_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/test)
  set(VT_CONFIG_DIR ${CMAKE_CURRENT_SOURCE_DIR}/config)
  foreach(t modal_flow periodic_smoothing_spline cam_profile phasing names ehl_line_contact lubricant rigid_valve_train
          camshaft_fe valve_train_element modal_reduction cam_tappet_contact)
    catkin_add_gtest(test_${t} test/test_${t}.cpp)
    target_link_libraries(test_${t} vt_model vt_config ${GTEST_MAIN_LIBRARIES})
    target_compile_definitions(test_${t} PRIVATE VT_CONFIG_DIR="${VT_CONFIG_DIR}" VT_TEST_DATA="${VT_TEST_DATA}")
  endforeach()
  catkin_add_gtest(test_engine_loader test/test_engine_loader.cpp)
  target_link_libraries(test_engine_loader vt_config yaml-cpp ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_engine_loader PRIVATE VT_CONFIG_DIR="${VT_CONFIG_DIR}" VT_TEST_DATA="${VT_TEST_DATA}")
  catkin_add_gtest(test_reference_model test/test_reference_model.cpp)
  target_link_libraries(test_reference_model vt_config vt_solver ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_reference_model PRIVATE VT_CONFIG_DIR="${VT_CONFIG_DIR}")
  catkin_add_gtest(test_reference_dynamics test/test_reference_dynamics.cpp)
  target_link_libraries(test_reference_dynamics vt_config vt_solver ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_reference_dynamics PRIVATE VT_CONFIG_DIR="${VT_CONFIG_DIR}")
  catkin_add_gtest(test_speed_profile test/test_speed_profile.cpp)
  target_link_libraries(test_speed_profile vt_config ${GTEST_MAIN_LIBRARIES})
  find_package(rostest REQUIRED)
  add_rostest(test/rostest/simulator_node.test DEPENDENCIES simulator_node valvetrain)
  add_rostest(test/rostest/simulator_fast.test DEPENDENCIES simulator_node)
  add_rostest(test/rostest/bench_missing_interface.test DEPENDENCIES simulator_node)
  add_rostest(test/rostest/compare.test DEPENDENCIES simulator_node comparison_node)
  catkin_add_gtest(test_bench_interface test/test_bench_interface.cpp)
  target_link_libraries(test_bench_interface vt_runtime vt_can ${GTEST_MAIN_LIBRARIES})
  catkin_add_gtest(test_can_bridge test/test_can_bridge.cpp)
  target_link_libraries(test_can_bridge vt_config vt_runtime vt_can ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_can_bridge PRIVATE VT_CONFIG_DIR="${VT_CONFIG_DIR}")
  catkin_add_gtest(test_can_profile test/test_can_profile.cpp)
  target_link_libraries(test_can_profile vt_runtime vt_can ${GTEST_MAIN_LIBRARIES})
  catkin_add_gtest(test_can_frames test/test_can_frames.cpp)
  target_link_libraries(test_can_frames vt_runtime vt_can ${GTEST_MAIN_LIBRARIES})
  catkin_add_gtest(test_paced_simulation test/test_paced_simulation.cpp)
  target_link_libraries(test_paced_simulation vt_config vt_runtime ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_paced_simulation PRIVATE VT_CONFIG_DIR="${VT_CONFIG_DIR}")
  catkin_add_gtest(test_run_summary test/test_run_summary.cpp)
  target_link_libraries(test_run_summary vt_analysis ${GTEST_MAIN_LIBRARIES})
  foreach(t spectrum order_tracking comparison_metrics resonance_fit)
    catkin_add_gtest(test_${t} test/test_${t}.cpp)
    target_link_libraries(test_${t} vt_analysis ${GTEST_MAIN_LIBRARIES})
  endforeach()
  catkin_add_gtest(test_reduced_element test/test_reduced_element.cpp)
  target_link_libraries(test_reduced_element vt_config vt_solver ${GTEST_MAIN_LIBRARIES})
  catkin_add_gtest(test_realtime_model test/test_realtime_model.cpp)
  target_link_libraries(test_realtime_model vt_config vt_runtime ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_realtime_model PRIVATE VT_CONFIG_DIR="${VT_CONFIG_DIR}")
  target_compile_definitions(test_reduced_element PRIVATE VT_CONFIG_DIR="${VT_CONFIG_DIR}")
  catkin_add_gtest(test_csv_sink test/test_csv_sink.cpp)
  target_link_libraries(test_csv_sink vt_output ${GTEST_MAIN_LIBRARIES})

  # Python tests: independent readers of our outputs (python rosbag, rosbags), the CLI's
  # exit codes and messages. Run by pytest with the venv that holds the pinned PyPI tools.
  set(VT_PYTHON /usr/bin/python3 CACHE FILEPATH "Python that runs the Python tests (make test: .venv)")
  catkin_run_tests_target("pytest" "python" "pytest-python.xml"
    COMMAND "${CMAKE_COMMAND} -E env VALVETRAIN_BIN=${CATKIN_DEVEL_PREFIX}/bin/valvetrain VT_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} VT_REQUIRE_INDEPENDENT_READERS=1 ${VT_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test/python --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-python.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()
