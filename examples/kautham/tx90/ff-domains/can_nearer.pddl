; the can from where the problem puts it to the table's edge nearer the arm.
(define (problem can_nearer)
  (:domain table)
  (:objects tx90 - robot can - obstacle far near - location)
  (:init (handEmpty) (in can far))
  (:goal (in can near)))
