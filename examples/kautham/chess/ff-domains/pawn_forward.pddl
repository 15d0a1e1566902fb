; pawn b1 one square towards the robot (row 5 -> row 6), then the arm folded up.
(define (problem pawn_forward)
  (:domain chess)
  (:objects ur3 - robot pawnb1 - obstacle sq51 sq61 - location)
  (:init (handEmpty) (in pawnb1 sq51) (armat ur3 work))
  (:goal (and (in pawnb1 sq61) (armat ur3 rest))))
