<!-- The hockey-hireps node set in simulation, for ros2 launch (ROS 2 Jazzy). Build the node
     executables first in release mode, then launch this file with bin:= their directory; the
     exact commands are in docs/ros2.md ("Running beside ROS 2 Jazzy tools").

     The nodes are plain executables (no ament package needed), started with executable tags.
     The simulator publishes /clock; every other node runs on sim time. Ground truth from the
     simulator is the learner's state (remaps below); to learn from the simulated Kinect
     instead, set depth:=true (the simulator then renders depth/image_raw and the puck tracker
     reads it). Nodes that die are restarted (respawn), as hockey train does.

     What RViz and Foxglove show: state_publisher (the project's robot_state_publisher:
     /robot_description, /tf of the arm from /joint_states, /tf_static with the fixed joints, the
     camera and base_link) and game_markers (/game_markers/markers, the pucks' tf frames). On a
     ROS 2 install, robot_state_publisher:=true runs ROS 2's own robot_state_publisher on the
     same URDF instead of state_publisher, with tf2_ros static_transform_publisher for the
     camera's and base_link's frames (the values of params/state_publisher.yaml). -->
<launch>
  <arg name="bin" default="target/release" description="directory of the node executables"/>
  <arg name="params" default="params" description="directory of the parameter files"/>
  <arg name="seed" default="0"/>
  <arg name="episodes" default="1500"/>
  <arg name="algorithm" default="time-indexed" description="time-indexed or episodic"/>
  <arg name="depth" default="false" description="learn from the simulated Kinect"/>
  <arg name="robot_state_publisher" default="false" description="true: ROS 2's robot_state_publisher and static_transform_publisher (packages robot_state_publisher, tf2_ros) instead of state_publisher"/>
  <arg name="urdf" default="urdf/lwr4plus_hockey.urdf" description="the robot description (robot_state_publisher:=true)"/>

  <executable cmd="$(var bin)/simulator --ros-args --params-file $(var params)/simulator.yaml -p publish_depth:=$(var depth)"
              name="simulator" output="screen" respawn="true" respawn_delay="1.0"/>
  <executable cmd="$(var bin)/dmp_executor --ros-args --params-file $(var params)/dmp_executor.yaml -p use_sim_time:=true"
              name="dmp_executor" output="screen" respawn="true" respawn_delay="1.0"/>
  <executable cmd="$(var bin)/learner --ros-args --params-file $(var params)/learner.yaml -p use_sim_time:=true -p seed:=$(var seed) -p algorithm:=$(var algorithm)"
              name="learner" output="screen" respawn="true" respawn_delay="1.0"/>
  <executable cmd="$(var bin)/puck_tracker --ros-args --params-file $(var params)/kinect.yaml -p use_sim_time:=true"
              name="puck_tracker" output="screen" respawn="true" respawn_delay="1.0"/>
  <executable cmd="$(var bin)/game_markers --ros-args --params-file $(var params)/game_markers.yaml -p use_sim_time:=true"
              name="game_markers" output="screen" respawn="true" respawn_delay="1.0"/>
  <group unless="$(var robot_state_publisher)">
    <executable cmd="$(var bin)/state_publisher --ros-args --params-file $(var params)/state_publisher.yaml -p use_sim_time:=true"
                name="state_publisher" output="screen" respawn="true" respawn_delay="1.0"/>
  </group>
  <group if="$(var robot_state_publisher)">
    <node pkg="robot_state_publisher" exec="robot_state_publisher" name="robot_state_publisher" output="screen">
      <param name="robot_description" value="$(command 'cat $(var urdf)')" type="str"/>
      <param name="use_sim_time" value="true"/>
    </node>
    <node pkg="tf2_ros" exec="static_transform_publisher" name="camera_frame" output="screen"
          args="--x 1.7 --y 0.0 --z 2.2 --qx 1.0 --qy 0.0 --qz 0.0 --qw 0.0 --frame-id world --child-frame-id kinect_camera_optical"/>
    <node pkg="tf2_ros" exec="static_transform_publisher" name="base_link_frame" output="screen"
          args="--frame-id world --child-frame-id base_link"/>
  </group>
  <group unless="$(var depth)">
    <executable cmd="$(var bin)/episode_manager --ros-args --params-file $(var params)/episode_manager.yaml -p use_sim_time:=true -p seed:=$(var seed) -p episodes:=$(var episodes) -r /puck_tracker/target_puck:=/simulator/target_puck -r /puck_tracker/control_puck:=/simulator/control_puck"
                name="episode_manager" output="screen"/>
  </group>
  <group if="$(var depth)">
    <executable cmd="$(var bin)/episode_manager --ros-args --params-file $(var params)/episode_manager.yaml -p use_sim_time:=true -p seed:=$(var seed) -p episodes:=$(var episodes)"
                name="episode_manager" output="screen"/>
  </group>
</launch>
