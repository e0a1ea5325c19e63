world: panda
description: The curiosity architecture on the simulated Franka Panda (sim/, PyBullet).
options:
  objects: [cube]
sensors:                        # world sensor -> architecture input port
  visible_objects: visible_objects
  object_position: object_position
  goal_perceived: goal_perceived
  end_of_action: end_of_action
  ee_moving: ee_moving
  error: error
  error_time: error_time
  dmp_created: dmp_created
actuators:                      # world actuator <- architecture output port
  motor_command: motor_command
  explore: explore
  exploit: exploit
  object_decision: object_decision
  current_goal: current_goal
  dmp_neurons: selected_dmp
