<!-- The simulator with its CAN side for a test bench:
       roslaunch valvetrain_hil bench.launch can_interface:=can0
     Frames: config/valvetrain_hil.dbc. The interface's bitrates are set where the interface is
     brought up, for the default profile (CAN FD, 1 Mbit/s nominal, 5 Mbit/s data):
       ip link set can0 type can bitrate 1000000 dbitrate 5000000 fd on && ip link set can0 up
     and for bitrate_profile:=classic (500 kbit/s, its own rates and classic frames):
       ip link set can0 type can bitrate 500000 && ip link set can0 up
     An interface that is missing or down is reported (status can_state, /diagnostics) and
     retried every 2 s; the ROS outputs go on. README, "CAN interface". -->
<launch>
  <arg name="can_interface" default="can0" doc="SocketCAN interface, or memory (a bus in memory the node drains itself: make soak)"/>
  <arg name="bitrate_profile" default="fd" doc="fd (1 / 5 Mbit/s) or classic (500 kbit/s); the interface is configured with ip link (above)"/>
  <arg name="motor_per_cam" default="2.0" doc="bench motor speed / cam speed (2 when the motor drives the crank)"/>
  <arg name="bench_speed_timeout_s" default="0.05" doc="bench speed watchdog"/>
  <arg name="fallback" default="ramp_to_zero" doc="on bench speed loss: hold_last | ramp_to_zero | stop"/>
  <arg name="torque_max_Nm" default="50" doc="drive torque clamp"/>
  <arg name="config" default="$(find valvetrain_hil)/config/engine_4cyl_diesel.yaml"/>
  <arg name="ns" default="/valvetrain"/>
  <arg name="mode" default="realtime"/>
  <arg name="cam_speed_rad_s" default="73.30"/>
  <arg name="state_rate" default="1000" doc="state topics and accelerometer batches [Hz] (250 for long recordings: README, Reliability)"/>
  <arg name="phase_lock" default="false" doc="lock the cam angle to the bench's bench_angle frames (README, Phase lock to the bench)"/>
  <arg name="scenario" default="" doc="a scenario file run from model time 0 (README, Scenario files); later ones: the run_scenario service"/>
  <arg name="sensors" default="" doc="virtual sensors file; channels with can: true also as vt_sensor_* frames"/>
  <include file="$(find valvetrain_hil)/launch/sim.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="ns" value="$(arg ns)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="cam_speed_rad_s" value="$(arg cam_speed_rad_s)"/>
    <arg name="state_rate" value="$(arg state_rate)"/>
    <arg name="sensors" value="$(arg sensors)"/>
  </include>
  <group ns="$(arg ns)">
    <param name="simulator/can/interface" value="$(arg can_interface)"/>
    <param name="simulator/can/profile" value="$(arg bitrate_profile)"/>
    <param name="simulator/can/motor_per_cam" value="$(arg motor_per_cam)"/>
    <param name="simulator/can/bench_speed_timeout_s" value="$(arg bench_speed_timeout_s)"/>
    <param name="simulator/can/fallback" value="$(arg fallback)"/>
    <param name="simulator/can/torque_max_Nm" value="$(arg torque_max_Nm)"/>
    <param name="simulator/can/phase_lock" value="$(arg phase_lock)"/>
    <param name="simulator/scenario_file" value="$(arg scenario)"/>
  </group>
</launch>
