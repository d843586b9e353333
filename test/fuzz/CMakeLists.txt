# The libFuzzer targets (issue 9), built with clang in their own tree (build-fuzz/, `make
# test` and `make fuzz`): the project's sources compiled again with coverage instrumentation,
# AddressSanitizer and UndefinedBehaviorSanitizer. Each target replays its committed corpus
# (corpus/<target>/) in make test; `make fuzz` searches on from there.
cmake_minimum_required(VERSION 3.16)
project(valvetrain_hil_fuzz LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
if(NOT VT_MESSAGE_INCLUDE)
  message(FATAL_ERROR "VT_MESSAGE_INCLUDE: the main build's devel/include (the generated message headers)")
endif()
set(SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_compile_options(-g -O1 ${SANITIZE} -fsanitize=fuzzer-no-link)
add_link_options(${SANITIZE})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(catkin REQUIRED COMPONENTS roscpp rosbag sensor_msgs std_msgs)
find_package(FFTW3 QUIET)
find_library(FFTW3_LIBRARY fftw3 REQUIRED)

# What the loader and the comparison need of the model (the dynamics are not on these paths).
set(MODEL_SOURCES ${ROOT}/src/model/cam_profile.cpp ${ROOT}/src/model/periodic_smoothing_spline.cpp
  ${ROOT}/src/model/phasing.cpp ${ROOT}/src/model/names.cpp)
file(GLOB CONFIG_SOURCES ${ROOT}/src/config/*.cpp)
file(GLOB ANALYSIS_SOURCES ${ROOT}/src/analysis/*.cpp)
file(GLOB SENSOR_SOURCES ${ROOT}/src/sensors/*.cpp)
add_library(fuzz_core STATIC ${MODEL_SOURCES} ${CONFIG_SOURCES} ${ANALYSIS_SOURCES} ${SENSOR_SOURCES})
target_include_directories(fuzz_core PUBLIC ${ROOT}/include ${ROOT}/src/config ${ROOT}/src/model)
target_link_libraries(fuzz_core PUBLIC Eigen3::Eigen yaml-cpp OpenSSL::Crypto ${FFTW3_LIBRARY})

# The CAN receive path with the loop it commands (its model a stand-in: fuzz_can_receive.cpp).
add_library(fuzz_can STATIC ${ROOT}/src/runtime/can_bridge.cpp ${ROOT}/src/runtime/can_frames.cpp
  ${ROOT}/src/runtime/can_profile.cpp ${ROOT}/src/runtime/paced_simulation.cpp
  ${ROOT}/src/runtime/realtime_setup.cpp ${ROOT}/src/runtime/output_faults.cpp ${ROOT}/src/runtime/phase_lock.cpp
  ${ROOT}/src/runtime/bench_controller_stub.cpp
  ${ROOT}/src/can/in_memory_bus.cpp
  ${ROOT}/src/can/generated/valvetrain_hil.c)
target_include_directories(fuzz_can PUBLIC ${ROOT}/include ${ROOT}/src/can/generated)
target_link_libraries(fuzz_can PUBLIC fuzz_core pthread)

add_executable(fuzz_engine_config fuzz_engine_config.cpp)
target_link_libraries(fuzz_engine_config fuzz_core)
add_executable(fuzz_bag_reader fuzz_bag_reader.cpp ${ROOT}/src/ros/bag_channels.cpp ${ROOT}/src/ros/bag_structure.cpp)
target_include_directories(fuzz_bag_reader PRIVATE ${VT_MESSAGE_INCLUDE} ${catkin_INCLUDE_DIRS})
target_link_libraries(fuzz_bag_reader fuzz_core ${catkin_LIBRARIES})
add_executable(fuzz_can_receive fuzz_can_receive.cpp)
target_link_libraries(fuzz_can_receive fuzz_can)
foreach(t fuzz_engine_config fuzz_bag_reader fuzz_can_receive)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
