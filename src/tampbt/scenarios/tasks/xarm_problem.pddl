; The xArm6 puts the red box on the left tray and the green one on the right tray.
(define (problem xarm-trays)
  (:domain robots)
  (:objects xarm - robot
            box_red box_green - item
            table tray_left tray_right - area)
  (:init (hand-empty xarm) (in box_red table) (in box_green table))
  (:goal (and (in box_red tray_left) (in box_green tray_right))))
