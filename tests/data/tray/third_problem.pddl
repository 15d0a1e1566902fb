; The third cube joins the two on the tray.
(define (problem third-cube)
  (:domain tray)
  (:objects panda - robot cube_a cube_b cube_c - item table tray - area)
  (:init (hand-empty panda) (in cube_a tray) (in cube_b tray) (in cube_c table))
  (:goal (and (in cube_a tray) (in cube_b tray) (in cube_c tray))))
