<!-- Records the simulator's topics to a bag. The topic names are those of
     `valvetrain simulate` bags (src/ros/topics.h), so recorded and offline bags compare 1:1.
     roslaunch valvetrain_hil record.launch ns:=/valvetrain bag:=/tmp/run.bag -->
<launch>
  <arg name="ns" default="/valvetrain" doc="namespace of the simulator node"/>
  <arg name="bag" default="$(env HOME)/valvetrain.bag" doc="output bag (rosbag writes .bag.active until closed)"/>
  <node pkg="rosbag" type="record" name="valvetrain_record" output="screen"
        args="-O $(arg bag) --lz4
              $(arg ns)/cam_state $(arg ns)/contacts $(arg ns)/valve_train $(arg ns)/camshaft_state
              $(arg ns)/metadata $(arg ns)/status
              -e $(arg ns)/valve_acceleration/.*"/>
</launch>
