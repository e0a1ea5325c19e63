world: replay
description: The curiosity architecture driven by scripted outcomes (the paper's appendix simulations).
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
  explore: explore
  exploit: exploit
  current_goal: current_goal
