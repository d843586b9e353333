<!-- The live comparison: a bench bag (or the bench itself) against the simulator's virtual
     accelerometer.
       roslaunch valvetrain_hil compare.launch bag:=$(rospack find valvetrain_hil)/test/data/demo_bench.bag
     plays the bag, runs the simulator (sim.launch) and comparison_node, which publishes
     ~report (valvetrain_hil/ComparisonReport) and /diagnostics every window_cycles cam cycles.
     Leave bag empty to compare the live bench topics instead.
     Two machines: the real-time simulator on the bench PC, recording and comparison on another
     (machine:=analysis with that machine defined below, ROS_MASTER_URI pointing at the bench PC
     and ROS_IP set on both: README, "Comparing with a measurement"). -->
<launch>
  <arg name="bag" default="" doc="bag to play (empty: the bench's live topics)"/>
  <arg name="measured_topic" default="/bench/valve_accel/in_2"/>
  <arg name="measured_type" default="batch" doc="batch (AccelerometerBatch) | imu (sensor_msgs/Imu)"/>
  <arg name="measured_reference_topic" default="/bench/cam_state" doc="the bench's CamState ('' for none)"/>
  <arg name="simulated_topic" default="/valvetrain/valve_acceleration/in_2"/>
  <arg name="window_cycles" default="10"/>
  <arg name="active" default="In.2" doc="elements the simulator drives"/>
  <arg name="cam_speed_rad_s" default="73.30"/>
  <arg name="machine" default="" doc="machine for the comparison and the bag player ('' : this one)"/>
  <arg name="machine_address" default="localhost"/>
  <arg name="machine_user" default="$(optenv USER root)"/>
  <arg name="machine_env_loader" default="$(find valvetrain_hil)/scripts/env_loader.sh"/>

  <machine if="$(eval machine != '')" name="$(arg machine)" address="$(arg machine_address)"
           user="$(arg machine_user)" env-loader="$(arg machine_env_loader)"/>

  <include file="$(find valvetrain_hil)/launch/sim.launch">
    <arg name="active" value="$(arg active)"/>
    <arg name="cam_speed_rad_s" value="$(arg cam_speed_rad_s)"/>
  </include>

  <node if="$(eval bag != '')" pkg="rosbag" type="play" name="bench_player" args="--quiet $(arg bag)"
        machine="$(arg machine)"/>

  <node pkg="valvetrain_hil" type="comparison_node" name="comparison" output="screen" machine="$(arg machine)">
    <param name="measured_topic" value="$(arg measured_topic)"/>
    <param name="measured_type" value="$(arg measured_type)"/>
    <param name="measured_reference_topic" value="$(arg measured_reference_topic)"/>
    <param name="simulated_topic" value="$(arg simulated_topic)"/>
    <param name="window_cycles" value="$(arg window_cycles)"/>
  </node>
</launch>
