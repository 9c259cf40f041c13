<!-- One UAV of a swarm beside the MRS UAV system (docs/ros.md, README): in the UAV's namespace,
     uvswarm_uvdar_node (UV camera images and the UAV's odometry to the neighbors' tracks on
     uvdar/filteredPoses, in the odometry's frame) and
     uvswarm_swarm_node (those tracks, the 2D laser and the UAV's odometry to the swarming velocity
     on control_manager/velocity_reference, with RViz markers on uvswarm/markers).
     Needs ROS_PACKAGE_PATH to hold the directory of the built nodes (build/bin, whose package.xml
     names it uvswarm). Parameters of the swarm node are the scenario keys (docs/scenarios.md) with
     slashes: swarm/goal_radius, swarm/model/max_speed, ...
       roslaunch launch/uvdar_swarm.launch uav_name:=uav1 own_id:=1 goal:="[30.0, 0.0, 5.0]"
     uvdar:=false leaves the UV cameras to uvdar_core's own nodes (the same topics). -->
<launch>
  <arg name="uav_name" default="$(optenv UAV_NAME uav1)"/>
  <!-- This UAV's own blink ID (its markers), ignored in its own images. -->
  <arg name="own_id" default="-1"/>
  <!-- uvswarm's UVDAR node; false: uvdar_core's nodes publish uvdar/filteredPoses. -->
  <arg name="uvdar" default="true"/>
  <!-- An OCamCalib calib_results.txt for the cameras (empty: the built-in real calibration). -->
  <arg name="calibration_file" default=""/>
  <!-- The UAV's odometry and laser topics, relative to its namespace. -->
  <arg name="odometry" default="estimation_manager/odom_main"/>
  <arg name="scan" default="rplidar/scan"/>
  <!-- The odometry's frame (empty: the first message's); goals and velocities are in it. -->
  <arg name="frame_id" default=""/>
  <!-- The goal in that frame, m, and how near counts as reached. -->
  <arg name="goal" default="[0.0, 0.0, 5.0]"/>
  <arg name="goal_radius" default="3.0"/>
  <arg name="max_speed" default="1.0"/>

  <group ns="$(arg uav_name)">
    <node if="$(arg uvdar)" pkg="uvswarm" type="uvswarm_uvdar_node" name="uvdar" output="screen">
      <rosparam param="cameras">[left, right, back]</rosparam>
      <param name="own_id" value="$(arg own_id)"/>
      <param name="calibration_file" value="$(arg calibration_file)"/>
      <param name="body_frame" value="$(arg uav_name)/fcu"/>
      <!-- Its tracks in the odometry's frame (as uvdar_core's filter): each fix placed with the odometry. -->
      <remap from="odometry" to="$(arg odometry)"/>
    </node>

    <node pkg="uvswarm" type="uvswarm_swarm_node" name="uvswarm" output="screen">
      <remap from="odometry" to="$(arg odometry)"/>
      <remap from="scan" to="$(arg scan)"/>
      <param name="frame_id" value="$(arg frame_id)"/>
      <rosparam param="swarm/goal" subst_value="true">$(arg goal)</rosparam>
      <param name="swarm/goal_radius" value="$(arg goal_radius)"/>
      <param name="swarm/model/max_speed" value="$(arg max_speed)"/>
      <!-- The laser is fixed to the airframe: its scans are levelled with the odometry's attitude. -->
      <param name="perception/obstacles/lidar/body_fixed" value="true"/>
    </node>
  </group>
</launch>
