<!-- The hockey-hireps node set in simulation, for ros2 launch (ROS 2 Jazzy). Build the node
     executables first in release mode, then launch this file with bin:= their directory; the
     exact commands are in the README ("Running beside ROS 2 tools").

     The nodes are plain executables (no ament package needed), started with executable tags.
     The simulator publishes /clock; every other node runs on sim time. Ground truth from the
     simulator is the learner's state (remaps below); to learn from the simulated Kinect
     instead, set depth:=true (the simulator then renders depth/image_raw and the puck tracker
     reads it). Nodes that die are restarted (respawn), as hockey train does. -->
<launch>
  <arg name="bin" default="target/release" description="directory of the node executables"/>
  <arg name="params" default="params" description="directory of the parameter files"/>
  <arg name="seed" default="0"/>
  <arg name="episodes" default="1500"/>
  <arg name="algorithm" default="time-indexed" description="time-indexed or episodic"/>
  <arg name="depth" default="false" description="learn from the simulated Kinect"/>

  <executable cmd="$(var bin)/simulator --ros-args --params-file $(var params)/simulator.yaml -p publish_depth:=$(var depth)"
              name="simulator" output="screen" respawn="true" respawn_delay="1.0"/>
  <executable cmd="$(var bin)/dmp_executor --ros-args --params-file $(var params)/dmp_executor.yaml -p use_sim_time:=true"
              name="dmp_executor" output="screen" respawn="true" respawn_delay="1.0"/>
  <executable cmd="$(var bin)/learner --ros-args --params-file $(var params)/learner.yaml -p use_sim_time:=true -p seed:=$(var seed) -p algorithm:=$(var algorithm)"
              name="learner" output="screen" respawn="true" respawn_delay="1.0"/>
  <executable cmd="$(var bin)/puck_tracker --ros-args --params-file $(var params)/kinect.yaml -p use_sim_time:=true"
              name="puck_tracker" output="screen" respawn="true" respawn_delay="1.0"/>
  <group unless="$(var depth)">
    <executable cmd="$(var bin)/episode_manager --ros-args --params-file $(var params)/episode_manager.yaml -p use_sim_time:=true -p seed:=$(var seed) -p episodes:=$(var episodes) -r /puck_tracker/target_puck:=/simulator/target_puck -r /puck_tracker/control_puck:=/simulator/control_puck"
                name="episode_manager" output="screen"/>
  </group>
  <group if="$(var depth)">
    <executable cmd="$(var bin)/episode_manager --ros-args --params-file $(var params)/episode_manager.yaml -p use_sim_time:=true -p seed:=$(var seed) -p episodes:=$(var episodes)"
                name="episode_manager" output="screen"/>
  </group>
</launch>
