<?xml version="1.0"?>
<package format="3">
  <name>valvetrain_hil</name>
  <version>0.1.0</version>
  <description>
    Hardware-in-the-loop simulator of a flexible camshaft driving eight pushrod valve-train
    elements (four-cylinder diesel): a full-fidelity reference model (CVODE) and a reduced
    real-time model, published on ROS topics and SocketCAN, with a comparison node that holds
    recorded accelerometer bags against the simulation.
  </description>
  <maintainer email="valvetrain-hil@example.com">valvetrain_hil maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend>cmake</buildtool_depend>
  <build_depend>pkg-config</build_depend>

  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <depend>sundials</depend>
  <depend>suitesparse</depend>
  <depend>fftw3</depend>

  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-rosbag</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>python3-scipy</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-yaml</test_depend>
  <exec_depend>python3-matplotlib</exec_depend>
</package>
