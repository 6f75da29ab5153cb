# RViz view of the worm: robot_state_publisher with the URDF (on <namespace>/robot_description,
# posed from <namespace>/joint_states), base_link -> link_1 (the twin's odometry names the head
# link base_link; the URDF's root is link_1) and rviz2 with config/worm.rviz.
# ROS 2 only (`ros2 launch worm_bringup view.launch.yaml`): the URDF is read with the ROS 2
# substitution $(command ...), which our own launcher (`worm launch`) does not support.
#   ros2 launch worm_bringup view.launch.yaml                             # hardware or sim
#   ros2 launch worm_bringup view.launch.yaml joint_states:=twin/joint_states  # the twin's pose
#   ros2 launch worm_bringup view.launch.yaml rviz:=false   # description and TF only (headless)
launch:
- arg: {name: namespace, default: worm, description: namespace of the robot's topics}
- arg: {name: joint_states, default: joint_states, description: 'joint states to show, in the namespace (twin/joint_states: the twin in mode twin)'}
- arg: {name: rviz, default: 'true', description: 'start rviz2 with config/worm.rviz'}
- arg: {name: rviz_config, default: $(find-pkg-share worm_bringup)/config/worm.rviz, description: RViz configuration file}
- arg: {name: use_sim_time, default: 'false', description: 'follow /clock (the twin in fast mode)'}
- group:
    children:
    - push-ros-namespace: {namespace: $(var namespace)}
    - node:
        pkg: robot_state_publisher
        exec: robot_state_publisher
        name: robot_state_publisher
        param:
        - name: robot_description
          type: str
          value: $(command 'cat $(find-pkg-share worm_sim)/urdf/worm.urdf')
        - {name: use_sim_time, value: $(var use_sim_time)}
        remap:
        - {from: joint_states, to: $(var joint_states)}
    - node:
        pkg: tf2_ros
        exec: static_transform_publisher
        name: base_link_to_link_1
        args: --frame-id base_link --child-frame-id link_1
        param:
        - {name: use_sim_time, value: $(var use_sim_time)}
- node:
    if: $(var rviz)
    pkg: rviz2
    exec: rviz2
    name: rviz2
    args: -d $(var rviz_config)
    param:
    - {name: use_sim_time, value: $(var use_sim_time)}
