; Three cubes from the table onto the tray.
(define (problem fill-tray)
  (:domain tray)
  (:objects panda - robot cube_a cube_b cube_c - item table tray - area)
  (:init (hand-empty panda) (in cube_a table) (in cube_b table) (in cube_c table))
  (:goal (and (in cube_a tray) (in cube_b tray) (in cube_c tray))))
