; Put the red cube on the left shelf and the blue one on the right shelf.
(define (problem tidy-table)
  (:domain rearrange)
  (:objects panda - robot
            cube_red cube_blue can_green - item
            table shelf_left shelf_right - area)
  (:init (hand-empty panda) (in cube_red table) (in cube_blue table) (in can_green table))
  (:goal (and (in cube_red shelf_left) (in cube_blue shelf_right))))
