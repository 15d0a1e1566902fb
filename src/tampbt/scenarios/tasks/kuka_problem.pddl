; The KUKA iiwa puts the orange box on the right tray and the purple one on the left tray.
(define (problem kuka-trays)
  (:domain robots)
  (:objects iiwa - robot
            box_orange box_purple - item
            table tray_left tray_right - area)
  (:init (hand-empty iiwa) (in box_orange table) (in box_purple table))
  (:goal (and (in box_orange tray_right) (in box_purple tray_left))))
