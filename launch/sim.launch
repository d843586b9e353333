<!-- The simulator alone: roslaunch valvetrain_hil sim.launch [mode:=fast] [config:=/path/engine.yaml]
     Topics under $(arg ns): cam_state, contacts, valve_train, camshaft_state, metadata (latched),
     status, valve_acceleration/in_1 .. ex_4; services set_speed, reset, pause; /diagnostics.
     README, "Running on a bench". The defaults run on a laptop (no real-time privileges). -->
<launch>
  <arg name="config" default="$(find valvetrain_hil)/config/engine_4cyl_diesel.yaml" doc="engine YAML"/>
  <arg name="ns" default="/valvetrain" doc="namespace of the node's topics and services"/>
  <arg name="mode" default="realtime" doc="realtime | fast (publishes /clock) | paused"/>
  <arg name="model" default="realtime" doc="realtime (reduced, fixed step) | reference (CVODE: fast mode only)"/>
  <arg name="cam_speed_rad_s" default="73.30" doc="start speed of the camshaft input [rad/s] (700 r/min)"/>
  <arg name="loop_rate" default="1000" doc="paced-loop rate [Hz]"/>
  <arg name="sample_rate" default="20000" doc="internal sample grid and accelerometer rate [Hz]"/>
  <arg name="state_rate" default="1000" doc="state topics and accelerometer batches [Hz]; divides sample_rate"/>
  <arg name="active" default="" doc="elements to drive, e.g. In.2,Ex.2 (default: the config's)"/>
  <arg name="sensors" default="" doc="virtual sensors file, e.g. $(find valvetrain_hil)/config/virtual_sensors.yaml (topics sensors/NAME, sensors/NAME/raw)"/>
  <arg name="speed_ramp_rad_s2" default="50" doc="ramp limit of live speed changes [rad/s^2]"/>
  <arg name="fifo_priority" default="0" doc="SCHED_FIFO priority of the loop thread (0: leave it)"/>
  <arg name="cpu" default="-1" doc="pin the loop thread to this CPU (-1: leave it)"/>
  <arg name="lock_memory" default="false" doc="mlockall the process"/>
  <arg name="enforce" default="false" doc="refuse to run when a real-time setting is refused"/>
  <group ns="$(arg ns)">
    <node pkg="valvetrain_hil" type="simulator_node" name="simulator" output="screen" required="true">
      <param name="config_file" value="$(arg config)"/>
      <param name="mode" value="$(arg mode)"/>
      <param name="model" value="$(arg model)"/>
      <param name="cam_speed_rad_s" value="$(arg cam_speed_rad_s)"/>
      <param name="loop_rate" value="$(arg loop_rate)"/>
      <param name="sample_rate" value="$(arg sample_rate)"/>
      <param name="state_rate" value="$(arg state_rate)"/>
      <param name="active" value="$(arg active)"/>
      <param name="sensors_file" value="$(arg sensors)"/>
      <param name="speed_ramp_rad_s2" value="$(arg speed_ramp_rad_s2)"/>
      <param name="realtime/fifo_priority" value="$(arg fifo_priority)"/>
      <param name="realtime/cpu" value="$(arg cpu)"/>
      <param name="realtime/lock_memory" value="$(arg lock_memory)"/>
      <param name="realtime/enforce" value="$(arg enforce)"/>
    </node>
  </group>
</launch>
